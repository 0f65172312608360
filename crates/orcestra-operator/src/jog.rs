//! Joint and TCP jogs: checked by the pipeline session and applied in place — to the
//! session's snapshot, the twin's joints and the operator's scene — with no rebuild of the
//! session or the physics world.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_pipeline::{Jog, PipelineError};
use orcestra_plan::Embodiment;

use crate::error::OperatorError;
use crate::state::Operator;

impl Operator {
    /// Joint jog: joint `index` of robot `id` to `value` (clamped to its limits), refused
    /// where the robot would hit the scene or itself — a slider dragged into a table stops
    /// at the last free value. Returns the robot's joints after the jog.
    pub(crate) fn jog_joint(
        &mut self,
        id: &str,
        index: usize,
        value: f64,
    ) -> Result<Vec<f64>, OperatorError> {
        self.ensure_idle()?;
        let robot = self
            .scene
            .robot(id)
            .ok_or_else(|| OperatorError::UnknownRobot(id.to_owned()))?;
        let joints = self.joints.get(id).map(Vec::as_slice).unwrap_or_default();
        let limit = joints
            .get(index)
            .ok_or_else(|| OperatorError::NoSuchJoint {
                robot: id.to_owned(),
                index,
            })?;
        if !value.is_finite() {
            return Err(OperatorError::NotFinite);
        }
        let value = value.clamp(limit.lower, limit.upper);
        let mut q = match self.pipeline.as_ref() {
            Some(p) => p.scene_model().current_joints(robot),
            None => return Err(OperatorError::SessionBusy),
        };
        if q.len() != joints.len() {
            q = vec![0.0; joints.len()];
        }
        q[index] = value;
        match self.pipeline_mut()?.jog_joints(id, &q)? {
            Jog::Moved { joint_positions } => {
                self.jogged(id, &joint_positions)?;
                Ok(joint_positions)
            }
            Jog::Refused(reason) => Err(OperatorError::JointJogRefused(reason)),
        }
    }

    /// TCP jog of the selected arm: the tool moved by `delta` (world, m) and rotated by
    /// `rotation` (world roll/pitch/yaw, rad) about its own origin, through the IK solution
    /// nearest the arm's joints, checked on the way there. Returns the robot id, its joints
    /// and the tool's new pose.
    pub(crate) fn jog_tcp(
        &mut self,
        delta: [f64; 3],
        rotation: [f64; 3],
    ) -> Result<(String, Vec<f64>, Isometry3<f64>), OperatorError> {
        let robot = self.idle_selected_robot()?;
        if robot.model.embodiment() != Embodiment::Manipulator {
            return Err(OperatorError::NotAnArm(robot.id));
        }
        if !delta.iter().chain(&rotation).all(|v| v.is_finite()) {
            return Err(OperatorError::NotFinite);
        }
        let pose = self
            .tool_pose(&robot.id)
            .ok_or(OperatorError::SessionBusy)?;
        let target = Isometry3::from_parts(
            Translation3::from(pose.translation.vector + Vector3::from(delta)),
            UnitQuaternion::from_euler_angles(rotation[0], rotation[1], rotation[2])
                * pose.rotation,
        );
        match self.pipeline_mut()?.jog_tcp(&robot.id, &target)? {
            Jog::Moved { joint_positions } => {
                self.jogged(&robot.id, &joint_positions)?;
                Ok((robot.id, joint_positions, target))
            }
            Jog::Refused(reason) => Err(OperatorError::TcpJogRefused(reason)),
        }
    }

    /// The session's snapshot stands at `q` after a jog: the twin and the scene follow, in
    /// place; a plan on screen was checked from the old joints and is dropped.
    fn jogged(&mut self, id: &str, q: &[f64]) -> Result<(), OperatorError> {
        if let Some(twin) = self.twin.as_mut() {
            twin.set_joint_positions(id, q)
                .map_err(|e| OperatorError::Pipeline(PipelineError::from(e)))?;
        }
        if let Some(r) = self.scene.robot_mut(id) {
            r.joint_positions = q.to_vec();
        }
        self.drop_plan();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use orcestra_plan::OperatorStep;

    use crate::{Operator, OperatorError, StepOutcome};

    #[test]
    fn a_jog_moves_the_twin_in_place_and_a_non_finite_one_is_refused() {
        let mut op = Operator::new(orcestra_plan::default_scene(), None).unwrap();
        // The twin has run: a rebuild would start its clock again at zero.
        op.twin.as_mut().unwrap().step_for(0.02);
        let time = op.twin.as_ref().unwrap().time_s();
        let jogged = op.apply(OperatorStep::SetJoint {
            robot: "ur3".into(),
            index: 0,
            value: 0.2,
        });
        let Ok(StepOutcome::JointJogged {
            joint_positions, ..
        }) = jogged
        else {
            panic!("{jogged:?}")
        };
        let twin = op.twin.as_ref().unwrap();
        assert_eq!(twin.time_s(), time, "the twin was not rebuilt");
        let in_twin = twin.joint_positions("ur3").unwrap();
        assert!((in_twin[0] - 0.2).abs() < 1e-9, "{in_twin:?}");
        assert_eq!(twin.drive_targets("ur3").unwrap(), joint_positions);
        let pipeline_q = op.pipeline.as_ref().unwrap().scene().robot("ur3").unwrap();
        assert_eq!(pipeline_q.joint_positions, joint_positions);
        let nan = op.apply(OperatorStep::SetJoint {
            robot: "ur3".into(),
            index: 1,
            value: f64::NAN,
        });
        assert!(matches!(nan, Err(OperatorError::NotFinite)), "{nan:?}");
        let nan = op.apply(OperatorStep::JogTcp {
            delta: [f64::INFINITY, 0.0, 0.0],
            rotation: [0.0; 3],
        });
        assert!(matches!(nan, Err(OperatorError::NotFinite)), "{nan:?}");
    }
}
