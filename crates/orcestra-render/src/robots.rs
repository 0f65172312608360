//! Robot descriptions for drawing: loaded once per model, posed by joint vectors.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::Isometry3;
use orcestra_plan::RobotModel;
use orcestra_robot_model::{
    PackagePath, RobotDescription, builtin_description, catalogue::home_configuration,
    load_urdf_file, model_info,
};

use crate::RenderError;

/// A robot description with what drawing needs beyond it.
#[derive(Debug)]
pub struct RobotVisualModel {
    /// The kinematic tree with its visuals.
    pub description: RobotDescription,
    /// The base link (what `world_from_base` poses) in the URDF root frame. The built-in
    /// arms hang `base_link` off a `world` root by a fixed joint.
    pub root_from_base: Isometry3<f64>,
    /// Joint vector used when a scene gives none: the catalogue's home pose, else zeros.
    pub default_joints: Vec<f64>,
}

impl RobotVisualModel {
    fn new(model: &RobotModel, description: RobotDescription) -> Result<Self, RenderError> {
        let home = home_configuration(model);
        let default_joints = if home.len() == description.dof() {
            home.to_vec()
        } else {
            vec![0.0; description.dof()]
        };
        let base_link = model_info(model).map(|i| i.base_link);
        let root_from_base = match base_link {
            Some(name) => description
                .link_pose(&default_joints, name)
                .map_err(|source| RenderError::Model {
                    robot: model.to_string(),
                    source,
                })?,
            None => Isometry3::identity(),
        };
        Ok(RobotVisualModel {
            description,
            root_from_base,
            default_joints,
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

/// Loads robot descriptions on first use: the built-ins from the embedded URDFs, custom ones
/// from their files (relative paths against the scene's folder).
#[derive(Debug, Default)]
pub struct ModelCache {
    base_dir: Option<PathBuf>,
    packages: PackagePath,
    models: HashMap<RobotModel, Arc<RobotVisualModel>>,
}

impl ModelCache {
    /// A cache resolving custom URDF paths against `base_dir` and `package://` through
    /// `ORCESTRA_PACKAGE_PATH` / `ROS_PACKAGE_PATH`.
    pub fn new(base_dir: Option<PathBuf>) -> Self {
        Self::with_packages(base_dir, PackagePath::from_env())
    }

    /// A cache with an explicit `package://` search path.
    pub fn with_packages(base_dir: Option<PathBuf>, packages: PackagePath) -> Self {
        ModelCache {
            base_dir,
            packages,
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
        let err = |source| RenderError::Model {
            robot: model.to_string(),
            source,
        };
        let description = match (builtin_description(model), model) {
            (Some(d), _) => d.map_err(err)?,
            (None, RobotModel::Custom { urdf, .. }) => {
                let path = match &self.base_dir {
                    Some(dir) if Path::new(urdf).is_relative() => dir.join(urdf),
                    _ => PathBuf::from(urdf),
                };
                load_urdf_file(&path, &self.packages).map_err(err)?
            }
            (None, other) => return Err(RenderError::UnknownModel(other.to_string())),
        };
        let visual = Arc::new(RobotVisualModel::new(model, description)?);
        self.models.insert(model.clone(), visual.clone());
        Ok(visual)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
