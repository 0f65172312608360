//! Arm plans with gripper actions (pick, place, relocate): every grasp waypoint becomes the
//! approach, the grasp and the lift of a grasp planned from the object's shape
//! (`orcestra_grasp`), every release waypoint the lowering onto the placement, the release
//! and the retreat. The whole motion is planned in joint space phase by phase — free, the
//! tool closing in on the object it may touch, the object held (its solid swept with the
//! arm), the retreat — and the arm holds still through each gripper action's dwell, at the
//! times the trajectory's `gripper_events` name. What validation sweeps is what the twin
//! runs, dwell and events included.

use nalgebra::{Isometry3, UnitQuaternion};
use orcestra_grasp::{Grasp, GraspOptions, PlaceTarget, Placement};
use orcestra_kinematics::TcpWaypoint;
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_kinematics::presolve::{PresolveOptions, presolve_arm_path};
use orcestra_plan::{
    ArmPath, GripperAction, GripperEvent, JointTrajectory, PlacedRobot, RejectionReason,
    WorldTcpTarget,
};
use serde::Serialize;

use super::arm::{SWEEP_JOINT_STEP_RAD, arm_of};
use super::arm_plan::{
    ArmCollision, JointSpaceMotion, PLANNER_COARSE_STEP_RAD, PlanningOptions, joint_space_motion,
    joint_targets, tool_freedom, xyzw,
};
use super::attachments::{Attachments, Carried, object_geometry};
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

/// What a motion arriving at a target may touch and carries.
#[derive(Debug, Clone, PartialEq)]
struct Phase {
    carried: Option<String>,
    ignore: Option<String>,
}

/// One target of the expanded plan.
struct Step {
    world_from_tcp: Option<Isometry3<f64>>,
    position: [f64; 3],
    /// A recorded configuration to reach it in (an episode's branch).
    joints: Option<Vec<f64>>,
    /// Reached on a straight TCP line from the step before (approach, lift, lowering,
    /// retreat), not in joint space.
    straight: bool,
    action: Option<GripperAction>,
    phase: Phase,
}

/// The expanded plan of one grasp/placement choice.
struct Expansion {
    steps: Vec<Step>,
    grasps: Vec<PlannedGrasp>,
    /// `tcp_from_object` of every grasp, by object label.
    holds: Vec<(String, Isometry3<f64>)>,
}

/// Refuses out-of-order gripper actions: a release with nothing held, a grasp while
/// holding, one object grasped twice.
fn check_sequence(robot: &PlacedRobot, world_targets: &[WorldTcpTarget]) -> Vec<RejectionReason> {
    let mut holding = robot.holding.clone();
    let mut reasons = Vec::new();
    for (index, target) in world_targets.iter().enumerate() {
        match (&target.gripper, &holding) {
            (Some(GripperAction::Grasp { object }), Some(held)) => {
                reasons.push(RejectionReason::GripperSequence {
                    index,
                    detail: format!("a grasp of `{object}` while the gripper holds `{held}`"),
                });
            }
            (Some(GripperAction::Grasp { object }), None) => holding = Some(object.clone()),
            (Some(GripperAction::Release), None) => {
                reasons.push(RejectionReason::GripperSequence {
                    index,
                    detail: "a release, but the gripper holds nothing".into(),
                });
            }
            (Some(GripperAction::Release), Some(_)) => holding = None,
            (None, _) => {}
        }
    }
    reasons
}

/// The grasp an arm already holds an object with (the scene's `holding`): the object
/// where it is now relative to the TCP.
fn current_hold(model: &SceneModel, robot: &PlacedRobot, arm: &ArmKinematics) -> Option<Grasp> {
    let label = robot.holding.as_ref()?;
    let object = model.scene().objects.iter().find(|o| &o.label == label)?;
    let q = model.current_joints(robot);
    let world_from_tcp = robot.world_from_base * arm.chain().fk(&q);
    Some(Grasp {
        object: label.clone(),
        style: orcestra_grasp::GraspStyle::TopDown,
        world_from_tcp,
        world_from_pre_grasp: world_from_tcp,
        world_from_lift: world_from_tcp,
        approach_opening_m: 0.0,
        object_width_m: 0.0,
        tcp_from_object: world_from_tcp.inverse() * object.world_from_object,
    })
}

fn position_of(pose: &Isometry3<f64>) -> [f64; 3] {
    let t = pose.translation.vector;
    [t.x, t.y, t.z]
}

fn style_name(style: orcestra_grasp::GraspStyle) -> &'static str {
    use orcestra_grasp::GraspStyle as S;
    match style {
        S::TopDown => "top_down",
        S::AlongHandle => "along_handle",
        S::AcrossNarrowSide => "across_narrow_side",
        S::VacuumTop => "vacuum_top",
    }
}

/// The recorded TCP pose of a target that has an orientation (an episode's).
fn fixed_pose(target: &WorldTcpTarget) -> Option<Isometry3<f64>> {
    let [x, y, z, w] = target.orientation?;
    let rotation = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z));
    Some(Isometry3::from_parts(target.position.into(), rotation))
}

/// Candidates whose tool poses are free first (stable: the planner's order otherwise).
fn free_first<T>(candidates: Vec<T>, free: impl Fn(&T) -> bool) -> Vec<T> {
    let (mut good, bad): (Vec<T>, Vec<T>) = candidates.into_iter().partition(|c| free(c));
    good.extend(bad);
    good
}

/// Whether the open tool, the TCP at each of `world_from_tcps`, touches nothing but the
/// object `attachments` lets it touch.
fn tool_free(
    model: &SceneModel,
    robot: &PlacedRobot,
    attachments: &Attachments,
    flange_from_tcp: &Isometry3<f64>,
    world_from_tcps: &[Isometry3<f64>],
) -> bool {
    let tcp_from_flange = flange_from_tcp.inverse();
    world_from_tcps.iter().all(|pose| {
        attachments
            .check_at_flange(model, robot, &(pose * tcp_from_flange), 0, 0.0)
            .is_none()
    })
}

/// Candidate grasps and placements of every gripper action, in plan order.
enum Choices {
    Grasp(Vec<Grasp>),
    Place(Vec<Placement>),
}

/// Plans every grasp's candidates and every release's placements (placed with the grasp
/// held at that point: the first candidate's hold).
fn choices(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    world_targets: &[WorldTcpTarget],
    options: &GraspOptions,
) -> Result<Vec<Option<Choices>>, Vec<RejectionReason>> {
    let collision = ArmCollision::new(model, robot, arm.chain(), &model.current_joints(robot))
        .map_err(|r| vec![r])?;
    let base = collision.attachments();
    let tool = base.tool().cloned().ok_or_else(|| {
        vec![RejectionReason::NoGripper {
            robot_id: robot.id.clone(),
            detail: "no tool is mounted (the scene's `tool` for this robot)".into(),
        }]
    })?;
    let scene = model.scene();
    let mut held = current_hold(model, robot, arm);
    let mut reasons = Vec::new();
    let mut out = Vec::with_capacity(world_targets.len());
    for (index, target) in world_targets.iter().enumerate() {
        if target.orientation.is_some() {
            // Recorded poses (an episode): replayed as recorded.
            if let Some(GripperAction::Grasp { object }) = &target.gripper {
                if !scene.objects.iter().any(|o| &o.label == object) {
                    reasons.push(RejectionReason::UnknownObject {
                        index,
                        label: object.clone(),
                    });
                }
                held = None;
            }
            out.push(None);
            continue;
        }
        match &target.gripper {
            None => out.push(None),
            Some(GripperAction::Grasp { object }) => {
                match orcestra_grasp::grasp_candidates(scene, robot, &tool, object, index, options)
                    .map(|c| {
                        free_first(c, |g| {
                            let ignore = base.phase(None, Some(object.clone()));
                            tool_free(
                                model,
                                robot,
                                &ignore,
                                &tool.flange_from_tcp,
                                &[g.world_from_tcp, g.world_from_pre_grasp],
                            )
                        })
                    }) {
                    Ok(c) if !c.is_empty() => {
                        held = Some(c[0].clone());
                        out.push(Some(Choices::Grasp(c)));
                    }
                    Ok(_) => {
                        reasons.push(RejectionReason::NoGrasp {
                            label: object.clone(),
                            detail: "no grasp candidate".into(),
                        });
                        out.push(None);
                    }
                    Err(r) => {
                        reasons.push(r);
                        out.push(None);
                    }
                }
            }
            Some(GripperAction::Release) => {
                let Some(grasp) = held.take() else {
                    out.push(None);
                    continue;
                };
                let point = PlaceTarget::Point(target.position);
                let ignore = base.phase(None, Some(grasp.object.clone()));
                match orcestra_grasp::placement_candidates(
                    scene, robot, &grasp, &point, index, options,
                )
                .map(|c| {
                    free_first(c, |p| {
                        tool_free(
                            model,
                            robot,
                            &ignore,
                            &tool.flange_from_tcp,
                            &[
                                p.world_from_tcp,
                                p.world_from_pre_place,
                                p.world_from_retreat,
                            ],
                        )
                    })
                }) {
                    Ok(p) if !p.is_empty() => out.push(Some(Choices::Place(p))),
                    Ok(_) => {
                        reasons.push(RejectionReason::PlacementUnsupported {
                            label: grasp.object.clone(),
                            position: target.position,
                            detail: "no placement candidate".into(),
                        });
                        out.push(None);
                    }
                    Err(r) => {
                        reasons.push(r);
                        out.push(None);
                    }
                }
            }
        }
    }
    if reasons.is_empty() {
        Ok(out)
    } else {
        Err(reasons)
    }
}

/// The expanded steps for one choice of candidate per action (`pick[k]` indexes the
/// candidates of action `k`, clamped).
fn expand(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    world_targets: &[WorldTcpTarget],
    choices: &[Option<Choices>],
    pick: &[usize],
) -> Expansion {
    let mut held = current_hold(model, robot, arm);
    let mut phase = Phase {
        carried: held.as_ref().map(|g| g.object.clone()),
        ignore: held.as_ref().map(|g| g.object.clone()),
    };
    let mut steps = Vec::new();
    let mut grasps: Vec<PlannedGrasp> = Vec::new();
    let mut holds = Vec::new();
    if let Some(g) = &held {
        holds.push((g.object.clone(), g.tcp_from_object));
    }
    let step = |pose: Isometry3<f64>, straight: bool, action, phase: &Phase| Step {
        world_from_tcp: Some(pose),
        position: position_of(&pose),
        joints: None,
        straight,
        action,
        phase: phase.clone(),
    };
    let mut action_index = 0;
    let mut release_pending = false;
    for (target, choice) in world_targets.iter().zip(choices) {
        let k = pick.get(action_index).copied().unwrap_or(0);
        match choice {
            None => {
                let fixed = fixed_pose(target);
                // A recorded (episode) grasp or release: its pose as recorded, the phases
                // around it as for a planned one.
                if let Some(GripperAction::Grasp { object }) = &target.gripper {
                    phase.ignore = Some(object.clone());
                }
                steps.push(Step {
                    world_from_tcp: fixed,
                    position: target.position,
                    joints: target.joints.clone(),
                    straight: false,
                    action: target.gripper.clone(),
                    phase: phase.clone(),
                });
                match &target.gripper {
                    Some(GripperAction::Grasp { object }) => {
                        if let Some(pose) = fixed
                            && let Some(o) =
                                model.scene().objects.iter().find(|o| &o.label == object)
                        {
                            holds.push((object.clone(), pose.inverse() * o.world_from_object));
                        }
                        phase.carried = Some(object.clone());
                    }
                    Some(GripperAction::Release) => {
                        phase.carried = None;
                        release_pending = true;
                    }
                    None if release_pending => {
                        phase.ignore = None;
                        release_pending = false;
                    }
                    None => {}
                }
            }
            Some(Choices::Grasp(candidates)) => {
                action_index += 1;
                let g = &candidates[k.min(candidates.len() - 1)];
                steps.push(step(g.world_from_pre_grasp, false, None, &phase));
                phase.ignore = Some(g.object.clone());
                grasps.push(PlannedGrasp {
                    object: g.object.clone(),
                    style: style_name(g.style).to_owned(),
                    approach_opening_m: g.approach_opening_m,
                    object_width_m: g.object_width_m,
                    grasp_target: steps.len(),
                    release_target: None,
                    support: None,
                    planned_position: None,
                });
                let action = Some(GripperAction::Grasp {
                    object: g.object.clone(),
                });
                steps.push(step(g.world_from_tcp, true, action, &phase));
                phase.carried = Some(g.object.clone());
                steps.push(step(g.world_from_lift, true, None, &phase));
                holds.push((g.object.clone(), g.tcp_from_object));
                held = Some(g.clone());
            }
            Some(Choices::Place(candidates)) => {
                action_index += 1;
                let p = &candidates[k.min(candidates.len() - 1)];
                let label = held.take().map(|g| g.object).unwrap_or_default();
                steps.push(step(p.world_from_pre_place, false, None, &phase));
                if let Some(planned) = grasps.iter_mut().rev().find(|g| g.object == label) {
                    planned.release_target = Some(steps.len());
                    planned.support = Some(p.support.clone());
                    // Where it comes to rest: released `release_drop_m` above its support.
                    let mut rest = position_of(&p.world_from_object);
                    rest[2] -= GraspOptions::default().release_drop_m;
                    planned.planned_position = Some(rest);
                }
                steps.push(step(
                    p.world_from_tcp,
                    true,
                    Some(GripperAction::Release),
                    &phase,
                ));
                phase.carried = None;
                steps.push(step(p.world_from_retreat, true, None, &phase));
                phase.ignore = None;
            }
        }
    }
    Expansion {
        steps,
        grasps,
        holds,
    }
}

/// The attachments of a phase.
fn phase_attachments(
    model: &SceneModel,
    base: &Attachments,
    tool_flange_from_tcp: &Isometry3<f64>,
    holds: &[(String, Isometry3<f64>)],
    phase: &Phase,
) -> Attachments {
    let carried = phase.carried.as_ref().and_then(|label| {
        let object = model.scene().objects.iter().find(|o| &o.label == label)?;
        let tcp_from_object = holds.iter().rev().find(|(l, _)| l == label)?.1;
        Some(Carried {
            label: label.clone(),
            geometry: object_geometry(object),
            flange_from_object: tool_flange_from_tcp * tcp_from_object,
        })
    });
    base.phase(carried, phase.ignore.clone())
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

/// Plans the expanded steps phase by phase and assembles the preview.
fn plan_expansion(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    expansion: &Expansion,
    rate: f64,
    planning: &PlanningOptions,
) -> Result<Preview, Vec<RejectionReason>> {
    let q_start = model.current_joints(robot);
    let base = ArmCollision::new(model, robot, arm.chain(), &q_start).map_err(|r| vec![r])?;
    let flange_from_tcp = base
        .attachments()
        .tool()
        .map(|t| t.flange_from_tcp)
        .unwrap_or_else(Isometry3::identity);
    let base_from_world = robot.world_from_base.inverse();
    let freedom = tool_freedom(robot, planning);
    let mut trajectory: Option<JointTrajectory> = None;
    let mut events = Vec::new();
    let mut target_joints = Vec::new();
    let mut orientations: Vec<UnitQuaternion<f64>> = Vec::new();
    let mut q = q_start.clone();
    let mut first = 0;
    while first < expansion.steps.len() {
        let phase = &expansion.steps[first].phase;
        let mut end = first + 1;
        while end < expansion.steps.len()
            && !expansion.steps[first].straight
            && !expansion.steps[end].straight
            && expansion.steps[end].phase == *phase
            && expansion.steps[end - 1].action.is_none()
        {
            end += 1;
        }
        let group = &expansion.steps[first..end];
        let attachments = phase_attachments(
            model,
            base.attachments(),
            &flange_from_tcp,
            &expansion.holds,
            phase,
        );
        let collision = base.with_attachments(attachments);
        let waypoints: Vec<TcpWaypoint> = group
            .iter()
            .map(|s| TcpWaypoint {
                position: base_from_world * nalgebra::Point3::from(s.position),
                orientation: s
                    .world_from_tcp
                    .map(|p| base_from_world.rotation * p.rotation),
            })
            .collect();
        let recorded: Vec<Option<Vec<f64>>> = group.iter().map(|s| s.joints.clone()).collect();
        let targets = joint_targets(&waypoints, &recorded);
        let motion = if group[0].straight {
            straight_motion(arm, &collision, &q, &waypoints, rate)
        } else {
            phase_motion(arm, &collision, &q, &targets, &freedom, planning, rate)
        };
        let motion = motion.map_err(|mut reasons| {
            for r in &mut reasons {
                renumber(r, first);
            }
            reasons
        })?;
        let JointSpaceMotion {
            plan,
            trajectory: mut part,
        } = motion;
        if let Some(last) = part.points.last().cloned()
            && let Some(action) = &group[group.len() - 1].action
        {
            let dwell = match action {
                GripperAction::Grasp { .. } => GRASP_DWELL_S,
                GripperAction::Release => RELEASE_DWELL_S,
            };
            let offset = trajectory.as_ref().map_or(0.0, JointTrajectory::duration);
            events.push(GripperEvent {
                time_from_start: offset + last.time_from_start,
                dwell_s: dwell,
                action: action.clone(),
            });
            part.points.push(hold_point(&last, dwell));
        }
        q = plan.target_joints.last().cloned().unwrap_or(q);
        target_joints.extend(plan.target_joints);
        orientations.extend(plan.target_orientations);
        trajectory = Some(match trajectory {
            None => part,
            Some(t) => sweep::concatenate(t, part),
        });
        first = end;
    }
    let mut joint_trajectory = trajectory.unwrap_or_default();
    joint_trajectory.gripper_events = events;
    Ok(preview(
        robot,
        arm,
        expansion,
        joint_trajectory,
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
