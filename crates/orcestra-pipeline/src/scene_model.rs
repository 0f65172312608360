//! The scene as the pipeline checks against it: the snapshot, its colliders, and each placed
//! robot's kinematic description — built once per snapshot.

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::Isometry3;
use orcestra_grounding::SceneColliders;
use orcestra_plan::{PlacedRobot, Scene};
use orcestra_robot_model::{LoadedModel, ModelRegistry, RobotDescription, SURFACE_TOLERANCE_M};

use crate::PipelineError;

/// A scene snapshot with everything validation needs precomputed.
#[derive(Debug, Clone)]
pub struct SceneModel {
    scene: Scene,
    colliders: SceneColliders,
    models: BTreeMap<String, Arc<LoadedModel>>,
}

impl SceneModel {
    /// Builds colliders and takes every placed robot's model from the shared
    /// [`ModelRegistry`]. A robot whose model cannot be loaded is an error (it could not be
    /// validated).
    /// Mobile bases and humanoids placed by their footprint (`world_from_base` on the
    /// floor, the scene's convention for the Scout) are raised so that their lowest
    /// collision point rests on the support under them, as the physics twin places them
    /// ([`LoadedModel::support_lift`]).
    pub fn new(mut scene: Scene) -> Result<SceneModel, PipelineError> {
        // Scene sanity (unique labels and ids, finite poses, positive sizes, ...).
        scene.check()?;
        let mut models = BTreeMap::new();
        let mut lifts = Vec::with_capacity(scene.robots.len());
        for robot in &scene.robots {
            let model = ModelRegistry::shared().get(&robot.model, None)?;
            lifts.push(
                model
                    .support_lift(&scene, robot, SURFACE_TOLERANCE_M)
                    .unwrap_or(0.0),
            );
            models.insert(robot.id.clone(), model);
        }
        for (robot, lift) in scene.robots.iter_mut().zip(lifts) {
            robot.world_from_base.translation.vector.z += lift;
        }
        let colliders = SceneColliders::from_scene(&scene)?;
        Ok(SceneModel {
            scene,
            colliders,
            models,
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

    /// Sets a placed robot's joints in the snapshot (a jog) and brings the colliders up to
    /// date; the rest of the model stays as it is.
    pub(crate) fn set_joint_positions(
        &mut self,
        robot_id: &str,
        q: &[f64],
    ) -> Result<(), PipelineError> {
        let robot = self
            .scene
            .robot_mut(robot_id)
            .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
        robot.joint_positions = q.to_vec();
        self.colliders = SceneColliders::from_scene(&self.scene)?;
        Ok(())
    }

    /// The loaded model of a placed robot (description, collision model, links, defaults).
    pub fn model(&self, robot_id: &str) -> Option<&LoadedModel> {
        self.models.get(robot_id).map(|m| m.as_ref())
    }

    /// The tool link (`tool0`) of a placed arm.
    pub fn tool_link(&self, robot_id: &str) -> Option<orcestra_robot_model::LinkId> {
        self.model(robot_id)?.tool_link
    }

    /// The base link's name of a placed robot.
    pub fn base_link_name(&self, robot_id: &str) -> Option<String> {
        Some(self.model(robot_id)?.base_link_name().to_owned())
    }

    /// The kinematic description of a placed robot.
    pub fn description(&self, robot_id: &str) -> Option<&RobotDescription> {
        self.model(robot_id).map(|m| m.description.as_ref())
    }

    /// The robot's current joints: from the snapshot, or the model's default joints (home,
    /// else zero within limits) when the snapshot gives none — where the twin builds it.
    pub fn current_joints(&self, robot: &PlacedRobot) -> Vec<f64> {
        self.model(&robot.id)
            .map_or_else(|| robot.joint_positions.clone(), |m| m.joints_of(robot))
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

/// How far a mobile base or humanoid placed by its footprint (`world_from_base` at the
/// support height) must rise so that its lowest collision point rests on the support under
/// it, as the physics twin places it ([`LoadedModel::support_lift`], the one rule): 0 for
/// arms, for one that already stands, and for a robot that stands on nothing (the twin
/// refuses it) or whose model cannot be loaded. Front ends use it for ghosts.
pub fn support_lift(scene: &Scene, robot: &PlacedRobot) -> f64 {
    ModelRegistry::shared()
        .get(&robot.model, None)
        .ok()
        .and_then(|m| m.support_lift(scene, robot, SURFACE_TOLERANCE_M).ok())
        .unwrap_or(0.0)
}
