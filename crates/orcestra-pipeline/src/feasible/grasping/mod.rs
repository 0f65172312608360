//! Arm plans with gripper actions (pick, place, relocate): every grasp waypoint becomes the
//! approach, the grasp and the lift of a grasp planned from the object's shape
//! (`orcestra_grasp`), every release waypoint the lowering onto the placement, the release
//! and the retreat. The whole motion is planned in joint space phase by phase — free, the
//! tool closing in on the object it may touch, the object held (its solid swept with the
//! arm), the retreat — and the arm holds still through each gripper action's dwell, at the
//! times the trajectory's `gripper_events` name. What validation sweeps is what the twin
//! runs, dwell and events included.

use nalgebra::{Isometry3, UnitQuaternion};
use orcestra_grasp::GraspOptions;
use orcestra_kinematics::TcpWaypoint;
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_kinematics::presolve::{PresolveOptions, presolve_arm_path};
use orcestra_plan::{
    ArmPath, GripperAction, GripperEvent, JointTrajectory, PlacedRobot, RejectionReason,
    WorldTcpTarget,
};
use serde::Serialize;

mod expand;
use expand::{Expansion, check_sequence, choices, expand, phase_attachments, position_of};

use super::arm::{SWEEP_JOINT_STEP_RAD, arm_of};
use super::arm_plan::{
    ArmCollision, JointSpaceMotion, PLANNER_COARSE_STEP_RAD, PlanningOptions, joint_space_motion,
    joint_targets, tool_freedom, xyzw,
};
use super::sweep;
use crate::preview::Preview;
use crate::scene_model::SceneModel;

/// How long the arm holds still while the jaws close or the vacuum builds up, s.
pub const GRASP_DWELL_S: f64 = 0.6;
/// How long the arm holds still while the gripper lets go, s.
pub const RELEASE_DWELL_S: f64 = 0.5;
/// Grasp and placement candidate combinations tried before the plan is refused.
const MAX_ATTEMPTS: usize = 6;

/// A grasp and where its object goes, as the preview shows it and the twin is checked
/// against.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedGrasp {
    /// The object.
    pub object: String,
    /// How it is taken (`top_down`, `along_handle`, `across_narrow_side`, `vacuum_top`).
    pub style: String,
    /// The jaws' opening on approach, m (0 for a vacuum plate).
    pub approach_opening_m: f64,
    /// Width the jaws close on, m (0 for a vacuum plate).
    pub object_width_m: f64,
    /// Index of the grasp in the preview's targets.
    pub grasp_target: usize,
    /// Index of the release in the preview's targets, when the plan puts it down.
    pub release_target: Option<usize>,
    /// What it is put down on (`surface:table_b`, `object:black box`).
    pub support: Option<String>,
    /// Where the object's centre comes to rest on its support after the release, world m.
    pub planned_position: Option<[f64; 3]>,
}

/// Whether an arm plan has gripper actions (and is planned here).
pub fn has_gripper_actions(world_targets: &[WorldTcpTarget]) -> bool {
    world_targets.iter().any(|t| t.gripper.is_some())
}

/// Checks an arm plan with gripper actions; its preview on success.
/// An episode's `q0` comes first as a target reached in its recorded configuration.
pub fn check(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
    start_joints: Option<&[f64]>,
    playback_rate: f64,
    planning: &PlanningOptions,
) -> Result<Preview, Vec<RejectionReason>> {
    let arm = arm_of(model, robot).map_err(|r| vec![r])?;
    let with_start;
    let world_targets = match start_joints {
        Some(q0) if q0.len() == arm.chain().dof() => {
            let pose = robot.world_from_base * arm.chain().fk(q0);
            let mut targets = vec![WorldTcpTarget {
                orientation: Some(xyzw(&pose.rotation)),
                joints: Some(q0.to_vec()),
                note: "q0".into(),
                ..WorldTcpTarget::at(position_of(&pose))
            }];
            targets.extend_from_slice(world_targets);
            with_start = targets;
            &with_start[..]
        }
        _ => world_targets,
    };
    let sequence = check_sequence(robot, world_targets);
    if !sequence.is_empty() {
        return Err(sequence);
    }
    let options = GraspOptions::default();
    let choices = choices(model, robot, &arm, world_targets, &options)?;
    let actions = choices.iter().filter(|c| c.is_some()).count();
    let mut first_reasons = None;
    for attempt in 0..MAX_ATTEMPTS {
        // Attempt a: candidate a of one action in turn (0, then the first action's second
        // candidate, then the second action's, ...), the others at their best.
        let mut pick = vec![0; actions];
        if attempt > 0 && actions > 0 {
            let which = (attempt - 1) % actions;
            pick[which] = 1 + (attempt - 1) / actions;
        }
        let expansion = expand(model, robot, &arm, world_targets, &choices, &pick);
        match plan_expansion(model, robot, &arm, &expansion, playback_rate, planning) {
            Ok(preview) => return Ok(preview),
            Err(reasons) => {
                first_reasons.get_or_insert(reasons);
            }
        }
    }
    Err(first_reasons.unwrap_or_default())
}

/// Where the next group of steps starts: one straight step alone, else the steps of one
/// phase up to and including the next gripper action.
fn group_end(steps: &[expand::Step], first: usize) -> usize {
    let mut end = first + 1;
    while end < steps.len()
        && !steps[first].straight
        && !steps[end].straight
        && steps[end].phase == steps[first].phase
        && steps[end - 1].action.is_none()
    {
        end += 1;
    }
    end
}

/// The motion of one group of steps from `q`, with its phase's predicate.
#[allow(clippy::too_many_arguments)]
fn group_motion(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    base: &ArmCollision<'_>,
    expansion: &Expansion,
    group: &[expand::Step],
    q: &[f64],
    rate: f64,
    planning: &PlanningOptions,
) -> Result<JointSpaceMotion, Vec<RejectionReason>> {
    let flange_from_tcp = base
        .attachments()
        .tool()
        .map(|t| t.flange_from_tcp)
        .unwrap_or_else(Isometry3::identity);
    let attachments = phase_attachments(
        model,
        base.attachments(),
        &flange_from_tcp,
        expansion,
        &group[0].phase,
        group[0].straight,
    );
    let collision = base.with_attachments(attachments);
    let base_from_world = robot.world_from_base.inverse();
    let waypoints: Vec<TcpWaypoint> = group
        .iter()
        .map(|s| TcpWaypoint {
            position: base_from_world * nalgebra::Point3::from(s.position),
            orientation: s
                .world_from_tcp
                .map(|p| base_from_world.rotation * p.rotation),
        })
        .collect();
    if group[0].straight {
        return straight_motion(arm, &collision, q, &waypoints, rate);
    }
    let recorded: Vec<Option<Vec<f64>>> = group.iter().map(|s| s.joints.clone()).collect();
    let targets = joint_targets(&waypoints, &recorded);
    let freedom = tool_freedom(robot, planning);
    phase_motion(arm, &collision, q, &targets, &freedom, planning, rate)
}

/// The expansion with an IK branch chosen at every step a straight approach or lowering
/// starts from (pre-grasp, pre-place): the branch nearest the previous configuration from
/// which the straight moves that follow are free and within reach — the joint-space move
/// before then ends in it. Steps where no branch works keep the planner's choice (and its
/// refusal).
fn with_approach_branches(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    base: &ArmCollision<'_>,
    expansion: &Expansion,
    q_start: &[f64],
    rate: f64,
) -> Expansion {
    let mut out = expansion.clone();
    let base_from_world = robot.world_from_base.inverse();
    let mut q_previous = q_start.to_vec();
    for i in 0..out.steps.len() {
        let starts_straight = out.steps.get(i + 1).is_some_and(|s| s.straight);
        let (Some(pose), false, true) = (
            out.steps[i].world_from_tcp,
            out.steps[i].straight,
            starts_straight && out.steps[i].joints.is_none(),
        ) else {
            if let Some(q) = &out.steps[i].joints {
                q_previous = q.clone();
            }
            continue;
        };
        let mut branches = arm.all_closed_form_solutions(&(base_from_world * pose));
        branches.sort_by(|a, b| {
            sweep::largest_joint_step(&q_previous, a)
                .total_cmp(&sweep::largest_joint_step(&q_previous, b))
        });
        let straight_from = |q0: &[f64]| -> bool {
            let mut q = q0.to_vec();
            let mut k = i + 1;
            while k < out.steps.len() && out.steps[k].straight {
                let group = &out.steps[k..k + 1];
                match group_motion(
                    model,
                    robot,
                    arm,
                    base,
                    expansion,
                    group,
                    &q,
                    rate,
                    &PlanningOptions::default(),
                ) {
                    Ok(m) => q = m.plan.target_joints.last().cloned().unwrap_or(q),
                    Err(_) => return false,
                }
                k += 1;
            }
            true
        };
        let attachments = phase_attachments(
            model,
            base.attachments(),
            &base
                .attachments()
                .tool()
                .map(|t| t.flange_from_tcp)
                .unwrap_or_else(Isometry3::identity),
            expansion,
            &out.steps[i].phase,
            false,
        );
        let collision = base.with_attachments(attachments);
        if let Some(q) = branches
            .into_iter()
            .take(8)
            .find(|q| collision.is_free(q) && straight_from(q))
        {
            q_previous = q.clone();
            out.steps[i].joints = Some(q);
        }
    }
    out
}

/// Plans the expanded steps phase by phase and assembles the preview.
fn plan_expansion(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    expansion: &Expansion,
    rate: f64,
    planning: &PlanningOptions,
) -> Result<Preview, Vec<RejectionReason>> {
    let mut q = model.current_joints(robot);
    let base = ArmCollision::new(model, robot, arm.chain(), &q).map_err(|r| vec![r])?;
    let expansion = &with_approach_branches(model, robot, arm, &base, expansion, &q, rate);
    let mut trajectory = JointTrajectory::default();
    let mut events = Vec::new();
    let mut target_joints = Vec::new();
    let mut orientations: Vec<UnitQuaternion<f64>> = Vec::new();
    let mut first = 0;
    while first < expansion.steps.len() {
        let end = group_end(&expansion.steps, first);
        let group = &expansion.steps[first..end];
        let JointSpaceMotion {
            plan,
            trajectory: mut part,
        } = group_motion(
            model, robot, arm, &base, expansion, group, &q, rate, planning,
        )
        .map_err(|mut reasons| {
            reasons.iter_mut().for_each(|r| renumber(r, first));
            reasons
        })?;
        if let Some(last) = part.points.last().cloned()
            && let Some(action) = &group[group.len() - 1].action
        {
            let dwell = match action {
                GripperAction::Grasp { .. } => GRASP_DWELL_S,
                GripperAction::Release => RELEASE_DWELL_S,
            };
            events.push(GripperEvent {
                time_from_start: trajectory.duration() + last.time_from_start,
                dwell_s: dwell,
                action: action.clone(),
            });
            part.points.push(hold_point(&last, dwell));
        }
        q = plan.target_joints.last().cloned().unwrap_or(q);
        target_joints.extend(plan.target_joints);
        orientations.extend(plan.target_orientations);
        trajectory = if trajectory.points.is_empty() {
            part
        } else {
            sweep::concatenate(trajectory, part)
        };
        first = end;
    }
    trajectory.gripper_events = events;
    Ok(preview(
        robot,
        arm,
        expansion,
        trajectory,
        target_joints,
        &orientations,
    ))
}

/// A joint-space motion of one phase, planned coarse then fine, swept with the phase's
/// predicate.
fn phase_motion(
    arm: &ArmKinematics,
    collision: &ArmCollision<'_>,
    q_start: &[f64],
    targets: &[orcestra_kinematics::planning::JointTarget],
    freedom: &orcestra_kinematics::planning::ToolFreedom,
    planning: &PlanningOptions,
    rate: f64,
) -> Result<JointSpaceMotion, Vec<RejectionReason>> {
    let sweep_of = |m: &JointSpaceMotion| {
        sweep::for_each_due_sample(&m.trajectory.points, None, SWEEP_JOINT_STEP_RAD, |k, q| {
            match collision.at(k, q) {
                Some(r) => Err(vec![r]),
                None => Ok(()),
            }
        })
    };
    let plan = |step| {
        joint_space_motion(
            arm, collision, q_start, targets, freedom, planning, rate, step,
        )
        .map_err(|r| vec![r])
    };
    let coarse = plan(PLANNER_COARSE_STEP_RAD)?;
    if sweep_of(&coarse).is_ok() {
        return Ok(coarse);
    }
    let fine = plan(SWEEP_JOINT_STEP_RAD)?;
    sweep_of(&fine)?;
    Ok(fine)
}

/// The straight TCP line from the arm at `q_start` to one target (approach, lift,
/// lowering, retreat): the IK pre-solve of the taught-path machinery, swept.
fn straight_motion(
    arm: &ArmKinematics,
    collision: &ArmCollision<'_>,
    q_start: &[f64],
    waypoints: &[TcpWaypoint],
    rate: f64,
) -> Result<JointSpaceMotion, Vec<RejectionReason>> {
    let options = PresolveOptions {
        playback_rate: rate,
        ..PresolveOptions::default()
    };
    let path = presolve_arm_path(arm, q_start, waypoints, &options).map_err(|e| {
        vec![RejectionReason::IkFailed {
            index: 0,
            detail: format!("the straight approach or retreat: {e}"),
        }]
    })?;
    sweep::for_each_due_sample(
        &path.trajectory.points,
        Some((&path.arc_length, super::arm::SWEEP_SPACING_M)),
        SWEEP_JOINT_STEP_RAD,
        |k, q| match collision.at(k, q) {
            Some(r) => Err(vec![r]),
            None => Ok(()),
        },
    )?;
    let last = path
        .trajectory
        .points
        .last()
        .map(|p| p.positions.clone())
        .unwrap_or_else(|| q_start.to_vec());
    let orientation = path
        .base_from_tcp_samples
        .last()
        .map_or_else(UnitQuaternion::identity, |p| p.rotation);
    Ok(JointSpaceMotion {
        plan: orcestra_kinematics::planning::JointPlan {
            segments: Vec::new(),
            target_joints: vec![last],
            target_orientations: vec![orientation],
        },
        trajectory: path.trajectory,
    })
}

/// A waypoint index of a phase's reason made the plan's.
fn renumber(reason: &mut RejectionReason, offset: usize) {
    match reason {
        RejectionReason::Unreachable { index, .. }
        | RejectionReason::IkFailed { index, .. }
        | RejectionReason::TargetBlocked { index, .. }
        | RejectionReason::NoPath { index, .. }
        | RejectionReason::PlannerTimeout { index, .. } => *index += offset,
        _ => {}
    }
}

/// The rest point `last` held for `dwell` seconds.
fn hold_point(
    last: &orcestra_plan::JointTrajectoryPoint,
    dwell: f64,
) -> orcestra_plan::JointTrajectoryPoint {
    orcestra_plan::JointTrajectoryPoint {
        time_from_start: last.time_from_start + dwell,
        positions: last.positions.clone(),
        velocities: vec![0.0; last.positions.len()],
        accelerations: vec![0.0; last.positions.len()],
    }
}

fn preview(
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    expansion: &Expansion,
    joint_trajectory: JointTrajectory,
    target_joints: Vec<Vec<f64>>,
    orientations: &[UnitQuaternion<f64>],
) -> Preview {
    let chain = arm.chain();
    let world_tcp_path = joint_trajectory
        .points
        .iter()
        .map(|p| position_of(&(robot.world_from_base * chain.fk(&p.positions))))
        .collect();
    let peak = joint_trajectory
        .points
        .iter()
        .flat_map(|p| p.velocities.iter().map(|v| v.abs()))
        .fold(0.0, f64::max);
    let notes: Vec<String> = expansion
        .grasps
        .iter()
        .map(|g| match (&g.support, g.planned_position) {
            (Some(support), Some(p)) => format!(
                "{} ({}) put down on {support} at ({:.3}, {:.3}, {:.3})",
                g.object, g.style, p[0], p[1], p[2]
            ),
            _ => format!("{} ({}) picked and held", g.object, g.style),
        })
        .collect();
    Preview::Arm {
        robot_id: robot.id.clone(),
        duration_s: joint_trajectory.duration(),
        peak_joint_speed_rad_s: peak,
        joint_trajectory,
        path_start: 0,
        world_tcp_path,
        world_targets: expansion.steps.iter().map(|s| s.position).collect(),
        path: ArmPath::JointSpace,
        path_note: Some(format!("gripper: {}", notes.join("; "))),
        target_joints,
        world_target_orientations: orientations
            .iter()
            .map(|q| xyzw(&(robot.world_from_base.rotation * q)))
            .collect(),
        world_target_actions: expansion.steps.iter().map(|s| s.action.clone()).collect(),
        grasps: expansion.grasps.clone(),
    }
}
