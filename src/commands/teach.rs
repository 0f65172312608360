//! `orcestra teach`: waypoints → spline → IK pre-solve → validation against the scene →
//! robot-relative episode on disk.

use std::path::PathBuf;

use nalgebra::Vector3;
use orcestra_pipeline::{
    PipelineError, Placement, Preview, TaughtEpisode, TeachRequest, teach_in_scene,
};
use orcestra_plan::{Embodiment, PlacedRobot, PlanMotion, RobotModel, Scene, WorldTcpTarget};
use serde::Serialize;

use super::print_json;
use crate::{Failure, Outcome, ResultExt, args, bad_input};

/// Arguments of `orcestra teach`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Robot model: ur3, kr600_fortec (TCP waypoints) or scout_v2 (floor route points).
    #[arg(long)]
    pub robot: String,
    /// Where the robot stands: `x,y,yaw` in the world (m, rad). It lands on the support
    /// surface under that point in the scene, or on the floor.
    #[arg(long, allow_hyphen_values = true)]
    pub at: String,
    /// Waypoints `x,y,z;x,y,z;...` in the world frame (for scout_v2 `x,y;...` or `x,y,z`
    /// with z ignored).
    #[arg(long, allow_hyphen_values = true)]
    pub waypoints: String,
    /// The episode file to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Scene that gives the support surfaces (default: assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Playback rate ρ in (0, 1]: fraction of the fastest motion the joint limits allow.
    #[arg(long, default_value_t = 0.5)]
    pub rate: f64,
    /// Start configuration q0 (default: the model's home configuration).
    #[arg(long, allow_hyphen_values = true)]
    pub q0: Option<String>,
    /// Episode name (default: the file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// The scene's robot to teach on (default: the scene's one robot of the model; a robot
    /// of this id is added at `--at` when the scene has none).
    #[arg(long)]
    pub robot_id: Option<String>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What `teach` prints.
#[derive(Serialize)]
pub struct TeachSummary {
    /// Episode file.
    pub episode: String,
    /// Robot model.
    pub model: String,
    /// Number of taught waypoints.
    pub waypoints: usize,
    /// Number of pre-solved samples (route points for the base).
    pub samples: usize,
    /// Duration at the episode's rate, s (0 for a route: the controller decides).
    pub duration_s: f64,
    /// Largest joint speed, rad/s.
    pub peak_joint_speed_rad_s: f64,
    /// Path length, m.
    pub path_length_m: f64,
    /// How an arm's path is driven (`cartesian` or `joint_space`; absent for other robots).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_path: Option<orcestra_plan::ArmPath>,
    /// Why the driven path differs from the taught one (the labelled joint-space fallback).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_note: Option<String>,
}

/// Loads `--scene` or the default scene (embedded: no file needed).
pub fn load_scene(path: Option<&PathBuf>) -> Result<Scene, Failure> {
    match path {
        Some(path) => orcestra_plan::io::load_scene(path).input(),
        None => Ok(orcestra_plan::default_scene()),
    }
}

/// The scene's robot to teach on: `--robot-id` when given (added at `--at` when the scene
/// has no robot of that id), else the scene's one robot of the model, else a new one named
/// by the model key.
fn teach_robot(scene: &mut Scene, model: &RobotModel, id: Option<&str>) -> Result<String, Failure> {
    let add = |scene: &mut Scene, id: &str| {
        scene.robots.push(PlacedRobot {
            holding: None,
            tool: None,
            id: id.to_owned(),
            model: model.clone(),
            world_from_base: nalgebra::Isometry3::identity(),
            joint_positions: Vec::new(),
        });
        id.to_owned()
    };
    if let Some(id) = id {
        return match scene.robot(id) {
            Some(r) if r.model != *model => Err(bad_input(format!(
                "robot `{id}` in the scene is a {}, not a {model}",
                r.model
            ))),
            Some(_) => Ok(id.to_owned()),
            None => Ok(add(scene, id)),
        };
    }
    let same: Vec<String> = scene
        .robots
        .iter()
        .filter(|r| r.model == *model)
        .map(|r| r.id.clone())
        .collect();
    match same.as_slice() {
        [] => Ok(add(scene, model.key())),
        [one] => Ok(one.clone()),
        many => Err(bad_input(format!(
            "the scene has {} robots of model {model} ({}): say which with --robot-id",
            many.len(),
            many.join(", ")
        ))),
    }
}

/// The taught motion from `--waypoints`, in the world frame.
fn taught_motion(model: &RobotModel, waypoints: &str) -> Result<PlanMotion, Failure> {
    match model.embodiment() {
        Embodiment::Manipulator => Ok(PlanMotion::ArmTcpPath {
            world_tcp_targets: args::points3(waypoints, "waypoints")
                .map_err(|e| bad_input(format!("{e:#}")))?
                .into_iter()
                .map(|position| WorldTcpTarget {
                    gripper: None,
                    position,
                    orientation: None,
                    note: "taught".into(),
                    joints: None,
                })
                .collect(),
        }),
        Embodiment::MobileBase => Ok(PlanMotion::BaseRoute {
            world_route_points: waypoints
                .split(';')
                .filter(|s| !s.trim().is_empty())
                .enumerate()
                .map(|(i, p)| match args::numbers(p) {
                    Ok(v) if v.len() == 2 || v.len() == 3 => Ok([v[0], v[1]]),
                    Ok(v) => Err(bad_input(format!(
                        "route point {}: needs x,y (got {} values)",
                        i + 1,
                        v.len()
                    ))),
                    Err(e) => Err(bad_input(format!("route point {}: {e:#}", i + 1))),
                })
                .collect::<Result<_, _>>()?,
        }),
        Embodiment::Humanoid => Err(bad_input(
            "teach takes arm TCP waypoints or base route points; humanoid reaches come from `orcestra plan`",
        )),
    }
}

/// Runs `orcestra teach`: the taught path is validated against the scene (reach, IK
/// pre-solve, collisions with the scene, the floor, other robots and itself, limits) like
/// the desktop's teaching; only a valid one is saved.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let model = RobotModel::from_key(&args.robot).ok_or_else(|| {
        bad_input(format!(
            "unknown robot `{}`; use ur3, kr600_fortec or scout_v2",
            args.robot
        ))
    })?;
    let mut scene = load_scene(args.scene.as_ref())?;
    let [x, y, yaw] = args::fixed::<3>(&args.at, "at").map_err(|e| bad_input(format!("{e:#}")))?;
    let motion = taught_motion(&model, &args.waypoints)?;
    let robot_id = teach_robot(&mut scene, &model, args.robot_id.as_deref())?;
    let name = args.name.clone().unwrap_or_else(|| {
        args.out.file_stem().map_or_else(
            || "episode".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        )
    });
    let q0 = match (&args.q0, model.embodiment()) {
        (Some(text), _) => {
            Some(args::numbers(text).map_err(|e| bad_input(format!("--q0: {e:#}")))?)
        }
        (None, Embodiment::Manipulator) => {
            Some(orcestra_robot_model::catalogue::home_configuration(&model).to_vec())
        }
        (None, _) => None,
    };
    let request = TeachRequest {
        name,
        robot_id,
        placement: Some(Placement { x, y, yaw }),
        q0,
        motion,
        playback_rate: args.rate,
    };
    let taught = match teach_in_scene(scene, &request) {
        Ok(taught) => taught,
        Err(PipelineError::Rejected(report)) => {
            eprintln!("the taught path is rejected where the robot stands:");
            for reason in report.reasons() {
                if !matches!(reason, orcestra_plan::RejectionReason::Skipped { .. }) {
                    eprintln!("  - {reason}");
                }
            }
            return Ok(Outcome::Rejected);
        }
        Err(e @ (PipelineError::InvalidStart { .. } | PipelineError::InvalidOption(_))) => {
            return Err(e).input();
        }
        Err(e) => return Err(e).task(),
    };
    orcestra_plan::io::save(&args.out, &taught.episode).input()?;
    let summary = summary(&args.out, &taught);
    if args.json {
        print_json(&summary);
    } else {
        println!(
            "taught {} ({}): {} waypoints, {} samples, {:.2} s, path {:.3} m, peak joint speed {:.3} rad/s",
            summary.episode,
            summary.model,
            summary.waypoints,
            summary.samples,
            summary.duration_s,
            summary.path_length_m,
            summary.peak_joint_speed_rad_s
        );
        if let Some(note) = &summary.path_note {
            println!("note: {note}");
        }
    }
    Ok(Outcome::Ok)
}

/// What `teach` prints about a taught episode, from its validated preview.
fn summary(out: &std::path::Path, taught: &TaughtEpisode) -> TeachSummary {
    let length = |path: &[[f64; 3]]| {
        path.windows(2)
            .map(|w| (Vector3::from(w[1]) - Vector3::from(w[0])).norm())
            .sum::<f64>()
    };
    let (samples, duration_s, peak, path_length_m) = match &taught.preview {
        Preview::Arm {
            joint_trajectory,
            world_tcp_path,
            duration_s,
            peak_joint_speed_rad_s,
            ..
        } => (
            joint_trajectory.points.len(),
            *duration_s,
            *peak_joint_speed_rad_s,
            length(world_tcp_path),
        ),
        Preview::Base { route, .. } => (
            route.world_points.len(),
            0.0,
            0.0,
            orcestra_kinematics::mobile::route_length(route),
        ),
        Preview::Humanoid {
            joint_trajectory,
            world_hand_path,
            duration_s,
            ..
        } => (
            joint_trajectory.points.len(),
            *duration_s,
            0.0,
            length(world_hand_path),
        ),
    };
    TeachSummary {
        episode: out.display().to_string(),
        model: taught.episode.model.to_string(),
        waypoints: taught.episode.waypoint_count(),
        samples,
        duration_s,
        peak_joint_speed_rad_s: peak,
        path_length_m,
        arm_path: match &taught.preview {
            Preview::Arm { path, .. } => Some(*path),
            _ => None,
        },
        path_note: taught.preview.path_note().map(str::to_owned),
    }
}
