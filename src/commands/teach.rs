//! `orcestra teach`: waypoints → spline → IK pre-solve → robot-relative episode on disk.

use std::path::PathBuf;

use orcestra_kinematics::episode::{EpisodeSpec, teach_arm_episode, teach_base_episode};
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_plan::{Embodiment, RobotModel, Scene, WorldTcpTarget, planar_pose};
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
    /// Robot id recorded in the episode (default: the model key).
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
}

/// The default scene shipped in `assets/scenes/`.
pub fn default_scene_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.json")
}

/// Loads `--scene` or the default scene.
pub fn load_scene(path: Option<&PathBuf>) -> Result<Scene, Failure> {
    let path = path.cloned().unwrap_or_else(default_scene_path);
    orcestra_plan::io::load_scene(&path).input()
}

/// Runs `orcestra teach`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let model = RobotModel::from_key(&args.robot).ok_or_else(|| {
        bad_input(format!(
            "unknown robot `{}`; use ur3, kr600_fortec or scout_v2",
            args.robot
        ))
    })?;
    let scene = load_scene(args.scene.as_ref())?;
    let [x, y, yaw] = args::fixed::<3>(&args.at, "at").map_err(|e| bad_input(format!("{e:#}")))?;
    let (z, _) = scene.support_at(x, y);
    let name = args.name.clone().unwrap_or_else(|| {
        args.out.file_stem().map_or_else(
            || "episode".to_owned(),
            |s| s.to_string_lossy().into_owned(),
        )
    });
    let spec = EpisodeSpec {
        name,
        robot_id: args
            .robot_id
            .clone()
            .unwrap_or_else(|| model.key().to_owned()),
        model: model.clone(),
        world_from_base: planar_pose(x, y, z, yaw),
        playback_rate: args.rate,
    };
    let summary = match model.embodiment() {
        Embodiment::Manipulator => {
            let arm = ArmKinematics::for_model(&model).input()?;
            let q0 = match &args.q0 {
                Some(text) => args::numbers(text).map_err(|e| bad_input(format!("--q0: {e:#}")))?,
                None => orcestra_robot_model::catalogue::home_configuration(&model).to_vec(),
            };
            let targets: Vec<WorldTcpTarget> = args::points3(&args.waypoints, "waypoints")
                .map_err(|e| bad_input(format!("{e:#}")))?
                .into_iter()
                .map(|position| WorldTcpTarget {
                    position,
                    orientation: None,
                    note: "taught".into(),
                })
                .collect();
            let (episode, path) = teach_arm_episode(&spec, &arm, &q0, &targets).task()?;
            orcestra_plan::io::save(&args.out, &episode).input()?;
            TeachSummary {
                episode: args.out.display().to_string(),
                model: model.to_string(),
                waypoints: episode.waypoint_count(),
                samples: path.trajectory.points.len(),
                duration_s: path.duration,
                peak_joint_speed_rad_s: path.peak_joint_speed,
                path_length_m: path.arc_length.last().copied().unwrap_or(0.0),
            }
        }
        Embodiment::MobileBase => {
            let points: Vec<[f64; 2]> = args
                .waypoints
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
                .collect::<Result<_, _>>()?;
            let (episode, route) = teach_base_episode(&spec, &points).task()?;
            orcestra_plan::io::save(&args.out, &episode).input()?;
            TeachSummary {
                episode: args.out.display().to_string(),
                model: model.to_string(),
                waypoints: episode.waypoint_count(),
                samples: route.world_points.len(),
                duration_s: 0.0,
                peak_joint_speed_rad_s: 0.0,
                path_length_m: orcestra_kinematics::mobile::route_length(&route),
            }
        }
        Embodiment::Humanoid => {
            return Err(bad_input(
                "teach takes arm TCP waypoints or base route points; humanoid reaches come from `orcestra plan`",
            ));
        }
    };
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
    }
    Ok(Outcome::Ok)
}
