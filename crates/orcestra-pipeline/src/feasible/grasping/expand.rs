//! The expansion of an arm plan's gripper actions into steps: grasp candidates from
//! `orcestra_grasp` (approach, grasp, lift), placements (lowering, release, retreat), the
//! phase each step is reached in (what the tool may touch, what it carries), recorded
//! (episode) grasps replayed as recorded, and the order of gripper actions checked.

use nalgebra::{Isometry3, UnitQuaternion};
use orcestra_grasp::{Grasp, GraspOptions, PlaceTarget, Placement};
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_plan::{GripperAction, PlacedRobot, RejectionReason, WorldTcpTarget};

use super::super::arm_plan::ArmCollision;
use super::super::attachments::{
    Attachments, CARRY_MARGIN_M, Carried, STRAIGHT_CARRY_MARGIN_M, object_geometry, resting_on,
};
use super::PlannedGrasp;
use crate::scene_model::SceneModel;

/// What a motion arriving at a target may touch and carries.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Phase {
    pub(super) carried: Option<String>,
    pub(super) ignore: Option<String>,
}

/// One target of the expanded plan.
#[derive(Clone)]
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
#[derive(Clone)]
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

/// What candidates are planned with: the scene, the robot, its tool and base attachments.
struct Planner<'a> {
    model: &'a SceneModel,
    robot: &'a PlacedRobot,
    tool: std::sync::Arc<orcestra_robot_model::LoadedTool>,
    base: Attachments,
    options: &'a GraspOptions,
}

impl Planner<'_> {
    /// The grasp candidates of `object` at waypoint `index`, free ones first.
    fn grasps(&self, object: &str, index: usize) -> Result<Vec<Grasp>, RejectionReason> {
        let scene = self.model.scene();
        let ignore = self.base.phase(None, Some(object.to_owned()));
        let candidates = orcestra_grasp::grasp_candidates(
            scene,
            self.robot,
            &self.tool,
            object,
            index,
            self.options,
        )?;
        let candidates = free_first(candidates, |g| {
            let poses = [g.world_from_tcp, g.world_from_pre_grasp];
            tool_free(
                self.model,
                self.robot,
                &ignore,
                &self.tool.flange_from_tcp,
                &poses,
            )
        });
        if candidates.is_empty() {
            return Err(RejectionReason::NoGrasp {
                label: object.to_owned(),
                detail: "no grasp candidate".into(),
            });
        }
        Ok(candidates)
    }

    /// The placements of `grasp`'s object at the release target, free ones first.
    fn placements(
        &self,
        grasp: &Grasp,
        target: &WorldTcpTarget,
        index: usize,
    ) -> Result<Vec<Placement>, RejectionReason> {
        let point = PlaceTarget::Point(target.position);
        let ignore = self.base.phase(None, Some(grasp.object.clone()));
        let candidates = orcestra_grasp::placement_candidates(
            self.model.scene(),
            self.robot,
            grasp,
            &point,
            index,
            self.options,
        )?;
        let candidates = free_first(candidates, |p| {
            let poses = [
                p.world_from_tcp,
                p.world_from_pre_place,
                p.world_from_retreat,
            ];
            tool_free(
                self.model,
                self.robot,
                &ignore,
                &self.tool.flange_from_tcp,
                &poses,
            )
        });
        if candidates.is_empty() {
            return Err(RejectionReason::PlacementUnsupported {
                label: grasp.object.clone(),
                position: target.position,
                detail: "no placement candidate".into(),
            });
        }
        Ok(candidates)
    }
}

/// Plans every grasp's candidates and every release's placements (placed with the grasp
/// held at that point: the first candidate's hold). Recorded poses (an episode's targets
/// with an orientation) are replayed as recorded.
pub(super) fn choices(
    model: &SceneModel,
    robot: &PlacedRobot,
    arm: &ArmKinematics,
    world_targets: &[WorldTcpTarget],
    options: &GraspOptions,
) -> Result<Vec<Option<Choices>>, Vec<RejectionReason>> {
    let collision = ArmCollision::new(model, robot, arm.chain(), &model.current_joints(robot))
        .map_err(|r| vec![r])?;
    let base = collision.attachments().clone();
    let tool = base.tool().cloned().ok_or_else(|| {
        vec![RejectionReason::NoGripper {
            robot_id: robot.id.clone(),
            detail: "no tool is mounted (the scene's `tool` for this robot)".into(),
        }]
    })?;
    let planner = Planner {
        model,
        robot,
        tool,
        base,
        options,
    };
    let mut held = current_hold(model, robot, arm);
    let mut reasons = Vec::new();
    let mut out = Vec::with_capacity(world_targets.len());
    for (index, target) in world_targets.iter().enumerate() {
        let choice = match (&target.gripper, target.orientation.is_some()) {
            (Some(GripperAction::Grasp { object }), true) => {
                held = None;
                if !model.scene().objects.iter().any(|o| &o.label == object) {
                    reasons.push(RejectionReason::UnknownObject {
                        index,
                        label: object.clone(),
                    });
                }
                Ok(None)
            }
            (None, _) | (Some(_), true) => Ok(None),
            (Some(GripperAction::Grasp { object }), false) => {
                planner.grasps(object, index).map(|c| {
                    held = c.first().cloned();
                    Some(Choices::Grasp(c))
                })
            }
            (Some(GripperAction::Release), false) => match held.take() {
                None => Ok(None),
                Some(grasp) => planner
                    .placements(&grasp, target, index)
                    .map(|p| Some(Choices::Place(p))),
            },
        };
        match choice {
            Ok(c) => out.push(c),
            Err(r) => {
                reasons.push(r);
                out.push(None);
            }
        }
    }
    if reasons.is_empty() {
        Ok(out)
    } else {
        Err(reasons)
    }
}

/// The expansion under way: the steps so far and the phase the next one is reached in.
struct Expander {
    phase: Phase,
    steps: Vec<Step>,
    grasps: Vec<PlannedGrasp>,
    holds: Vec<(String, Isometry3<f64>)>,
    held: Option<Grasp>,
    release_pending: bool,
}

impl Expander {
    fn push(&mut self, pose: Isometry3<f64>, straight: bool, action: Option<GripperAction>) {
        self.steps.push(Step {
            world_from_tcp: Some(pose),
            position: position_of(&pose),
            joints: None,
            straight,
            action,
            phase: self.phase.clone(),
        });
    }

    /// A target as given: a plain waypoint, or a recorded (episode) grasp or release at its
    /// recorded pose, the phases around it as for a planned one.
    fn recorded(&mut self, model: &SceneModel, target: &WorldTcpTarget, follows_action: bool) {
        let fixed = fixed_pose(target);
        if let Some(GripperAction::Grasp { object }) = &target.gripper {
            self.phase.ignore = Some(object.clone());
        }
        self.steps.push(Step {
            world_from_tcp: fixed,
            position: target.position,
            joints: target.joints.clone(),
            // Recorded approach, lift, lowering and retreat: straight as planned.
            straight: fixed.is_some() && (target.gripper.is_some() || follows_action),
            action: target.gripper.clone(),
            phase: self.phase.clone(),
        });
        match &target.gripper {
            Some(GripperAction::Grasp { object }) => {
                if let Some(pose) = fixed
                    && let Some(o) = model.scene().objects.iter().find(|o| &o.label == object)
                {
                    self.holds
                        .push((object.clone(), pose.inverse() * o.world_from_object));
                }
                self.phase.carried = Some(object.clone());
            }
            Some(GripperAction::Release) => {
                self.phase.carried = None;
                self.release_pending = true;
            }
            None if self.release_pending => {
                self.phase.ignore = None;
                self.release_pending = false;
            }
            None => {}
        }
    }

    /// Approach, grasp and lift of a planned grasp.
    fn grasp(&mut self, g: &Grasp) {
        self.push(g.world_from_pre_grasp, false, None);
        self.phase.ignore = Some(g.object.clone());
        self.grasps.push(PlannedGrasp {
            object: g.object.clone(),
            style: style_name(g.style).to_owned(),
            approach_opening_m: g.approach_opening_m,
            object_width_m: g.object_width_m,
            grasp_target: self.steps.len(),
            release_target: None,
            support: None,
            planned_position: None,
        });
        let action = GripperAction::Grasp {
            object: g.object.clone(),
        };
        self.push(g.world_from_tcp, true, Some(action));
        self.phase.carried = Some(g.object.clone());
        self.push(g.world_from_lift, true, None);
        self.holds.push((g.object.clone(), g.tcp_from_object));
        self.held = Some(g.clone());
    }

    /// Lowering, release and retreat of a planned placement.
    fn place(&mut self, p: &Placement) {
        let label = self.held.take().map(|g| g.object).unwrap_or_default();
        self.push(p.world_from_pre_place, false, None);
        let release_target = self.steps.len();
        if let Some(planned) = self.grasps.iter_mut().rev().find(|g| g.object == label) {
            planned.release_target = Some(release_target);
            planned.support = Some(p.support.clone());
            // Where it comes to rest: released `release_drop_m` above its support.
            let mut rest = position_of(&p.world_from_object);
            rest[2] -= GraspOptions::default().release_drop_m;
            planned.planned_position = Some(rest);
        }
        self.push(p.world_from_tcp, true, Some(GripperAction::Release));
        self.phase.carried = None;
        self.push(p.world_from_retreat, true, None);
        self.phase.ignore = None;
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
    let held = current_hold(model, robot, arm);
    let mut x = Expander {
        phase: Phase {
            carried: held.as_ref().map(|g| g.object.clone()),
            ignore: held.as_ref().map(|g| g.object.clone()),
        },
        steps: Vec::new(),
        grasps: Vec::new(),
        holds: held
            .iter()
            .map(|g| (g.object.clone(), g.tcp_from_object))
            .collect(),
        held,
        release_pending: false,
    };
    let mut action_index = 0;
    let mut after_action = false;
    for (target, choice) in world_targets.iter().zip(choices) {
        let k = pick.get(action_index).copied().unwrap_or(0);
        let follows_action = std::mem::replace(&mut after_action, target.gripper.is_some());
        match choice {
            None => x.recorded(model, target, follows_action),
            Some(Choices::Grasp(candidates)) => {
                action_index += 1;
                x.grasp(&candidates[k.min(candidates.len() - 1)]);
            }
            Some(Choices::Place(candidates)) => {
                action_index += 1;
                x.place(&candidates[k.min(candidates.len() - 1)]);
            }
        }
    }
    Expansion {
        steps: x.steps,
        grasps: x.grasps,
        holds: x.holds,
    }
}

/// The attachments of a phase.
pub(super) fn phase_attachments(
    model: &SceneModel,
    base: &Attachments,
    tool_flange_from_tcp: &Isometry3<f64>,
    expansion: &Expansion,
    phase: &Phase,
    straight: bool,
) -> Attachments {
    let carried = phase.carried.as_ref().and_then(|label| {
        let object = model.scene().objects.iter().find(|o| &o.label == label)?;
        let tcp_from_object = expansion.holds.iter().rev().find(|(l, _)| l == label)?.1;
        // It may come close to what it stands on and to what it is put down on.
        let mut supports: Vec<String> = resting_on(model.scene(), label).into_iter().collect();
        supports.extend(
            expansion
                .grasps
                .iter()
                .filter(|g| &g.object == label)
                .filter_map(|g| {
                    g.support
                        .as_deref()?
                        .strip_prefix("object:")
                        .map(str::to_owned)
                }),
        );
        Some(Carried {
            label: label.clone(),
            geometry: object_geometry(object),
            flange_from_object: tool_flange_from_tcp * tcp_from_object,
            supports,
            margin_m: if straight {
                STRAIGHT_CARRY_MARGIN_M
            } else {
                CARRY_MARGIN_M
            },
        })
    });
    base.phase(carried, phase.ignore.clone())
}
