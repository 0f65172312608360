//! `orcestra episode check|show`: validate or summarise a saved episode.

use std::path::PathBuf;

use orcestra_pipeline::{Pipeline, PipelineOptions, Preview, Validation, check_episode};
use orcestra_plan::{Episode, EpisodeWaypoints, Scene, yaw_of};

use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt};

/// Arguments of `orcestra episode`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: EpisodeCommand,
}

/// Episode subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum EpisodeCommand {
    /// Load strictly and check: version, model vs embodiment vs waypoint kind, q0 length and
    /// limits, finite waypoints, rate; then validate its replay (eq. 4: reach, pre-solve,
    /// collisions, limits) where its robot stands in the scene.
    Check {
        /// Episode file.
        file: PathBuf,
        /// Scene with the robot (default: the built-in default scene).
        #[arg(long)]
        scene: Option<PathBuf>,
    },
    /// Print a summary of the episode and of its replay where its robot stands.
    Show {
        /// Episode file.
        file: PathBuf,
        /// Scene with the robot (default: the built-in default scene).
        #[arg(long)]
        scene: Option<PathBuf>,
    },
}

/// Runs `orcestra episode`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    match &args.command {
        EpisodeCommand::Check { file, scene } => {
            let episode: Episode = orcestra_plan::io::load(file).input()?;
            check_episode(&episode).task()?;
            let scene = load_scene(scene.as_ref())?;
            match replay_validation(scene, &episode)?.1 {
                Validation::Valid(_) => {
                    println!(
                        "{}: ok (the replay validates where `{}` stands)",
                        file.display(),
                        episode.robot_id
                    );
                    Ok(Outcome::Ok)
                }
                Validation::Invalid(rejected) => {
                    eprintln!(
                        "{}: the replay is rejected where `{}` stands:",
                        file.display(),
                        episode.robot_id
                    );
                    for reason in rejected.report().reasons() {
                        if !matches!(reason, orcestra_plan::RejectionReason::Skipped { .. }) {
                            eprintln!("  - {reason}");
                        }
                    }
                    Ok(Outcome::Rejected)
                }
            }
        }
        EpisodeCommand::Show { file, scene } => {
            let episode: Episode = orcestra_plan::io::load(file).input()?;
            show(&episode);
            let scene = load_scene(scene.as_ref())?;
            match replay_validation(scene, &episode) {
                Ok((mut pipeline, Validation::Valid(v))) => {
                    show_replay(v.preview());
                    let bytes = std::fs::read(file).input()?;
                    // Shown, not run: the exports of this validated replay.
                    let world_from_base = pipeline
                        .scene()
                        .robot(&episode.robot_id)
                        .map(|r| r.world_from_base)
                        .unwrap_or_default();
                    let confirmed = pipeline.confirm(v);
                    let job = orcestra_export::ExportJob::from_confirmed(
                        &confirmed,
                        &episode,
                        &bytes,
                        &world_from_base,
                    )
                    .map_err(super::export::export_failure)?;
                    show_exports(&job, &episode);
                }
                Ok((_, Validation::Invalid(r))) => {
                    let reasons: Vec<String> =
                        r.report().reasons().map(ToString::to_string).collect();
                    println!(
                        "replay     REJECTED where it stands: {}",
                        reasons.join("; ")
                    );
                }
                Err(f) => println!("replay     cannot be validated: {:#}", f.error),
            }
            Ok(Outcome::Ok)
        }
    }
}

/// The episode's replay validated where its robot stands in `scene` (nothing moves), with
/// the pipeline session that validated it.
fn replay_validation(scene: Scene, episode: &Episode) -> Result<(Pipeline, Validation), Failure> {
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).input()?;
    let proposal = pipeline.propose_episode(episode, None).task()?;
    let validation = pipeline.validate(proposal);
    Ok((pipeline, validation))
}

/// What a replay from where the robot stands runs.
fn show_replay(preview: &Preview) {
    match preview {
        Preview::Arm {
            joint_trajectory,
            duration_s,
            peak_joint_speed_rad_s,
            ..
        } => println!(
            "replay     valid: {} samples (to q0, then the path), {:.2} s, peak joint speed {:.3} rad/s",
            joint_trajectory.points.len(),
            duration_s,
            peak_joint_speed_rad_s
        ),
        Preview::Base {
            route, duration_s, ..
        } => println!(
            "replay     valid: {} route points, about {:.1} s",
            route.world_points.len(),
            duration_s
        ),
        Preview::Humanoid {
            joint_trajectory,
            duration_s,
            min_balance_margin_m,
            ..
        } => println!(
            "replay     valid: {} samples, {:.2} s, balance margin ≥ {:.3} m",
            joint_trajectory.points.len(),
            duration_s,
            min_balance_margin_m
        ),
    }
}

fn show(e: &Episode) {
    let t = e.world_from_base_at_record.translation.vector;
    println!("episode    {}", e.name);
    println!("robot      {} ({}, {})", e.robot_id, e.model, e.embodiment);
    println!(
        "recorded   at x={:.3} y={:.3} z={:.3} yaw={:.3} rad, {}",
        t.x,
        t.y,
        t.z,
        yaw_of(&e.world_from_base_at_record),
        e.created
    );
    let q0: Vec<String> = e.q0.iter().map(|v| format!("{v:.4}")).collect();
    println!("q0         [{}]", q0.join(", "));
    println!("rate       {}", e.playback_rate);
    match &e.waypoints {
        EpisodeWaypoints::Tcp(w) => {
            println!(
                "waypoints  {} TCP targets in the record-time base frame:",
                w.len()
            );
            for (i, p) in w.iter().enumerate() {
                let o = p
                    .orientation
                    .map_or_else(|| "held orientation".to_owned(), |q| format!("q {q:?}"));
                println!(
                    "  {i:>3}  {:8.4} {:8.4} {:8.4}  {o}",
                    p.position[0], p.position[1], p.position[2]
                );
            }
        }
        EpisodeWaypoints::Floor(w) => {
            println!(
                "waypoints  {} floor points in the record-time base frame:",
                w.len()
            );
            for (i, p) in w.iter().enumerate() {
                println!("  {i:>3}  {:8.4} {:8.4}", p[0], p[1]);
            }
        }
        EpisodeWaypoints::Hand { hand, targets } => {
            println!(
                "waypoints  {} {hand:?} hand targets in the record-time pelvis frame:",
                targets.len()
            );
            for (i, p) in targets.iter().enumerate() {
                println!("  {i:>3}  {:8.4} {:8.4} {:8.4}", p[0], p[1], p[2]);
            }
        }
    }
}

/// What each export that fits the robot would contain: files, points, duration and the
/// fastest joint against its limit.
fn show_exports(job: &orcestra_export::ExportJob, episode: &Episode) {
    let stem = super::export::default_stem(&episode.name);
    for format in orcestra_export::formats_for(&job.program) {
        let options = orcestra_export::ExportOptions::new(format);
        match orcestra_export::export(job, &options, &stem) {
            Ok(export) => {
                let s = &export.summary;
                let peak =
                    s.peak_joint
                        .as_ref()
                        .map_or_else(String::new, |(joint, speed, limit)| {
                            format!(", peak {joint} {speed:.3} of {limit:.3} rad/s")
                        });
                println!(
                    "export     {:<8} {} ({} points, {:.2} s{peak})",
                    format.name(),
                    s.files.join(" + "),
                    s.points,
                    s.duration_s
                );
            }
            Err(e) => println!("export     {:<8} REFUSED: {e}", format.name()),
        }
    }
}
