//! `feasible_e(P)`: is the plan realisable by this embodiment? Each embodiment has its own
//! check; each returns either the preview (the exact motion that will run) or every reason
//! it is not realisable.
//!
//! - Manipulators ([`arm`]): reach of every waypoint, no waypoint inside an obstacle, then
//!   the path: a taught TCP path pre-solved from the arm's branch (else from another branch
//!   at its first waypoint, else the joint-space path through the same waypoints, labelled),
//!   or a language plan's joint-space path ([`arm_plan`]: IK over all branches and free
//!   tool orientations, straight joint segments, RRT-Connect); the arm swept along the
//!   final trajectory against the scene, the floor and itself.
//! - Mobile base ([`base`]): route points on the floor area and outside obstacles, the
//!   go-to-goal controller's predicted path, and the base footprint swept along it.
//! - Humanoid ([`humanoid`]): reach and IK of every hand target, the arm swept against the
//!   scene, and balance (centre of mass inside the feet's support polygon) at every target.

pub mod arm;
pub mod arm_plan;
mod arm_reasons;
mod arm_start;
pub mod attachments;
pub mod base;
pub mod grasping;
pub mod humanoid;
mod sweep;

use orcestra_plan::{MetricPlan, PlacedRobot, PlanMotion, RejectionReason};

use crate::preview::Preview;
use crate::scene_model::SceneModel;

/// Outcome of `feasible_e`.
#[derive(Debug, Clone)]
pub enum Feasibility {
    /// Realisable: the motion that will run.
    Feasible(Box<Preview>),
    /// Not realisable, with every reason found.
    Infeasible(Vec<RejectionReason>),
}

/// Checks a plan whose robot is placed, whose kind suits the robot and whose waypoints are
/// finite (validation checks those first).
/// `start_joints`: where an arm moves first, rest to rest, before its path (an episode's
/// `q0`); other embodiments start where they stand.
pub fn check(
    model: &SceneModel,
    plan: &MetricPlan,
    start_joints: Option<&[f64]>,
    planning: &arm_plan::PlanningOptions,
) -> Feasibility {
    if plan.waypoint_count() == 0 {
        return Feasibility::Infeasible(vec![RejectionReason::EmptyPlan]);
    }
    let Some(robot) = model.scene().robot(&plan.robot_id) else {
        return Feasibility::Infeasible(vec![RejectionReason::NotPlaced {
            robot_id: plan.robot_id.clone(),
        }]);
    };
    let result = match &plan.motion {
        PlanMotion::ArmTcpPath { world_tcp_targets } => arm::check(
            model,
            robot,
            world_tcp_targets,
            start_joints,
            plan.playback_rate,
            plan.arm_path,
            planning,
        ),
        PlanMotion::BaseRoute { world_route_points } => {
            base::check(model, robot, world_route_points, plan.playback_rate)
        }
        PlanMotion::HumanoidReach {
            hand,
            world_hand_targets,
        } => humanoid::check(model, robot, *hand, world_hand_targets, plan.playback_rate),
    };
    match result {
        Ok(preview) => Feasibility::Feasible(Box::new(preview)),
        Err(reasons) => Feasibility::Infeasible(reasons),
    }
}

/// Whether the robot would collide — with the scene or with its own non-adjacent links —
/// standing in configuration `q` (a joint jog): the first collision as a reason, `None` when
/// it is free. Own-link pairs that already overlap in the robot's current configuration are
/// modelling slack and left out, as in the plan sweeps.
pub fn configuration_collision(
    model: &SceneModel,
    robot: &PlacedRobot,
    q: &[f64],
) -> Result<Option<RejectionReason>, crate::PipelineError> {
    let loaded = model
        .model(&robot.id)
        .ok_or_else(|| crate::PipelineError::NoDescription(robot.id.clone()))?;
    let description = loaded.description.as_ref();
    description
        .check_joint_vector(q)
        .map_err(|e| crate::PipelineError::InvalidOption(e.to_string()))?;
    let world_from_links = model.world_link_poses(robot, loaded.base_link_name(), q)?;
    let moving = sweep::links_below_first_movable(description);
    let spec = sweep::SweepSpec {
        self_pairs: sweep::self_collision_pairs(description, &model.current_joints(robot), &moving),
        moving_links: moving,
    };
    Ok(sweep::check_configuration(
        model,
        robot,
        description,
        &world_from_links,
        &spec,
        0,
    ))
}
