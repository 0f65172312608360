//! Jogs between plans: a joint or TCP jog checked against the scene and applied to the
//! session's snapshot in place (the robot's joints and its colliders), with no rebuild of
//! the session. The caller sets the twin's joints to the same vector
//! (`TwinWorld::set_joint_positions`).

use nalgebra::Isometry3;
use orcestra_kinematics::ik::{IkOptions, IkTarget};
use orcestra_plan::{Embodiment, RejectionReason};

use crate::feasible::arm::{SWEEP_JOINT_STEP_RAD, arm_of};
use crate::{Pipeline, PipelineError};

/// Largest motion of any joint one TCP jog may make, rad: a jog nudges the tool; an IK
/// solution farther away is another branch and is refused, never swung through.
pub const TCP_JOG_MAX_JOINT_STEP_RAD: f64 = 0.5;

/// How a jog ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Jog {
    /// The robot stands at these joints now (in the session's snapshot).
    Moved {
        /// The robot's joints after the jog, model order.
        joint_positions: Vec<f64>,
    },
    /// The jog would not be safe or possible; the robot did not move.
    Refused(RejectionReason),
}

impl Pipeline {
    /// Joint jog: the robot `robot_id` to joints `q` (checked against its limits, the scene
    /// and its own links at `q`); when free, the snapshot's robot stands there.
    pub fn jog_joints(&mut self, robot_id: &str, q: &[f64]) -> Result<Jog, PipelineError> {
        if let Some(reason) = self.configuration_collision(robot_id, q)? {
            return Ok(Jog::Refused(reason));
        }
        self.model_mut().set_joint_positions(robot_id, q)?;
        Ok(Jog::Moved {
            joint_positions: q.to_vec(),
        })
    }

    /// TCP jog of an arm: its tool to `world_from_tcp` by the IK solution nearest its current
    /// joints, refused when there is none, when it would move a joint by more than
    /// [`TCP_JOG_MAX_JOINT_STEP_RAD`], or when the arm would hit anything on the way (checked
    /// every [`SWEEP_JOINT_STEP_RAD`] of joint motion); when free, the snapshot's robot stands
    /// there.
    pub fn jog_tcp(
        &mut self,
        robot_id: &str,
        world_from_tcp: &Isometry3<f64>,
    ) -> Result<Jog, PipelineError> {
        let model = self.scene_model();
        let robot = model
            .scene()
            .robot(robot_id)
            .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
        if robot.model.embodiment() != Embodiment::Manipulator {
            return Ok(Jog::Refused(RejectionReason::KindMismatch {
                plan_kind: orcestra_plan::PlanKind::ArmTcpPath,
                embodiment: robot.model.embodiment(),
            }));
        }
        let arm = match arm_of(model, robot) {
            Ok(arm) => arm,
            Err(reason) => return Ok(Jog::Refused(reason)),
        };
        let q0 = model.current_joints(robot);
        let base_from_tcp = robot.world_from_base.inverse() * world_from_tcp;
        let q = match arm.solve(&IkTarget::Pose(base_from_tcp), &q0, &IkOptions::default()) {
            Ok(q) => q,
            Err(e) => {
                return Ok(Jog::Refused(RejectionReason::IkFailed {
                    index: 0,
                    detail: e.to_string(),
                }));
            }
        };
        let (joint, step) = q
            .iter()
            .zip(&q0)
            .map(|(a, b)| (a - b).abs())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, d)| if d > best.1 { (i, d) } else { best },
            );
        if step > TCP_JOG_MAX_JOINT_STEP_RAD {
            let names = model
                .description(robot_id)
                .map(|d| d.movable_joint_names())
                .unwrap_or_default();
            return Ok(Jog::Refused(RejectionReason::Discontinuity {
                sample: 0,
                joint: names
                    .get(joint)
                    .map_or_else(|| format!("joint {joint}"), |n| n.to_string()),
                jump: step,
            }));
        }
        let checks = ((step / SWEEP_JOINT_STEP_RAD).ceil() as usize).max(1);
        for k in 1..=checks {
            let s = k as f64 / checks as f64;
            let between: Vec<f64> = q0.iter().zip(&q).map(|(a, b)| a + s * (b - a)).collect();
            if let Some(reason) = self.configuration_collision(robot_id, &between)? {
                return Ok(Jog::Refused(reason));
            }
        }
        self.model_mut().set_joint_positions(robot_id, &q)?;
        Ok(Jog::Moved { joint_positions: q })
    }

    /// A planned move of an arm to the far configuration `q` (where a jog, which nudges,
    /// would swing through whatever is in the way): a joint-space plan to the tool pose of
    /// `q`, in `q` itself where that is free (else the pose's nearest other branch),
    /// planned around obstacles when the straight joint move is blocked. It is validated,
    /// previewed and confirmed like any plan; nothing moves before.
    pub fn propose_joint_move(
        &mut self,
        robot_id: &str,
        q: &[f64],
    ) -> Result<crate::Proposal, PipelineError> {
        let model = self.scene_model();
        let robot = model
            .scene()
            .robot(robot_id)
            .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
        let arm = arm_of(model, robot).map_err(|r| PipelineError::InvalidOption(r.to_string()))?;
        arm.chain()
            .check(q)
            .map_err(|e| PipelineError::InvalidOption(e.to_string()))?;
        let world_from_tcp = robot.world_from_base * arm.chain().fk(q);
        let t = world_from_tcp.translation.vector;
        let r = world_from_tcp.rotation;
        let plan = orcestra_plan::MetricPlan {
            schema_version: orcestra_plan::MetricPlan::SCHEMA_VERSION,
            robot_id: robot_id.to_owned(),
            source: orcestra_plan::PlanSource::Manual,
            motion: orcestra_plan::PlanMotion::ArmTcpPath {
                world_tcp_targets: vec![orcestra_plan::WorldTcpTarget {
                    gripper: None,
                    position: [t.x, t.y, t.z],
                    orientation: Some([r.i, r.j, r.k, r.w]),
                    note: "joint move".into(),
                    joints: Some(q.to_vec()),
                }],
            },
            contact_allowed: false,
            playback_rate: self.options().playback_rate,
            arm_path: orcestra_plan::ArmPath::JointSpace,
        };
        Ok(self.propose(plan))
    }
}
