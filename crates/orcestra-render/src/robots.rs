//! Robot descriptions for drawing: taken from the robot-model registry (one loading and one
//! set of path rules for every crate), posed by joint vectors.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::Isometry3;
use orcestra_plan::{RobotModel, ToolModel};
use orcestra_robot_model::{
    LinkId, LoadedModel, LoadedTool, ModelRegistry, PackagePath, RobotDescription, check_tool_fits,
};

use crate::RenderError;

/// A robot description with what drawing needs beyond it.
#[derive(Debug)]
pub struct RobotVisualModel {
    /// The kinematic tree with its visuals.
    pub description: Arc<RobotDescription>,
    /// The base link (what `world_from_base` poses) in the URDF root frame. The built-in
    /// arms hang `base_link` off a `world` root by a fixed joint.
    pub root_from_base: Isometry3<f64>,
    /// Joint vector used when a scene gives none: the registry's default joints (the
    /// catalogue's home pose, else zero within limits).
    pub default_joints: Vec<f64>,
    /// The link a flange tool is mounted on (`tool0` of the built-in arms), if any.
    pub tool_link: Option<LinkId>,
}

impl RobotVisualModel {
    fn new(model: &RobotModel, loaded: &LoadedModel) -> Result<Self, RenderError> {
        let root_from_base = loaded
            .description
            .link_poses(&loaded.default_joints)
            .map(|poses| poses[loaded.base_link])
            .map_err(|source| RenderError::Model {
                robot: model.to_string(),
                source,
            })?;
        Ok(RobotVisualModel {
            description: loaded.description.clone(),
            root_from_base,
            default_joints: loaded.default_joints.clone(),
            tool_link: loaded.tool_link,
        })
    }

    /// World pose of every link for a base pose and a joint vector (empty: the default).
    pub fn world_link_poses(
        &self,
        world_from_base: &Isometry3<f64>,
        joints: &[f64],
    ) -> Result<Vec<Isometry3<f64>>, orcestra_robot_model::ModelError> {
        let q = if joints.is_empty() {
            &self.default_joints
        } else {
            joints
        };
        let world_from_root = world_from_base * self.root_from_base.inverse();
        Ok(self
            .description
            .link_poses(q)?
            .into_iter()
            .map(|p| world_from_root * p)
            .collect())
    }
}

/// Robot models for drawing, from a [`ModelRegistry`]: the built-ins from the embedded
/// URDFs, custom ones from their files (relative paths against the scene's folder).
#[derive(Debug, Default)]
pub struct ModelCache {
    base_dir: Option<PathBuf>,
    registry: Registry,
    models: HashMap<RobotModel, Arc<RobotVisualModel>>,
}

/// The shared registry, or one of the cache's own for an explicit `package://` path.
#[derive(Debug, Default)]
enum Registry {
    #[default]
    Shared,
    Own(ModelRegistry),
}

impl ModelCache {
    /// A cache resolving custom URDF paths against `base_dir` and `package://` through
    /// `ORCESTRA_PACKAGE_PATH` / `ROS_PACKAGE_PATH` (the shared registry).
    pub fn new(base_dir: Option<PathBuf>) -> Self {
        ModelCache {
            base_dir,
            registry: Registry::Shared,
            models: HashMap::new(),
        }
    }

    /// A cache with an explicit `package://` search path.
    pub fn with_packages(base_dir: Option<PathBuf>, packages: PackagePath) -> Self {
        ModelCache {
            base_dir,
            registry: Registry::Own(ModelRegistry::new(packages)),
            models: HashMap::new(),
        }
    }

    /// The folder custom URDF paths resolve against.
    pub fn base_dir(&self) -> Option<&Path> {
        self.base_dir.as_deref()
    }

    /// The model's visual description, loaded on first use.
    pub fn get(&mut self, model: &RobotModel) -> Result<Arc<RobotVisualModel>, RenderError> {
        if let Some(m) = self.models.get(model) {
            return Ok(m.clone());
        }
        let loaded = self
            .registry()
            .get(model, self.base_dir.as_deref())
            .map_err(|source| match source {
                orcestra_robot_model::ModelError::UnknownModel(m) => RenderError::UnknownModel(m),
                source => RenderError::Model {
                    robot: model.to_string(),
                    source,
                },
            })?;
        let visual = Arc::new(RobotVisualModel::new(model, &loaded)?);
        self.models.insert(model.clone(), visual.clone());
        Ok(visual)
    }

    /// The catalogue tool `tool` as mounted on a `model` arm (loaded once by the registry),
    /// checked to fit it: arms only, within the payload.
    pub fn tool(
        &self,
        robot: &str,
        model: &RobotModel,
        tool: ToolModel,
    ) -> Result<Arc<LoadedTool>, RenderError> {
        let tool_error = |source| RenderError::Tool {
            robot: robot.to_owned(),
            tool,
            source,
        };
        let loaded = self.registry().tool(tool).map_err(tool_error)?;
        check_tool_fits(model, &loaded).map_err(tool_error)?;
        Ok(loaded)
    }

    fn registry(&self) -> &ModelRegistry {
        match &self.registry {
            Registry::Shared => ModelRegistry::shared(),
            Registry::Own(r) => r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use orcestra_robot_model::model_info;

    #[test]
    fn builtin_base_is_where_the_scene_puts_it() {
        let mut cache = ModelCache::new(None);
        for model in RobotModel::BUILTIN {
            let m = cache.get(&model).unwrap();
            let base = Isometry3::translation(1.0, 2.0, 0.5);
            let poses = m.world_link_poses(&base, &[]).unwrap();
            let name = model_info(&model).unwrap().base_link;
            let id = m.description.link_id(name).unwrap();
            assert!((poses[id].translation.vector - base.translation.vector).norm() < 1e-9);
        }
    }
}
