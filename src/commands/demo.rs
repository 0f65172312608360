//! `orcestra demo`: the main job, end to end on the default scene.
//!
//! 1. Teaches one UR3 and one KR 600 episode, saves them, reloads them, repositions the twins
//!    and validates the replay relative to their new base poses (teaching validates against
//!    the scene like the desktop's).
//! 2. Replays both on the physics twin at the new poses, and teaches and replays a Scout V2
//!    route (wheel contact) — tracking figures per run.
//! 3. Runs the language path through the shared pipeline: the seed's two Fig. 3 commands and
//!    a G1 reach, each validated, previewed, confirmed and executed on the twin.
//! 4. Relocates an object with each arm on the pick-and-place scene (a gripper on the
//!    UR3, a vacuum plate on the KR 600) from a language command — grasped, carried and put
//!    down on the twin — and prints where each object ended against where the plan put it.
//! 5. Writes a preview picture of every plan next to the episodes (`NAME.png`,
//!    `language_N.png`), rendered offscreen; skipped with a note where no GPU adapter exists.
//! 6. Plots what each saved episode's controller export will run next to it
//!    (`NAME.plot.png`: joints against their limits, the TCP path or the route).

use std::path::PathBuf;

use nalgebra::Isometry3;
use orcestra_pipeline::{
    Execution, Pipeline, PipelineOptions, Placement, Preview, TeachRequest, Validation,
    teach_in_scene,
};
use orcestra_plan::{Episode, PlanMotion, Scene, WorldTcpTarget, yaw_of};
use serde::Serialize;

use super::print_json;
use super::render::PreviewPictures;
use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt, bad_input};

/// Arguments of `orcestra demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene (default: assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Folder the episodes are written to.
    #[arg(long, default_value = "episodes")]
    pub out: PathBuf,
    /// Print the table as JSON.
    #[arg(long)]
    pub json: bool,
}

/// One row of the demo table.
#[derive(Serialize)]
struct DemoRow {
    episode: String,
    robot: String,
    waypoints: usize,
    samples: usize,
    duration_s: f64,
    peak_joint_speed_rad_s: f64,
    reloaded: bool,
    repositioned_to: [f64; 3],
    replay_tcp_offset_error_m: f64,
}

struct DemoCase {
    robot_id: &'static str,
    file: &'static str,
    /// World targets relative to labelled objects: (label, offset above the grasp point).
    targets: &'static [(&'static str, [f64; 3])],
    /// Where the twin is moved to before replay: x, y, yaw (lands on the support surface).
    reposition: [f64; 3],
}

const CASES: &[DemoCase] = &[
    DemoCase {
        robot_id: "ur3",
        file: "ur3_pick_and_place.json",
        targets: &[
            ("orange cube", [0.0, 0.0, 0.10]),
            ("orange cube", [0.0, 0.0, 0.03]),
            ("black box", [0.0, 0.0, 0.12]),
            ("green cube", [0.0, 0.0, 0.08]),
        ],
        reposition: [0.05, 0.15, 0.4],
    },
    DemoCase {
        robot_id: "kr600",
        file: "kr600_crate_inspection.json",
        targets: &[
            ("large crate", [0.0, 0.0, 0.6]),
            ("large crate", [-0.3, -0.3, 0.35]),
            ("steel drum", [0.0, 0.0, 0.5]),
        ],
        reposition: [2.6, 0.5, -0.3],
    },
];

/// Runs `orcestra demo`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let scene = load_scene(args.scene.as_ref())?;
    std::fs::create_dir_all(&args.out).input()?;
    let mut rows = Vec::new();
    for case in CASES {
        rows.push(run_case(&scene, case, &args.out)?);
    }
    let mut twin_runs = Vec::new();
    let mut pictures = PreviewPictures::default();
    for (case, row) in CASES.iter().zip(&rows) {
        let [x, y, yaw] = case.reposition;
        let file = std::path::Path::new(&row.episode);
        let episode: Episode = orcestra_plan::io::load(file).task()?;
        replay_picture(
            &scene,
            &episode,
            Some(Placement { x, y, yaw }),
            &file.with_extension("png"),
            &mut pictures,
        )?;
        let report = orcestra_pipeline::replay_in_scene(
            scene.clone(),
            &episode,
            None,
            Some(Placement { x, y, yaw }),
        )
        .task()?;
        twin_runs.push(TwinRun {
            objects_moved: Vec::new(),
            run: format!("replay {} at {x:.2},{y:.2},{yaw:.2}", episode.name),
            robot: report.robot_id.clone(),
            completed: report.outcome.is_completed(),
            outcome: format!("{:?}", report.outcome),
            tcp_rms_mm: Some(report.tracking.tcp_rms_m * 1e3),
            tcp_max_mm: Some(report.tracking.tcp_max_m * 1e3),
            goal_distance_m: None,
            balance_margin_m: None,
            simulated_s: report.simulated_s,
        });
    }
    twin_runs.push(scout_route(&scene, &args.out, &mut pictures)?);
    for (i, command) in DEMO_COMMANDS.iter().enumerate() {
        let picture = args.out.join(format!("language_{}.png", i + 1));
        twin_runs.push(language_run(&scene, command, &picture, &mut pictures)?);
    }
    // One relocation per arm on the pick-and-place scene (grippers mounted): the object
    // is grasped, carried and put down on the twin.
    let pick_place = orcestra_plan::pick_place_scene();
    for (i, command) in RELOCATION_COMMANDS.iter().enumerate() {
        let picture = args.out.join(format!("relocation_{}.png", i + 1));
        twin_runs.push(language_run(&pick_place, command, &picture, &mut pictures)?);
    }
    let plots = export_plots(&scene, &rows, &args.out)?;
    let all_completed = twin_runs.iter().all(|r| r.completed);
    if args.json {
        print_json(&serde_json::json!({
            "episodes": rows,
            "twin_runs": twin_runs,
            "preview_pictures": pictures.written,
            "preview_pictures_skipped": pictures.skipped,
            "export_plots": plots,
        }));
    } else {
        print_table(&rows);
        println!();
        print_twin_runs(&twin_runs);
        println!();
        match &pictures.skipped {
            None => println!(
                "preview pictures: {}",
                pictures
                    .written
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Some(why) => println!(
                "preview pictures: {} written, the rest skipped: {why}",
                pictures.written.len()
            ),
        }
        println!(
            "export plots (what `orcestra export` will run): {}",
            plots
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(if all_completed {
        Outcome::Ok
    } else {
        Outcome::Rejected
    })
}

/// A plot of what each saved episode's export will run, validated where its robot stands
/// in the scene, next to the episode (`NAME.plot.png`).
fn export_plots(
    scene: &Scene,
    rows: &[DemoRow],
    out: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, Failure> {
    let mut files: Vec<std::path::PathBuf> = rows
        .iter()
        .map(|r| std::path::PathBuf::from(&r.episode))
        .collect();
    files.push(out.join("scout_patrol.json"));
    let mut written = Vec::new();
    for file in files {
        let plot = file.with_extension("plot.png");
        if super::plot::plot_episode_file(scene, &file, None, &plot)? {
            written.push(plot);
        } else {
            return Err(Failure {
                code: 1,
                error: anyhow::anyhow!(
                    "{}: the saved episode no longer validates where its robot stands",
                    file.display()
                ),
            });
        }
    }
    Ok(written)
}

/// The language runs of the demo: the seed's Fig. 3 (a) and (b), and a humanoid reach.
const DEMO_COMMANDS: &[&str] = &[
    "move the gripper to the bottle of milk, then to the hammer",
    "move the gripper to the orange cube, then to the black box",
    "raise the G1's left hand to the bottle",
];

/// The demo's relocations, one per arm, on the pick-and-place scene.
const RELOCATION_COMMANDS: &[&str] = &[
    "move the orange cube to table b",
    "move the blue crate to stand b",
];

/// One run on the physics twin.
#[derive(Serialize)]
struct TwinRun {
    /// Objects the run moved, with where the preview planned them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    objects_moved: Vec<orcestra_pipeline::MovedObject>,
    run: String,
    robot: String,
    completed: bool,
    outcome: String,
    tcp_rms_mm: Option<f64>,
    tcp_max_mm: Option<f64>,
    goal_distance_m: Option<f64>,
    balance_margin_m: Option<f64>,
    simulated_s: f64,
}

/// The preview picture of an episode's replay (validated where the robot is moved to).
fn replay_picture(
    scene: &Scene,
    episode: &Episode,
    placement: Option<Placement>,
    out: &std::path::Path,
    pictures: &mut PreviewPictures,
) -> Result<(), Failure> {
    let mut scene = scene.clone();
    if let Some(placement) = placement {
        orcestra_pipeline::place_robot(&mut scene, &episode.robot_id, placement).task()?;
    }
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).task()?;
    let proposal = pipeline.propose_episode(episode, None).task()?;
    let validation = pipeline.validate(proposal);
    pictures.write(pipeline.scene(), &validation, out);
    Ok(())
}

/// Teaches a Scout V2 route around the traffic cone, saves it and drives it on the twin.
fn scout_route(
    scene: &Scene,
    out: &std::path::Path,
    pictures: &mut PreviewPictures,
) -> Result<TwinRun, Failure> {
    let robot = scene
        .robot("scout")
        .ok_or_else(|| bad_input("the scene has no robot `scout`"))?;
    let start = robot.world_from_base.translation.vector;
    // Clear of the cardboard box behind the start and of the traffic cone ahead.
    let points = vec![
        [start.x, start.y + 0.8],
        [start.x + 1.3, start.y + 0.8],
        [start.x + 1.3, start.y + 1.2],
    ];
    let episode = teach_in_scene(
        scene.clone(),
        &TeachRequest {
            name: "scout_patrol".into(),
            robot_id: robot.id.clone(),
            placement: None,
            q0: None,
            motion: PlanMotion::BaseRoute {
                world_route_points: points,
            },
            playback_rate: 0.5,
        },
    )
    .task()?
    .episode;
    let file = out.join("scout_patrol.json");
    orcestra_plan::io::save(&file, &episode).task()?;
    replay_picture(scene, &episode, None, &file.with_extension("png"), pictures)?;
    let report = orcestra_pipeline::replay_in_scene(scene.clone(), &episode, None, None).task()?;
    Ok(TwinRun {
        objects_moved: Vec::new(),
        run: "replay scout_patrol (3 route points)".into(),
        robot: robot.id.clone(),
        completed: report.outcome.is_completed(),
        outcome: format!("{:?}", report.outcome),
        tcp_rms_mm: None,
        tcp_max_mm: None,
        goal_distance_m: report.final_goal_distance_m,
        balance_margin_m: None,
        simulated_s: report.simulated_s,
    })
}

/// A command through the shared pipeline: interpret, ground, validate, confirm, execute.
fn language_run(
    scene: &Scene,
    command: &str,
    picture: &std::path::Path,
    pictures: &mut PreviewPictures,
) -> Result<TwinRun, Failure> {
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).task()?;
    let (response, proposal) = pipeline.propose_command(command).task()?;
    let robot = response.plan.target_robot.clone();
    let validation = pipeline.validate(proposal);
    pictures.write(pipeline.scene(), &validation, picture);
    let validated = match validation {
        Validation::Valid(v) => v,
        Validation::Invalid(r) => {
            let reasons: Vec<String> = r.report().reasons().map(ToString::to_string).collect();
            return Ok(TwinRun {
                objects_moved: Vec::new(),
                run: format!("\"{command}\""),
                robot,
                completed: false,
                outcome: format!("rejected: {}", reasons.join("; ")),
                tcp_rms_mm: None,
                tcp_max_mm: None,
                goal_distance_m: None,
                balance_margin_m: None,
                simulated_s: 0.0,
            });
        }
    };
    let balance = match validated.preview() {
        orcestra_pipeline::Preview::Humanoid {
            min_balance_margin_m,
            ..
        } => Some(*min_balance_margin_m),
        _ => None,
    };
    let mut twin = pipeline.build_twin().task()?;
    let preview = validated.preview().clone();
    let confirmed = pipeline.confirm(validated);
    let execution = pipeline.execute(confirmed, &mut twin).task()?;
    let report = execution.report();
    Ok(TwinRun {
        objects_moved: preview.moved_objects(report),
        run: format!("\"{command}\""),
        robot,
        completed: matches!(execution, Execution::Done(_)),
        outcome: format!("{:?}", report.outcome),
        // The twin measures TCP tracking for arms; a humanoid reports its balance instead.
        tcp_rms_mm: balance.is_none().then_some(report.tracking.tcp_rms_m * 1e3),
        tcp_max_mm: balance.is_none().then_some(report.tracking.tcp_max_m * 1e3),
        goal_distance_m: None,
        balance_margin_m: balance,
        simulated_s: report.simulated_s,
    })
}

fn print_twin_runs(runs: &[TwinRun]) {
    println!(
        "{:<64} {:<6} {:<10} {:>10} {:>10} {:>9} {:>9} {:>8}",
        "run on the physics twin",
        "robot",
        "outcome",
        "TCP rms mm",
        "TCP max mm",
        "goal m",
        "balance m",
        "sim s"
    );
    let opt = |v: Option<f64>, digits: usize| {
        v.map_or_else(|| "-".to_owned(), |v| format!("{v:.digits$}"))
    };
    for r in runs {
        println!(
            "{:<64} {:<6} {:<10} {:>10} {:>10} {:>9} {:>9} {:>8.2}",
            r.run,
            r.robot,
            if r.completed {
                "completed".to_owned()
            } else {
                r.outcome.clone()
            },
            opt(r.tcp_rms_mm, 3),
            opt(r.tcp_max_mm, 3),
            opt(r.goal_distance_m, 3),
            opt(r.balance_margin_m, 3),
            r.simulated_s
        );
    }
    for r in runs {
        for m in &r.objects_moved {
            let p = m.final_position;
            print!(
                "{} moved `{}` to ({:.3}, {:.3}, {:.3})",
                r.robot, m.label, p[0], p[1], p[2]
            );
            match m.planned_position {
                Some(q) => {
                    let error =
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                            .sqrt();
                    println!(", {:.1} mm from where the plan put it", error * 1000.0);
                }
                None => println!(" (not planned)"),
            }
        }
    }
}

fn run_case(scene: &Scene, case: &DemoCase, out: &std::path::Path) -> Result<DemoRow, Failure> {
    let robot = scene
        .robot(case.robot_id)
        .ok_or_else(|| bad_input(format!("the scene has no robot `{}`", case.robot_id)))?;
    let targets = case
        .targets
        .iter()
        .map(|(label, offset)| {
            let object = scene
                .objects
                .iter()
                .find(|o| o.answers_to(label))
                .ok_or_else(|| bad_input(format!("the scene has no object `{label}`")))?;
            let p = object.world_grasp_point();
            Ok(WorldTcpTarget {
                gripper: None,
                position: [p.x + offset[0], p.y + offset[1], p.z + offset[2]],
                orientation: None,
                note: format!("above {label}"),
                joints: None,
            })
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    let q0 = if robot.joint_positions.is_empty() {
        orcestra_robot_model::catalogue::home_configuration(&robot.model).to_vec()
    } else {
        robot.joint_positions.clone()
    };
    // Taught like on the desktop: validated against the scene, then recorded.
    let taught = teach_in_scene(
        scene.clone(),
        &TeachRequest {
            name: case.file.trim_end_matches(".json").to_owned(),
            robot_id: robot.id.clone(),
            placement: None,
            q0: Some(q0),
            motion: PlanMotion::ArmTcpPath {
                world_tcp_targets: targets,
            },
            playback_rate: 0.5,
        },
    )
    .task()?;
    let episode = taught.episode;
    let file = out.join(case.file);
    orcestra_plan::io::save(&file, &episode).task()?;

    // Reload from disk and validate the replay where the twin stands after moving it.
    let reloaded: Episode = orcestra_plan::io::load(&file).task()?;
    let [x, y, yaw] = case.reposition;
    let mut moved_scene = scene.clone();
    orcestra_pipeline::place_robot(&mut moved_scene, &robot.id, Placement { x, y, yaw }).task()?;
    let moved = moved_scene
        .robot(&robot.id)
        .ok_or_else(|| bad_input("the moved robot left the scene"))?
        .world_from_base;
    let mut pipeline = Pipeline::new(moved_scene, PipelineOptions::default()).task()?;
    let proposal = pipeline.propose_episode(&reloaded, None).task()?;
    let Validation::Valid(replay) = pipeline.validate(proposal) else {
        return Err(bad_input(format!(
            "the replay of {} is rejected where the robot was moved",
            case.file
        )));
    };
    let (
        Preview::Arm {
            world_tcp_path: taught_path,
            joint_trajectory,
            duration_s,
            peak_joint_speed_rad_s,
            ..
        },
        Preview::Arm {
            world_tcp_path: replay_path,
            ..
        },
    ) = (&taught.preview, replay.preview())
    else {
        return Err(bad_input("an arm episode must replay as an arm plan"));
    };
    // The replayed world path passes through the taught one carried by the base
    // displacement (the replay's first part is the move to q0, so compare the tails).
    let moved_from_recorded: Isometry3<f64> = moved * episode.world_from_base_at_record.inverse();
    let tail = &replay_path[replay_path.len().saturating_sub(taught_path.len())..];
    let error = taught_path
        .iter()
        .zip(tail)
        .map(|(taught, replayed)| {
            let expected = moved_from_recorded * nalgebra::Point3::from(*taught);
            (expected.coords - nalgebra::Vector3::from(*replayed)).norm()
        })
        .fold(0.0, f64::max);
    Ok(DemoRow {
        episode: file.display().to_string(),
        robot: format!("{} ({})", robot.id, robot.model),
        waypoints: episode.waypoint_count(),
        samples: joint_trajectory.points.len(),
        duration_s: *duration_s,
        peak_joint_speed_rad_s: *peak_joint_speed_rad_s,
        reloaded: reloaded == episode,
        repositioned_to: [x, y, yaw_of(&moved)],
        replay_tcp_offset_error_m: error,
    })
}

fn print_table(rows: &[DemoRow]) {
    println!(
        "{:<42} {:<22} {:>4} {:>7} {:>8} {:>9} {:>8} {:>22} {:>10}",
        "episode",
        "robot",
        "wps",
        "samples",
        "dur [s]",
        "peak rad/s",
        "reloaded",
        "repositioned x,y,yaw",
        "replay err"
    );
    for r in rows {
        println!(
            "{:<42} {:<22} {:>4} {:>7} {:>8.2} {:>9.3} {:>8} {:>22} {:>9.1e}m",
            r.episode,
            r.robot,
            r.waypoints,
            r.samples,
            r.duration_s,
            r.peak_joint_speed_rad_s,
            if r.reloaded { "yes" } else { "NO" },
            format!(
                "{:.2},{:.2},{:.2}",
                r.repositioned_to[0], r.repositioned_to[1], r.repositioned_to[2]
            ),
            r.replay_tcp_offset_error_m
        );
    }
}
