//! Jogs between executions: a robot's joints set in place, without rebuilding the world.

use crate::error::PhysicsError;
use crate::exec::Task;
use crate::robot_body::{self, DofHandle};
use crate::world::TwinWorld;

impl TwinWorld {
    /// Sets a holding robot's joints to `q` (model order) in place — a jog the pipeline
    /// checked — and makes it hold there: its multibody links move to `q` at rest and the
    /// drive targets become `q`. Wheels on impulse joints (a mobile base) keep turning freely
    /// where they are: their angle changes nothing the twin simulates. Refused while the robot
    /// runs a task, and for a joint vector that does not fit the robot or is not finite.
    pub fn set_joint_positions(&mut self, robot_id: &str, q: &[f64]) -> Result<(), PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        if !matches!(robot.task, Task::Hold) {
            return Err(PhysicsError::InvalidOption(format!(
                "robot `{robot_id}` is running a task: a jog waits for it to end"
            )));
        }
        if q.len() != robot.body.dofs.len() || !q.iter().all(|v| v.is_finite()) {
            return Err(PhysicsError::InvalidTrajectory {
                robot: robot_id.to_owned(),
                what: format!(
                    "jog to {} finite joint values expected, got {q:?}",
                    robot.body.dofs.len()
                ),
            });
        }
        robot_body::set_multibody_coordinates(&mut self.phys, &robot.body.dofs, q);
        let robot = &mut self.robots[r];
        for (k, dof) in robot.body.dofs.iter().enumerate() {
            if matches!(dof.handle, DofHandle::Multibody(_)) {
                robot.target_q[k] = q[k];
            }
        }
        robot.target_qd.fill(0.0);
        self.write_targets(r);
        for part in self.robots[r].body.parts.iter().filter(|p| !p.fixed) {
            self.phys.wake_up(part.body, true);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::TwinWorld;

    #[test]
    fn joints_set_in_place_are_held_and_bad_vectors_refused() {
        let mut twin = TwinWorld::from_scene(&orcestra_plan::default_scene()).unwrap();
        let mut q = twin.joint_positions("ur3").unwrap();
        q[0] += 0.1;
        q[2] -= 0.05;
        twin.set_joint_positions("ur3", &q).unwrap();
        let now = twin.joint_positions("ur3").unwrap();
        assert!(
            now.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9),
            "{now:?}"
        );
        twin.step_for(0.2);
        let held = twin.joint_positions("ur3").unwrap();
        assert!(
            held.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-4),
            "{held:?}"
        );
        assert!(twin.set_joint_positions("ur3", &q[..3]).is_err());
        let mut nan = q.clone();
        nan[1] = f64::NAN;
        assert!(twin.set_joint_positions("ur3", &nan).is_err());
        assert!(twin.set_joint_positions("nobody", &q).is_err());
    }
}
