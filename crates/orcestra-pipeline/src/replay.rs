//! Episode replay for front ends: put the robot where the operator wants it, then the
//! episode is a plan like any other — proposed relative to that base pose, validated (eq. 4),
//! previewed, confirmed and executed on the twin. What runs is the validated preview itself
//! (the move to `q0`, then the path), never a re-derived trajectory. Front ends call this,
//! not the physics crate.

use orcestra_physics::{BalanceCheck, ExecutionOptions, TwinWorld};
use orcestra_physics::{ClampedTarget, Outcome, PlanarPose, TrackingFigures};
use orcestra_plan::{Episode, Scene, planar_pose};
use serde::Serialize;

use crate::executor::TwinExecutor;
use crate::preview::Preview;
use crate::{Execution, Pipeline, PipelineError, PipelineOptions, Validation};

/// Where to put the robot before the replay: world `x`, `y` (m) and `yaw` (rad); it stands
/// on the support surface under that point, or on the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// World x, m.
    pub x: f64,
    /// World y, m.
    pub y: f64,
    /// Yaw about world z, rad.
    pub yaw: f64,
}

/// Moves the scene's robot `robot_id` to `placement`: it stands on the support surface under
/// that point, or on the floor (bases and humanoids are lifted onto their wheels and feet
/// when the scene is modelled). The one way front ends reposition a robot before a replay.
pub fn place_robot(
    scene: &mut Scene,
    robot_id: &str,
    Placement { x, y, yaw }: Placement,
) -> Result<(), PipelineError> {
    if ![x, y, yaw].iter().all(|v| v.is_finite()) {
        return Err(PipelineError::InvalidOption(
            "placement must be finite".into(),
        ));
    }
    let (z, _) = scene.support_at(x, y);
    let robot = scene
        .robot_mut(robot_id)
        .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
    robot.world_from_base = planar_pose(x, y, z, yaw);
    Ok(())
}

/// How a replay ran on the twin: the twin's execution of the validated preview, and how
/// closely the twin followed what the preview showed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// Episode name.
    pub episode: String,
    /// Robot that replayed it.
    pub robot_id: String,
    /// Completed, or aborted with the reason.
    pub outcome: Outcome,
    /// Drive tracking of the whole motion (the move to `q0` and the path).
    pub tracking: TrackingFigures,
    /// Simulated world TCP against the preview's world TCP path at the same instants
    /// (arms), RMS, m.
    pub world_tcp_rms_m: Option<f64>,
    /// ... and the largest deviation, m.
    pub world_tcp_max_m: Option<f64>,
    /// The preview's world TCP positions, one per trajectory point (arms), m.
    pub world_tcp_targets: Vec<[f64; 3]>,
    /// Distance between where the twin ended and where the preview ended: the TCP for an
    /// arm, the base for a mobile base (m); `None` for a humanoid.
    pub preview_end_error_m: Option<f64>,
    /// Joint targets beyond the limits, clamped.
    pub clamped_targets: Vec<ClampedTarget>,
    /// Simulated seconds of the replay.
    pub simulated_s: f64,
    /// Physics steps of the replay.
    pub steps: u64,
    /// Base pose on the floor at the end.
    pub final_base_pose: PlanarPose,
    /// Distance to the route's last point at the end (mobile base), m.
    pub final_goal_distance_m: Option<f64>,
    /// Balance at the end of the replay (humanoid).
    pub balance: Vec<BalanceCheck>,
}

/// Balance margin the twin must keep at the end of a humanoid replay, m (as validation).
const REQUIRED_BALANCE_MARGIN_M: f64 = 0.01;

/// Replays `episode` on the scene's robot with the episode's id (or `robot_id`), moved to
/// `placement` first when given: proposed relative to where the robot stands, validated
/// there like any plan, confirmed, and the validated preview executed on a twin of the same
/// scene. Fails with a typed error when the robot is not in the scene, is another model, the
/// replay is rejected ([`PipelineError::Rejected`], with the report — nothing moved), or
/// the twin cannot be built.
pub fn replay_in_scene(
    mut scene: Scene,
    episode: &Episode,
    robot_id: Option<&str>,
    placement: Option<Placement>,
) -> Result<ReplayReport, PipelineError> {
    let robot_id = robot_id.unwrap_or(&episode.robot_id).to_owned();
    if let Some(placement) = placement {
        place_robot(&mut scene, &robot_id, placement)?;
    }
    if scene.robot(&robot_id).is_none() {
        return Err(PipelineError::NotInScene(robot_id));
    }
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default())?;
    let proposal = pipeline.propose_episode(episode, Some(&robot_id))?;
    let validated = match pipeline.validate(proposal) {
        Validation::Valid(validated) => validated,
        Validation::Invalid(rejected) => {
            return Err(PipelineError::Rejected(Box::new(rejected.report().clone())));
        }
    };
    let preview = validated.preview().clone();
    let mut twin = pipeline.build_twin()?;
    tracing::info!(episode = %episode.name, robot = %robot_id, "replaying episode on the twin");
    let confirmed = pipeline.confirm(validated);
    let mut simulated_tcp: Vec<[f64; 3]> = Vec::new();
    let mut record = |w: &TwinWorld| {
        if let Ok(Some(p)) = w.tool_pose(&robot_id) {
            simulated_tcp.push(p.translation.vector.into());
        }
    };
    let mut executor = TwinExecutor {
        twin: &mut twin,
        options: ExecutionOptions::default(),
    };
    let execution = pipeline.execute_observed(confirmed, &mut executor, Some(&mut record))?;
    let dt = twin.options().dt;
    let report = match &execution {
        Execution::Done(r) | Execution::Aborted(r) => r.clone(),
    };
    let mut replay = ReplayReport {
        episode: episode.name.clone(),
        robot_id: robot_id.clone(),
        outcome: report.outcome.clone(),
        tracking: report.tracking.clone(),
        world_tcp_rms_m: None,
        world_tcp_max_m: None,
        world_tcp_targets: Vec::new(),
        preview_end_error_m: None,
        clamped_targets: report.clamped_targets.clone(),
        simulated_s: report.simulated_s,
        steps: report.steps,
        final_base_pose: report.final_base_pose,
        final_goal_distance_m: report.final_goal_distance_m,
        balance: Vec::new(),
    };
    match &preview {
        Preview::Arm {
            joint_trajectory,
            world_tcp_path,
            ..
        } => {
            let (rms, max) = tcp_deviation(joint_trajectory, world_tcp_path, &simulated_tcp, dt);
            replay.world_tcp_rms_m = rms;
            replay.world_tcp_max_m = max;
            replay.world_tcp_targets = world_tcp_path.clone();
            replay.preview_end_error_m = match (world_tcp_path.last(), twin.tool_pose(&robot_id)) {
                (Some(planned), Ok(Some(now))) => {
                    Some((now.translation.vector - nalgebra::Vector3::from(*planned)).norm())
                }
                _ => None,
            };
        }
        Preview::Base { predicted_path, .. } => {
            let end = report.final_base_pose;
            replay.preview_end_error_m = predicted_path
                .last()
                .map(|p| ((p[0] - end.x).powi(2) + (p[1] - end.y).powi(2)).sqrt());
        }
        Preview::Humanoid { .. } => {
            replay
                .balance
                .push(twin.balance(&robot_id, REQUIRED_BALANCE_MARGIN_M)?);
        }
    }
    Ok(replay)
}

/// Simulated TCP (one sample per physics step, after the step) against the planned world
/// TCP at each trajectory point's time: RMS and largest deviation, m.
fn tcp_deviation(
    trajectory: &orcestra_plan::JointTrajectory,
    planned: &[[f64; 3]],
    simulated: &[[f64; 3]],
    dt: f64,
) -> (Option<f64>, Option<f64>) {
    let (mut sq, mut max, mut n) = (0.0, 0.0_f64, 0usize);
    for (point, planned) in trajectory.points.iter().zip(planned) {
        let step = (point.time_from_start / dt).round() as usize;
        if let Some(sim) = step.checked_sub(1).and_then(|s| simulated.get(s)) {
            let d = (nalgebra::Vector3::from(*sim) - nalgebra::Vector3::from(*planned)).norm();
            sq += d * d;
            max = max.max(d);
            n += 1;
        }
    }
    if n == 0 {
        (None, None)
    } else {
        (Some((sq / n as f64).sqrt()), Some(max))
    }
}
