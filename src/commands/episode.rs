//! `orcestra episode check|show`: validate or summarise a saved episode.

use std::path::PathBuf;

use orcestra_kinematics::episode::{check_episode, presolve_episode_arm};
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_plan::{Episode, EpisodeWaypoints, yaw_of};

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
    /// limits, finite waypoints, rate; for arms also that the path pre-solves.
    Check {
        /// Episode file.
        file: PathBuf,
    },
    /// Print a summary of the episode.
    Show {
        /// Episode file.
        file: PathBuf,
    },
}

/// Runs `orcestra episode`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    match &args.command {
        EpisodeCommand::Check { file } => {
            let episode: Episode = orcestra_plan::io::load(file).input()?;
            check_episode(&episode).task()?;
            if matches!(episode.waypoints, EpisodeWaypoints::Tcp(_)) {
                let arm = ArmKinematics::for_model(&episode.model).task()?;
                presolve_episode_arm(&episode, &arm).task()?;
            }
            println!("{}: ok", file.display());
            Ok(Outcome::Ok)
        }
        EpisodeCommand::Show { file } => {
            let episode: Episode = orcestra_plan::io::load(file).input()?;
            show(&episode);
            Ok(Outcome::Ok)
        }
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
            if let Ok(arm) = ArmKinematics::for_model(&e.model) {
                match presolve_episode_arm(e, &arm) {
                    Ok(path) => println!(
                        "pre-solve  {} samples, {:.2} s, peak joint speed {:.3} rad/s",
                        path.trajectory.points.len(),
                        path.duration,
                        path.peak_joint_speed
                    ),
                    Err(err) => println!("pre-solve  FAILED: {err}"),
                }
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
