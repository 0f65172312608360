//! Reading the twin: time, counts, joint positions, link and base poses (for rendering and
//! for planning a replay from where a robot stands now), objects, warnings.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_plan::{Embodiment, PlacedRobot, RobotModel, Scene};
use orcestra_robot_model::LinkId;

use crate::convert::pose_to_iso;
use crate::error::PhysicsError;
use crate::mobile;
use crate::robot_body::{self, DofHandle};
use crate::tags::ColliderTag;
use crate::world::{TwinWorld, WorldOptions};

impl TwinWorld {
    /// Simulated time since the world was built, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Physics steps since the world was built.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// What the build had to work around or found suspicious: collision shapes left out,
    /// model warnings, robot links that touch the scene before anything moves.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The options the world was built with.
    pub fn options(&self) -> &WorldOptions {
        &self.options
    }

    /// Ids of the robots, in scene order.
    pub fn robot_ids(&self) -> Vec<&str> {
        self.robots.iter().map(|r| r.id.as_str()).collect()
    }

    /// Number of rigid bodies (static colliders not counted).
    pub fn body_count(&self) -> usize {
        self.phys.bodies.len()
    }

    /// Number of joints (multibody and impulse).
    pub fn joint_count(&self) -> usize {
        self.robots.iter().map(|r| r.body.dofs.len()).sum()
    }

    /// Number of colliders.
    pub fn collider_count(&self) -> usize {
        self.phys.colliders.len()
    }

    /// Simulated joint positions of a robot in its model's movable-joint order (wheel
    /// angles of a mobile base are wrapped to (−π, π]).
    pub fn joint_positions(&self, robot_id: &str) -> Result<Vec<f64>, PhysicsError> {
        Ok(self.robot_joint_positions(self.robot_index(robot_id)?))
    }

    pub(crate) fn robot_joint_positions(&self, r: usize) -> Vec<f64> {
        let robot = &self.robots[r];
        robot
            .body
            .dofs
            .iter()
            .map(|dof| self.dof_coordinate(dof))
            .collect()
    }

    /// The simulated coordinate of one joint (a robot's or its tool's), rad or m.
    pub(crate) fn dof_coordinate(&self, dof: &robot_body::Dof) -> f64 {
        match dof.handle {
            DofHandle::Multibody(h) => self
                .phys
                .multibody_joints
                .get(h)
                .and_then(|(mb, id)| mb.link(id))
                .map_or(f64::NAN, |l| {
                    robot_body::joint_coordinate(&l.joint.coords(), dof.axis)
                }),
            DofHandle::Impulse(h) => self.impulse_joint_coordinate(h, dof.axis),
        }
    }

    fn impulse_joint_coordinate(
        &self,
        h: rapier3d_f64::prelude::ImpulseJointHandle,
        axis: rapier3d_f64::prelude::JointAxis,
    ) -> f64 {
        let Some(j) = self.phys.impulse_joints.get(h) else {
            return f64::NAN;
        };
        let (Some(b1), Some(b2)) = (
            self.phys.bodies.get(j.body1()),
            self.phys.bodies.get(j.body2()),
        ) else {
            return f64::NAN;
        };
        let f1 = pose_to_iso(b1.position()) * pose_to_iso(&j.data.local_frame1);
        let f2 = pose_to_iso(b2.position()) * pose_to_iso(&j.data.local_frame2);
        let rel = f1.inverse() * f2;
        match axis {
            rapier3d_f64::prelude::JointAxis::LinX => rel.translation.x,
            _ => {
                let q = rel.rotation.quaternion();
                mobile::wrap_angle(2.0 * q.i.atan2(q.w))
            }
        }
    }

    /// World pose of every URDF link of a robot, `(name, world_from_link)`, in the
    /// description's link order (parents first): what a renderer draws.
    pub fn link_world_poses(
        &self,
        robot_id: &str,
    ) -> Result<Vec<(String, Isometry3<f64>)>, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        Ok(robot
            .desc
            .links
            .iter()
            .enumerate()
            .map(|(id, link)| (link.name.clone(), self.world_from_link(r, id)))
            .collect())
    }

    pub(crate) fn world_from_link(&self, r: usize, link: LinkId) -> Isometry3<f64> {
        let robot = &self.robots[r];
        let part = &robot.body.parts[robot.body.link_part[link]];
        let world_from_part = self
            .phys
            .bodies
            .get(part.body)
            .map_or(Isometry3::identity(), |b| pose_to_iso(b.position()));
        world_from_part * robot.body.part_from_link[link]
    }

    /// World pose of the robot's base link (`world_from_base`): the placed pose for a
    /// fixed-base robot, the simulated chassis pose for a mobile base.
    pub fn base_pose(&self, robot_id: &str) -> Result<Isometry3<f64>, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        Ok(self.world_from_link(r, self.robots[r].base_link))
    }

    /// Simulated world pose of an arm's tool frame (`world_from_tcp`, e.g. `tool0`);
    /// `None` for a robot without a tool chain.
    pub fn tool_pose(&self, robot_id: &str) -> Result<Option<Isometry3<f64>>, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        let Some(chain) = &robot.tool_chain else {
            return Ok(None);
        };
        Ok(robot
            .desc
            .link_id(chain.tip_link())
            .ok()
            .map(|link| self.world_from_link(r, link)))
    }

    /// The robot as a [`PlacedRobot`] where it stands now (current base pose and joints):
    /// what a replay plans from.
    pub fn placed_robot(&self, robot_id: &str) -> Result<PlacedRobot, PhysicsError> {
        let r = self.robot_index(robot_id)?;
        let robot = &self.robots[r];
        let mut world_from_base = self.world_from_link(r, robot.base_link);
        let joint_positions = if robot.embodiment == Embodiment::MobileBase {
            // The footprint convention: the base on the floor, yaw only.
            let p = mobile::planar(&world_from_base);
            world_from_base = Isometry3::from_parts(
                Translation3::new(p.x, p.y, world_from_base.translation.z),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.yaw),
            );
            Vec::new()
        } else {
            self.robot_joint_positions(r)
        };
        Ok(PlacedRobot {
            holding: self.robot_held_object(r),
            tool: robot.tool.as_ref().map(|t| t.loaded.model),
            id: robot.id.clone(),
            model: robot.model.clone(),
            world_from_base,
            joint_positions,
        })
    }

    /// Simulated joint positions of the robot's tool in the tool's joint order (the jaws of a
    /// parallel gripper, each the distance of its pad from the centre plane, m); empty
    /// without a tool or for a tool without joints.
    pub fn tool_joint_positions(&self, robot_id: &str) -> Result<Vec<f64>, PhysicsError> {
        Ok(self.robot_tool_joints(self.robot_index(robot_id)?))
    }

    /// The label of the object the robot's tool holds now, if any.
    pub fn held_object(&self, robot_id: &str) -> Result<Option<String>, PhysicsError> {
        Ok(self.robot_held_object(self.robot_index(robot_id)?))
    }

    fn robot_held_object(&self, r: usize) -> Option<String> {
        let held = self.robots[r].tool.as_ref()?.held.as_ref()?;
        Some(self.objects[held.object].label.clone())
    }

    /// The scene as simulated now: the scene the world was built from with every robot
    /// where it stands ([`TwinWorld::placed_robot`]: joints, tool, held object) and every
    /// dynamic object at its simulated pose.
    pub fn scene_snapshot(&self) -> Scene {
        let mut scene = self.scene.clone();
        for placed in &mut scene.robots {
            if let Ok(now) = self.placed_robot(&placed.id) {
                *placed = now;
            }
        }
        for (o, object) in scene.objects.iter_mut().enumerate() {
            if let Some(pose) = self.object_world_pose(o) {
                object.world_from_object = pose;
            }
        }
        scene
    }

    /// World pose of a labelled object (simulated for dynamic ones).
    pub fn object_pose(&self, label: &str) -> Option<Isometry3<f64>> {
        let o = self.objects.iter().find(|o| o.label == label)?;
        match o.body {
            Some(b) => self.phys.bodies.get(b).map(|b| pose_to_iso(b.position())),
            None => self
                .phys
                .colliders
                .get(o.collider)
                .map(|c| pose_to_iso(c.position())),
        }
    }

    /// Labels of the labelled objects, in scene order.
    pub fn object_labels(&self) -> Vec<&str> {
        self.objects.iter().map(|o| o.label.as_str()).collect()
    }

    /// Model of a robot.
    pub fn robot_model(&self, robot_id: &str) -> Result<&RobotModel, PhysicsError> {
        Ok(&self.robots[self.robot_index(robot_id)?].model)
    }

    /// Human-readable name of a collider's owner (`floor`, `surface:ID`, `object:LABEL`,
    /// `robot:ID/LINK`).
    pub(crate) fn describe_collider(&self, tag: Option<ColliderTag>) -> String {
        match tag {
            Some(ColliderTag::Floor) => "floor".into(),
            Some(ColliderTag::Surface(i)) => format!(
                "surface:{}",
                self.surfaces.get(i as usize).map_or("?", |s| s.as_str())
            ),
            Some(ColliderTag::Object(i)) => format!(
                "object:{}",
                self.objects
                    .get(i as usize)
                    .map_or("?", |o| o.label.as_str())
            ),
            Some(ColliderTag::RobotLink { robot, link, .. }) => {
                let r = self.robots.get(robot as usize);
                format!(
                    "robot:{}/{}",
                    r.map_or("?", |r| r.id.as_str()),
                    r.and_then(|r| r.desc.links.get(link as usize))
                        .map_or("?", |l| l.name.as_str())
                )
            }
            None => "unknown".into(),
        }
    }
}
