//! Episode replay on the twin: load → robot to `q0` → the episode's motion relative to the
//! robot's *current* base pose → completed or aborted, with tracking figures.
//!
//! The replay plan comes from [`orcestra_kinematics::episode::plan_replay`] with the robot as
//! it stands in the twin now ([`TwinWorld::placed_robot`]): an arm re-derives its joint
//! trajectory from the base-frame waypoints (so a repositioned arm runs the same joint
//! motion and its world TCP moves with the base), a mobile base gets its route carried into
//! the world through its current pose, a humanoid its hand targets through its pelvis pose.

use nalgebra::Isometry3;
use orcestra_kinematics::episode::{EpisodeError, ReplayPlan, plan_replay};
use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_plan::Episode;
use serde::Serialize;

use crate::error::PhysicsError;
use crate::exec::ExecutionOptions;
use crate::humanoid::BalanceCheck;
use crate::report::{
    AbortReason, ClampedTarget, ExecutionReport, Outcome, PlanarPose, TrackingFigures,
};
use crate::world::TwinWorld;

/// How a replay runs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReplayOptions {
    /// Options of every execution the replay runs (limits, collisions, sampling).
    pub execution: ExecutionOptions,
}

/// The result of an episode replay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayReport {
    /// Episode name.
    pub episode: String,
    /// Robot that replayed it.
    pub robot_id: String,
    /// Completed, or aborted with the reason.
    pub outcome: Outcome,
    /// Tracking of the episode's motion (arm trajectory, or the humanoid's reaches merged).
    pub tracking: TrackingFigures,
    /// Tracking of the move to `q0`.
    pub to_q0_tracking: Option<TrackingFigures>,
    /// Simulated world TCP against the plan's world TCP samples (arms), RMS, m.
    pub world_tcp_rms_m: Option<f64>,
    /// ... and the largest deviation, m.
    pub world_tcp_max_m: Option<f64>,
    /// Planned world TCP positions, one per trajectory point (arms), m.
    pub world_tcp_targets: Vec<[f64; 3]>,
    /// Joint targets beyond the limits, clamped (all executions).
    pub clamped_targets: Vec<ClampedTarget>,
    /// Simulated seconds of the whole replay.
    pub simulated_s: f64,
    /// Physics steps of the whole replay.
    pub steps: u64,
    /// Base pose on the floor at the end.
    pub final_base_pose: PlanarPose,
    /// Distance to the route's last point at the end (mobile base), m.
    pub final_goal_distance_m: Option<f64>,
    /// Hand-to-target distance at the end of each reach (humanoid), m.
    pub hand_errors_m: Vec<f64>,
    /// Balance check after each reach (humanoid).
    pub balance: Vec<BalanceCheck>,
}

fn merge(a: &TrackingFigures, b: &TrackingFigures) -> TrackingFigures {
    if a.samples == 0 {
        return b.clone();
    }
    if b.samples == 0 || a.joint_names != b.joint_names {
        return if b.samples == 0 { a.clone() } else { b.clone() };
    }
    let (na, nb) = (a.samples as f64, b.samples as f64);
    let rms = |x: f64, y: f64| ((x * x * na + y * y * nb) / (na + nb)).sqrt();
    TrackingFigures {
        tcp_rms_m: rms(a.tcp_rms_m, b.tcp_rms_m),
        tcp_max_m: a.tcp_max_m.max(b.tcp_max_m),
        joint_names: a.joint_names.clone(),
        joint_rms_rad: a
            .joint_rms_rad
            .iter()
            .zip(&b.joint_rms_rad)
            .map(|(x, y)| rms(*x, *y))
            .collect(),
        joint_max_rad: a
            .joint_max_rad
            .iter()
            .zip(&b.joint_max_rad)
            .map(|(x, y)| x.max(*y))
            .collect(),
        samples: a.samples + b.samples,
    }
}

/// Replays `episode` on robot `robot_id` of `world`: to `q0`, then the motion relative to the
/// robot's current base pose. Errors for inputs that cannot be replayed at all (unknown
/// robot, other model, a malformed episode); an episode with non-finite numbers, a
/// collision, a limit or an unstable state end as [`Outcome::Aborted`].
pub fn replay_episode(
    world: &mut TwinWorld,
    episode: &Episode,
    robot_id: &str,
    options: &ReplayOptions,
) -> Result<ReplayReport, PhysicsError> {
    let model = world.robot_model(robot_id)?.clone();
    if model != episode.model {
        return Err(PhysicsError::ModelMismatch {
            robot: robot_id.to_owned(),
            episode: episode.model.to_string(),
            robot_model: model.to_string(),
        });
    }
    let placed = world.placed_robot(robot_id)?;
    let start_time = world.time_s();
    let start_steps = world.steps();
    let mut report = ReplayReport {
        episode: episode.name.clone(),
        robot_id: robot_id.to_owned(),
        outcome: Outcome::Completed,
        tracking: TrackingFigures::default(),
        to_q0_tracking: None,
        world_tcp_rms_m: None,
        world_tcp_max_m: None,
        world_tcp_targets: Vec::new(),
        clamped_targets: Vec::new(),
        simulated_s: 0.0,
        steps: 0,
        final_base_pose: world.planar_base(world.robot_index(robot_id)?),
        final_goal_distance_m: None,
        hand_errors_m: Vec::new(),
        balance: Vec::new(),
    };
    let plan = match plan_replay(episode, &placed, &placed.joint_positions) {
        Ok(plan) => plan,
        Err(e @ (EpisodeError::NonFiniteWaypoint { .. } | EpisodeError::NonFiniteBase)) => {
            report.outcome = Outcome::Aborted {
                reason: AbortReason::NonFinite {
                    what: e.to_string(),
                },
            };
            return Ok(report);
        }
        Err(e) => {
            let mut what = e.to_string();
            let mut source = std::error::Error::source(&e);
            while let Some(s) = source {
                what.push_str(&format!(": {s}"));
                source = s.source();
            }
            return Err(PhysicsError::Episode {
                robot: robot_id.to_owned(),
                what,
            });
        }
    };
    let opts = &options.execution;
    let mut last: Option<ExecutionReport>;
    let absorb = |report: &mut ReplayReport, exec: &ExecutionReport| {
        report
            .clamped_targets
            .extend(exec.clamped_targets.iter().cloned());
        report.outcome = exec.outcome.clone();
        exec.outcome.is_completed()
    };
    match plan {
        ReplayPlan::Arm {
            to_q0,
            path,
            world_tcp_samples,
        } => {
            let exec = world.execute_joint_trajectory_with(robot_id, &to_q0, opts, None)?;
            report.to_q0_tracking = Some(exec.tracking.clone());
            if absorb(&mut report, &exec) {
                let dt = world.options().dt;
                let mut simulated: Vec<Isometry3<f64>> = Vec::new();
                let mut record = |w: &TwinWorld| {
                    if let Ok(Some(p)) = w.tool_pose(robot_id) {
                        simulated.push(p);
                    }
                };
                let exec = world.execute_joint_trajectory_with(
                    robot_id,
                    &path.trajectory,
                    opts,
                    Some(&mut record),
                )?;
                report.tracking = exec.tracking.clone();
                // Simulated TCP at each trajectory point's time against the planned world pose.
                let mut sq = 0.0;
                let mut max: f64 = 0.0;
                let mut n = 0usize;
                for (point, planned) in path.trajectory.points.iter().zip(&world_tcp_samples) {
                    let step = (point.time_from_start / dt).round() as usize;
                    if let Some(sim) = step.checked_sub(1).and_then(|s| simulated.get(s)) {
                        let d = (sim.translation.vector - planned.translation.vector).norm();
                        sq += d * d;
                        max = max.max(d);
                        n += 1;
                    }
                }
                if n > 0 {
                    report.world_tcp_rms_m = Some((sq / n as f64).sqrt());
                    report.world_tcp_max_m = Some(max);
                }
                report.world_tcp_targets = world_tcp_samples
                    .iter()
                    .map(|p| [p.translation.x, p.translation.y, p.translation.z])
                    .collect();
                absorb(&mut report, &exec);
                last = Some(exec);
            } else {
                last = Some(exec);
            }
        }
        ReplayPlan::Base { route } => {
            let exec = world.drive_route_with(robot_id, &route, opts, None)?;
            report.final_goal_distance_m = exec.final_goal_distance_m;
            absorb(&mut report, &exec);
            last = Some(exec);
        }
        ReplayPlan::Humanoid {
            hand,
            q0,
            world_hand_targets,
        } => {
            let r = world.robot_index(robot_id)?;
            let (names, limits, q_now) = {
                let robot = &world.robots[r];
                (
                    robot.joint_names.clone(),
                    robot.limits.clone(),
                    world.robot_joint_positions(r),
                )
            };
            let to_q0 =
                joint_trajectory_to_start(&names, &q_now, &q0, &limits, episode.playback_rate)
                    .map_err(|e| PhysicsError::Episode {
                        robot: robot_id.to_owned(),
                        what: format!("the move to q0 could not be timed: {e}"),
                    })?;
            let exec = world.execute_joint_trajectory_with(robot_id, &to_q0, opts, None)?;
            report.to_q0_tracking = Some(exec.tracking.clone());
            let mut ok = absorb(&mut report, &exec);
            last = Some(exec);
            for target in world_hand_targets {
                if !ok {
                    break;
                }
                let reach = world.reach(robot_id, hand, target, episode.playback_rate, opts)?;
                report.tracking = merge(&report.tracking, &reach.execution.tracking);
                report.hand_errors_m.push(reach.hand_error_m);
                report.balance.push(reach.balance.clone());
                ok = absorb(&mut report, &reach.execution);
                if ok && !reach.balance.balanced {
                    ok = false;
                    report.outcome = Outcome::Aborted {
                        reason: AbortReason::Unstable {
                            what: format!(
                                "centre of mass {:.3} m inside the support polygon, {:.3} m required",
                                reach.balance.margin_m, reach.balance.required_margin_m
                            ),
                        },
                    };
                }
                last = Some(reach.execution);
            }
        }
    }
    if let Some(exec) = last {
        report.final_base_pose = exec.final_base_pose;
    }
    report.simulated_s = world.time_s() - start_time;
    report.steps = world.steps() - start_steps;
    tracing::info!(
        episode = %report.episode,
        robot = robot_id,
        completed = report.outcome.is_completed(),
        tcp_rms_m = report.tracking.tcp_rms_m,
        "episode replayed"
    );
    Ok(report)
}
