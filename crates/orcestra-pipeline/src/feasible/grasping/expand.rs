//! The expansion of an arm plan's gripper actions into steps: grasp candidates from
//! `orcestra_grasp` (approach, grasp, lift), placements (lowering, release, retreat), the
//! phase each step is reached in (what the tool may touch, what it carries), recorded
//! (episode) grasps replayed as recorded, and the order of gripper actions checked.

use nalgebra::{Isometry3, UnitQuaternion};
use orcestra_grasp::{Grasp, GraspOptions, PlaceTarget, Placement};
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_plan::{GripperAction, PlacedRobot, RejectionReason, WorldTcpTarget};

use super::super::arm_plan::ArmCollision;
use super::super::attachments::{Attachments, Carried, object_geometry};
use super::PlannedGrasp;
use crate::scene_model::SceneModel;

/// What a motion arriving at a target may touch and carries.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Phase {
    pub(super) carried: Option<String>,
    pub(super) ignore: Option<String>,
}

/// One target of the expanded plan.
pub(super) struct Step {
    pub(super) world_from_tcp: Option<Isometry3<f64>>,
    pub(super) position: [f64; 3],
    /// A recorded configuration to reach it in (an episode's branch).
    pub(super) joints: Option<Vec<f64>>,
    /// Reached on a straight TCP line from the step before (approach, lift, lowering,
    /// retreat), not in joint space.
    pub(super) straight: bool,
    pub(super) action: Option<GripperAction>,
    pub(super) phase: Phase,
}

/// The expanded plan of one grasp/placement choice.
pub(super) struct Expansion {
    pub(super) steps: Vec<Step>,
    pub(super) grasps: Vec<PlannedGrasp>,
    /// `tcp_from_object` of every grasp, by object label.
    pub(super) holds: Vec<(String, Isometry3<f64>)>,
}

/// Refuses out-of-order gripper actions: a release with nothing held, a grasp while
/// holding, one object grasped twice.
pub(super) fn check_sequence(
    robot: &PlacedRobot,
    world_targets: &[WorldTcpTarget],
) -> Vec<RejectionReason> {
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
pub(super) fn current_hold(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
) -> Option<Grasp> {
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

pub(super) fn position_of(pose: &Isometry3<f64>) -> [f64; 3] {
    let t = pose.translation.vector;
    [t.x, t.y, t.z]
}

pub(super) fn style_name(style: orcestra_grasp::GraspStyle) -> &'static str {
    use orcestra_grasp::GraspStyle as S;
    match style {
        S::TopDown => "top_down",
        S::AlongHandle => "along_handle",
        S::AcrossNarrowSide => "across_narrow_side",
        S::VacuumTop => "vacuum_top",
    }
}

/// The recorded TCP pose of a target that has an orientation (an episode's).
pub(super) fn fixed_pose(target: &WorldTcpTarget) -> Option<Isometry3<f64>> {
    let [x, y, z, w] = target.orientation?;
    let rotation = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z));
    Some(Isometry3::from_parts(target.position.into(), rotation))
}

/// Candidates whose tool poses are free first (stable: the planner's order otherwise).
pub(super) fn free_first<T>(candidates: Vec<T>, free: impl Fn(&T) -> bool) -> Vec<T> {
    let (mut good, bad): (Vec<T>, Vec<T>) = candidates.into_iter().partition(|c| free(c));
    good.extend(bad);
    good
}

/// Whether the open tool, the TCP at each of `world_from_tcps`, touches nothing but the
/// object `attachments` lets it touch.
pub(super) fn tool_free(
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
pub(super) enum Choices {
    Grasp(Vec<Grasp>),
    Place(Vec<Placement>),
}

/// Plans every grasp's candidates and every release's placements (placed with the grasp
/// held at that point: the first candidate's hold).
pub(super) fn choices(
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
pub(super) fn expand(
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
    let mut after_action = false;
    for (target, choice) in world_targets.iter().zip(choices) {
        let k = pick.get(action_index).copied().unwrap_or(0);
        let follows_action = std::mem::replace(&mut after_action, target.gripper.is_some());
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
                    // Recorded approach, lift, lowering and retreat: straight as planned.
                    straight: fixed.is_some() && (target.gripper.is_some() || follows_action),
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
pub(super) fn phase_attachments(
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
