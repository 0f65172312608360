//! The scene as the pipeline checks against it: the snapshot, its colliders, and each placed
//! robot's kinematic description — built once per snapshot.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Vector3};
use orcestra_grounding::SceneColliders;
use orcestra_plan::{PlacedRobot, RobotModel, Scene};
use orcestra_robot_model::{
    Geometry, PackagePath, RobotDescription, builtin_description, catalogue::home_configuration,
    load_urdf_file,
};

use crate::PipelineError;

/// A scene snapshot with everything validation needs precomputed.
#[derive(Debug, Clone)]
pub struct SceneModel {
    scene: Scene,
    colliders: SceneColliders,
    descriptions: BTreeMap<String, RobotDescription>,
}

impl SceneModel {
    /// Builds colliders and loads every placed robot's description. A robot whose model
    /// cannot be loaded is an error (it could not be validated).
    /// Mobile bases and humanoids placed by their footprint (`world_from_base` on the
    /// floor, the scene's convention for the Scout) are raised so that their lowest
    /// collision point rests on the support under them, as the physics twin places them.
    pub fn new(mut scene: Scene) -> Result<SceneModel, PipelineError> {
        // Labels name objects for groundings, plans and the twin: they must be unique.
        let mut labels = std::collections::BTreeSet::new();
        for o in &scene.objects {
            if !labels.insert(o.label.as_str()) {
                return Err(PipelineError::DuplicateLabel(o.label.clone()));
            }
        }
        let mut descriptions = BTreeMap::new();
        for robot in &scene.robots {
            let description = load_description(&robot.model)?;
            descriptions.insert(robot.id.clone(), description);
        }
        let lifts: Vec<f64> = scene
            .robots
            .iter()
            .map(|robot| {
                descriptions
                    .get(&robot.id)
                    .map_or(0.0, |d| support_lift(&scene, d, robot))
            })
            .collect();
        for (robot, lift) in scene.robots.iter_mut().zip(lifts) {
            robot.world_from_base.translation.vector.z += lift;
        }
        let colliders = SceneColliders::from_scene(&scene)?;
        Ok(SceneModel {
            scene,
            colliders,
            descriptions,
        })
    }

    /// The snapshot.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The snapshot's colliders.
    pub fn colliders(&self) -> &SceneColliders {
        &self.colliders
    }

    /// The kinematic description of a placed robot.
    pub fn description(&self, robot_id: &str) -> Option<&RobotDescription> {
        self.descriptions.get(robot_id)
    }

    /// The robot's current joints: from the snapshot, or the model's home configuration when
    /// the snapshot gives none.
    pub fn current_joints(&self, robot: &PlacedRobot) -> Vec<f64> {
        if robot.joint_positions.is_empty() {
            let home = home_configuration(&robot.model);
            if home.is_empty() {
                self.description(&robot.id)
                    .map(|d| d.mid_configuration())
                    .unwrap_or_default()
            } else {
                home.to_vec()
            }
        } else {
            robot.joint_positions.clone()
        }
    }

    /// `world_from_link` of every link of a placed robot at joint vector `q`: the placed
    /// pose is that of the model's base link, so the root's own offset to it is undone.
    pub fn world_link_poses(
        &self,
        robot: &PlacedRobot,
        base_link: &str,
        q: &[f64],
    ) -> Result<Vec<Isometry3<f64>>, PipelineError> {
        let description = self
            .description(&robot.id)
            .ok_or_else(|| PipelineError::NoDescription(robot.id.clone()))?;
        let poses = description.link_poses(q)?;
        let root_from_base = poses[description.link_id(base_link)?];
        let world_from_root = robot.world_from_base * root_from_base.inverse();
        Ok(poses.iter().map(|p| world_from_root * p).collect())
    }
}

/// The joints a robot is modelled at: the scene's, else home, else mid-range.
/// How far a mobile base or humanoid placed by its footprint (`world_from_base` at the
/// support height) must rise so that its lowest collision point rests on the support under
/// it, as the physics twin places it: 0 for arms (their base stands on the surface) and for
/// one that already stands.
pub fn support_lift(scene: &Scene, description: &RobotDescription, robot: &PlacedRobot) -> f64 {
    if robot.model.embodiment() == orcestra_plan::Embodiment::Manipulator {
        return 0.0;
    }
    let t = robot.world_from_base.translation.vector;
    let (support, _) = scene.support_at(t.x, t.y);
    lowest_collision_z(description, robot, &home_or_current(description, robot))
        .map_or(0.0, |lowest| (support - lowest).max(0.0))
}

fn home_or_current(description: &RobotDescription, robot: &PlacedRobot) -> Vec<f64> {
    if robot.joint_positions.len() == description.dof() {
        return robot.joint_positions.clone();
    }
    let home = home_configuration(&robot.model);
    if home.len() == description.dof() {
        home.to_vec()
    } else {
        vec![0.0; description.dof()]
    }
}

/// Lowest world z of the robot's collision shapes (their bounding boxes) as placed.
fn lowest_collision_z(
    description: &RobotDescription,
    robot: &PlacedRobot,
    q: &[f64],
) -> Option<f64> {
    let poses = description.link_poses(q).ok()?;
    let root_from_base = poses[description.root_link];
    let world_from_root = robot.world_from_base * root_from_base.inverse();
    let mut lowest = f64::INFINITY;
    for (link, pose) in description.links.iter().zip(&poses) {
        for shape in &link.collisions {
            let world_from_shape = world_from_root * pose * shape.link_from_shape;
            let h = match &shape.geometry {
                Geometry::Box { half_extents } => *half_extents,
                Geometry::Sphere { radius } => Vector3::repeat(*radius),
                Geometry::Cylinder { radius, length } => {
                    Vector3::new(*radius, *radius, length / 2.0)
                }
                Geometry::Capsule { radius, length } => {
                    Vector3::new(*radius, *radius, length / 2.0 + radius)
                }
                Geometry::Mesh { .. } => continue,
            };
            // Lowest point of the oriented box: centre z minus the projected half extents.
            let r = world_from_shape.rotation.to_rotation_matrix();
            let m = r.matrix();
            let reach = m[(2, 0)].abs() * h.x + m[(2, 1)].abs() * h.y + m[(2, 2)].abs() * h.z;
            lowest = lowest.min(world_from_shape.translation.z - reach);
        }
    }
    lowest.is_finite().then_some(lowest)
}

fn load_description(model: &RobotModel) -> Result<RobotDescription, PipelineError> {
    match builtin_description(model) {
        Some(result) => Ok(result?),
        None => match model {
            RobotModel::Custom { urdf, .. } => Ok(load_urdf_file(
                std::path::Path::new(urdf),
                &PackagePath::from_env(),
            )?),
            _ => Err(PipelineError::NoDescription(model.to_string())),
        },
    }
}
