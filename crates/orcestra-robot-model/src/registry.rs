//! The robot-model registry: a [`RobotModel`] (built-in or custom URDF) turned into its
//! description, collision model, base and tool links and default joints once, and shared.
//!
//! One set of path rules for every user: a custom URDF path that is relative resolves
//! against the folder the caller names (a scene's folder; scenes loaded from files already
//! carry absolute paths), else the working directory; `package://` and relative mesh paths
//! resolve through the registry's [`PackagePath`] and the URDF's own folders
//! ([`PackagePath::resolve`]). The built-ins come from the embedded URDFs.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::SystemTime;

use nalgebra::Isometry3;
use orcestra_plan::{Embodiment, PlacedRobot, RobotModel, Scene, ToolModel};

use crate::catalogue::{home_configuration, model_info};
use crate::collision::CollisionModel;
use crate::tool::LoadedTool;
use crate::{LinkId, ModelError, PackagePath, RobotDescription, load_urdf_file, parse_urdf_str};

/// Largest gap or overlap between a robot's lowest collision point and the support it
/// stands on, m (the twin refuses a robot farther off; validation and ghosts use the same).
pub const SURFACE_TOLERANCE_M: f64 = 0.02;

/// A model loaded: everything about it that does not depend on where it stands.
#[derive(Debug)]
pub struct LoadedModel {
    /// The model it was loaded for.
    pub model: RobotModel,
    /// The kinematic tree.
    pub description: Arc<RobotDescription>,
    /// Every link's collision solids (primitives and mesh hulls).
    pub collision: Arc<CollisionModel>,
    /// The link `world_from_base` places: the catalogue's base link, a custom URDF's root.
    pub base_link: LinkId,
    /// The end effector of an arm: the catalogue's tool link, a custom URDF's `tip_link`.
    pub tool_link: Option<LinkId>,
    /// The joints a robot stands at when a scene gives none: the catalogue's home
    /// configuration, else zero moved into each joint's limits.
    pub default_joints: Vec<f64>,
}

impl LoadedModel {
    fn new(model: &RobotModel, description: RobotDescription) -> Result<Self, ModelError> {
        let info = model_info(model);
        let base_link = match info {
            Some(i) => description.link_id(i.base_link)?,
            None => description.root_link,
        };
        let tool_link = match (info, model) {
            (Some(i), _) => i.tool_link.map(|t| description.link_id(t)).transpose()?,
            (None, RobotModel::Custom { tip_link, .. }) => tip_link
                .as_deref()
                .map(|t| description.link_id(t))
                .transpose()?,
            (None, _) => None,
        };
        let home = home_configuration(model);
        let default_joints = if home.len() == description.dof() {
            home.to_vec()
        } else {
            description
                .movable_joint_limits()
                .iter()
                .map(|l| {
                    0.0f64
                        .clamp(l.lower.min(0.0), l.upper.max(0.0))
                        .clamp(l.lower, l.upper)
                })
                .collect()
        };
        let collision = description.collision_model().clone();
        Ok(LoadedModel {
            model: model.clone(),
            description: Arc::new(description),
            collision,
            base_link,
            tool_link,
            default_joints,
        })
    }

    /// Name of the base link.
    pub fn base_link_name(&self) -> &str {
        &self.description.links[self.base_link].name
    }

    /// Name of the tool link, for arms.
    pub fn tool_link_name(&self) -> Option<&str> {
        self.tool_link
            .map(|l| self.description.links[l].name.as_str())
    }

    /// The joints of a placed robot: the scene's when it gives them, else the defaults.
    pub fn joints_of(&self, robot: &PlacedRobot) -> Vec<f64> {
        if robot.joint_positions.is_empty() {
            self.default_joints.clone()
        } else {
            robot.joint_positions.clone()
        }
    }

    /// `world_from_link` of every link for the base link at `world_from_base` and joint
    /// vector `q` (the tree's root offset to the base link undone).
    pub fn world_link_poses(
        &self,
        world_from_base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<Vec<Isometry3<f64>>, ModelError> {
        let root_from_link = self.description.link_poses(q)?;
        let world_from_root = world_from_base * root_from_link[self.base_link].inverse();
        Ok(root_from_link.iter().map(|p| world_from_root * p).collect())
    }

    /// World z of the lowest collision point with the base at `world_from_base` and joints
    /// `q` (`None` without collision solids or for a bad joint vector).
    pub fn lowest_collision_z(&self, world_from_base: &Isometry3<f64>, q: &[f64]) -> Option<f64> {
        let poses = self.world_link_poses(world_from_base, q).ok()?;
        self.collision.lowest_z(&poses)
    }

    /// How far the robot must rise to stand on its support as placed, m — the one rule
    /// validation, ghosts and the twin share. The supports are the floor and every table
    /// under the base. An arm stands where it is placed: its lowest point must lie within
    /// `tolerance_m` of a support (lift 0). A mobile base or humanoid may also be placed by
    /// its footprint (`world_from_base` within `tolerance_m` of the support height, the
    /// scene's convention for the Scout): a mobile base is then put on its wheels (lift
    /// `support − lowest`), a humanoid raised until its soles clear the support (never
    /// pushed into it). Joints: the robot's (the defaults when the scene gives none).
    pub fn support_lift(
        &self,
        scene: &Scene,
        robot: &PlacedRobot,
        tolerance_m: f64,
    ) -> Result<f64, OffSurface> {
        let q = self.joints_of(robot);
        let Some(lowest) = self.lowest_collision_z(&robot.world_from_base, &q) else {
            return Ok(0.0);
        };
        let base = robot.world_from_base.translation.vector;
        let mut supports = Vec::new();
        if scene.floor.contains_xy(base.x, base.y) {
            supports.push((scene.floor.height, "floor".to_owned()));
        }
        for s in &scene.surfaces {
            if s.contains_xy(base.x, base.y) {
                supports.push((s.height, format!("surface `{}`", s.id)));
            }
        }
        let embodiment = robot.model.embodiment();
        let lift_onto = |h: f64| match embodiment {
            Embodiment::Manipulator => 0.0,
            Embodiment::MobileBase => h - lowest,
            Embodiment::Humanoid => (h - lowest).max(0.0),
        };
        if let Some((h, _)) = supports
            .iter()
            .find(|(h, _)| (lowest - h).abs() <= tolerance_m)
        {
            return Ok(lift_onto(*h));
        }
        if embodiment != Embodiment::Manipulator
            && let Some((h, _)) = supports
                .iter()
                .find(|(h, _)| (base.z - h).abs() <= tolerance_m)
        {
            return Ok(lift_onto(*h));
        }
        Err(OffSurface {
            robot: robot.id.clone(),
            x: base.x,
            y: base.y,
            lowest_z: lowest,
            supports: supports
                .iter()
                .map(|(h, what)| format!("{what} at z = {h:.3} m"))
                .collect(),
            tolerance_m,
        })
    }
}

/// A robot that stands on nothing: its lowest collision point is not near any support under
/// its base.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "robot `{robot}` at ({x:.3}, {y:.3}) stands on nothing: its lowest point is at z = \
     {lowest_z:.3} m, supports under it: [{}] (tolerance {tolerance_m} m)",
    supports.join(", ")
)]
pub struct OffSurface {
    /// The placed robot.
    pub robot: String,
    /// Base position x, m.
    pub x: f64,
    /// Base position y, m.
    pub y: f64,
    /// Its lowest collision point, world z, m.
    pub lowest_z: f64,
    /// The supports under the base, as text.
    pub supports: Vec<String>,
    /// The tolerance, m.
    pub tolerance_m: f64,
}

/// What a custom URDF's entry was loaded from: the file and its modification stamp, so an
/// edited file is loaded again.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Key {
    Builtin(RobotModel),
    Custom {
        model: RobotModel,
        path: PathBuf,
        stamp: Option<(SystemTime, u64)>,
    },
}

/// Loads models once and hands out shared copies.
#[derive(Debug, Default)]
pub struct ModelRegistry {
    packages: PackagePath,
    cache: Mutex<HashMap<Key, Arc<LoadedModel>>>,
    tools: Mutex<HashMap<ToolModel, Arc<LoadedTool>>>,
}

impl ModelRegistry {
    /// A registry resolving `package://` through `packages` (and each URDF's own folders).
    pub fn new(packages: PackagePath) -> Self {
        ModelRegistry {
            packages,
            cache: Mutex::default(),
            tools: Mutex::default(),
        }
    }

    /// The process-wide registry, `package://` through `ORCESTRA_PACKAGE_PATH` and
    /// `ROS_PACKAGE_PATH`: what physics, grounding and validation use.
    pub fn shared() -> &'static ModelRegistry {
        static SHARED: OnceLock<ModelRegistry> = OnceLock::new();
        SHARED.get_or_init(|| ModelRegistry::new(PackagePath::from_env()))
    }

    /// The `package://` search path.
    pub fn packages(&self) -> &PackagePath {
        &self.packages
    }

    /// A catalogue tool, loaded on first use and shared.
    pub fn tool(&self, tool: ToolModel) -> Result<Arc<LoadedTool>, ModelError> {
        if let Some(hit) = self.tools.lock().ok().and_then(|c| c.get(&tool).cloned()) {
            return Ok(hit);
        }
        let loaded = Arc::new(LoadedTool::load(tool)?);
        if let Ok(mut c) = self.tools.lock() {
            c.insert(tool, loaded.clone());
        }
        Ok(loaded)
    }

    /// The tool a placed robot carries, checked against its model (arms only, within the
    /// payload); `None` when it carries none.
    pub fn tool_of(&self, robot: &PlacedRobot) -> Result<Option<Arc<LoadedTool>>, ModelError> {
        let Some(tool) = robot.tool else {
            return Ok(None);
        };
        let loaded = self.tool(tool)?;
        crate::tool::check_tool_fits(&robot.model, &loaded)?;
        Ok(Some(loaded))
    }

    /// The model, loaded on first use; a relative custom URDF path resolves against
    /// `base_dir` (else the working directory).
    pub fn get(
        &self,
        model: &RobotModel,
        base_dir: Option<&Path>,
    ) -> Result<Arc<LoadedModel>, ModelError> {
        let key = match model {
            RobotModel::Custom { urdf, .. } => {
                let path = match base_dir {
                    Some(dir) if Path::new(urdf).is_relative() => dir.join(urdf),
                    _ => PathBuf::from(urdf),
                };
                let stamp = std::fs::metadata(&path)
                    .ok()
                    .and_then(|m| Some((m.modified().ok()?, m.len())));
                Key::Custom {
                    model: model.clone(),
                    path,
                    stamp,
                }
            }
            builtin => Key::Builtin(builtin.clone()),
        };
        if let Some(hit) = self.cache.lock().ok().and_then(|c| c.get(&key).cloned()) {
            return Ok(hit);
        }
        let description = match &key {
            Key::Custom { path, .. } => load_urdf_file(path, &self.packages)?,
            Key::Builtin(m) => {
                let info = model_info(m).ok_or_else(|| ModelError::UnknownModel(m.to_string()))?;
                parse_urdf_str(info.urdf, None, &PackagePath::new())?
            }
        };
        let loaded = Arc::new(LoadedModel::new(model, description)?);
        if let Ok(mut c) = self.cache.lock() {
            c.insert(key, loaded.clone());
        }
        Ok(loaded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_once_with_their_catalogue_links() {
        let registry = ModelRegistry::new(PackagePath::new());
        for model in RobotModel::BUILTIN {
            let a = registry.get(&model, None).unwrap();
            let b = registry.get(&model, None).unwrap();
            assert!(Arc::ptr_eq(&a, &b), "{model} is cached");
            let info = model_info(&model).unwrap();
            assert_eq!(a.base_link_name(), info.base_link);
            assert_eq!(a.tool_link_name(), info.tool_link);
            assert_eq!(a.default_joints.len(), a.description.dof());
        }
        let missing = RobotModel::Custom {
            urdf: "/no/such/robot.urdf".into(),
            embodiment: Embodiment::Manipulator,
            tip_link: None,
        };
        assert!(matches!(
            registry.get(&missing, None),
            Err(ModelError::Io { .. })
        ));
    }
}
