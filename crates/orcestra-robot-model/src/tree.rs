//! The kinematic tree: links and joints by index, with tree forward kinematics.

use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::ModelError;

/// Index of a link in [`RobotDescription::links`].
pub type LinkId = usize;
/// Index of a joint in [`RobotDescription::joints`].
pub type JointId = usize;

/// Joint types orcestra simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rigid connection.
    Fixed,
    /// Rotation about `axis` within limits.
    Revolute,
    /// Unlimited rotation about `axis`.
    Continuous,
    /// Translation along `axis` within limits.
    Prismatic,
}

impl JointKind {
    /// Whether the joint has a degree of freedom.
    pub fn is_movable(self) -> bool {
        self != JointKind::Fixed
    }
}

/// Joint limits (SI). Continuous joints have infinite position limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit, rad or m.
    pub lower: f64,
    /// Upper position limit, rad or m.
    pub upper: f64,
    /// Velocity limit, rad/s or m/s (infinite when the URDF gives none).
    pub velocity: f64,
    /// Effort limit, N·m or N.
    pub effort: f64,
    /// Acceleration limit, rad/s² (URDF 1.2 `acceleration`), when known.
    pub acceleration: Option<f64>,
}

impl JointLimits {
    /// Whether `value` lies within the position limits.
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }

    /// Middle of the position range (0 for unlimited joints).
    pub fn mid(&self) -> f64 {
        if self.lower.is_finite() && self.upper.is_finite() {
            0.5 * (self.lower + self.upper)
        } else {
            0.0
        }
    }
}

/// A joint between a parent and a child link.
#[derive(Debug, Clone)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Type.
    pub kind: JointKind,
    /// Parent link.
    pub parent_link: LinkId,
    /// Child link.
    pub child_link: LinkId,
    /// Joint frame in the parent link frame (URDF `<origin>`).
    pub parent_from_joint: Isometry3<f64>,
    /// Unit axis of motion, in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits.
    pub limits: JointLimits,
    /// Position of this joint in the movable-joint vector, `None` for fixed joints.
    pub dof_index: Option<usize>,
}

impl Joint {
    /// Transform from the child link frame to the parent link frame at joint value `value`.
    pub fn parent_from_child(&self, value: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Fixed => self.parent_from_joint,
            JointKind::Revolute | JointKind::Continuous => {
                self.parent_from_joint
                    * Isometry3::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&self.axis, value),
                    )
            }
            JointKind::Prismatic => {
                self.parent_from_joint
                    * Isometry3::from_parts(
                        Translation3::from(self.axis.into_inner() * value),
                        UnitQuaternion::identity(),
                    )
            }
        }
    }
}

/// Colour of a visual, linear RGBA in 0..1.
pub type Rgba = [f32; 4];

/// Link geometry, SI units.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Box centred on its frame.
    Box {
        /// Half side lengths along x, y, z.
        half_extents: Vector3<f64>,
    },
    /// Cylinder along the frame's z axis, centred.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Full length along z.
        length: f64,
    },
    /// Capsule along z, centred.
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the cylindrical part.
        length: f64,
    },
    /// Sphere centred on its frame.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A mesh file (STL, OBJ, DAE) found on disk.
    Mesh {
        /// Resolved file path.
        path: PathBuf,
        /// Scale along x, y, z.
        scale: Vector3<f64>,
    },
}

/// One visual or collision element of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Shape frame in the link frame.
    pub link_from_shape: Isometry3<f64>,
    /// The geometry.
    pub geometry: Geometry,
    /// Colour, for visuals that name one.
    pub color: Option<Rgba>,
}

/// Mass properties of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Centre-of-mass frame in the link frame (inertia is expressed in it).
    pub link_from_com: Isometry3<f64>,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia tensor about the centre of mass, kg·m².
    pub inertia: Matrix3<f64>,
}

/// A rigid body of the robot.
#[derive(Debug, Clone)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// Mass properties; `None` for massless frames.
    pub inertial: Option<Inertial>,
    /// Visual geometry.
    pub visuals: Vec<Shape>,
    /// Collision geometry.
    pub collisions: Vec<Shape>,
    /// The joint whose child this link is (`None` for the root).
    pub parent_joint: Option<JointId>,
    /// Joints whose parent this link is.
    pub child_joints: Vec<JointId>,
}

/// Something the loader had to work around, e.g. a mesh file that is not there.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelWarning {
    /// A mesh could not be found; the element fell back to another shape or was dropped.
    MissingMesh {
        /// The link.
        link: String,
        /// The URI as written in the URDF.
        uri: String,
        /// What was used instead.
        fallback: String,
    },
    /// A mimic joint is loaded as an independent joint.
    MimicIgnored {
        /// The joint.
        joint: String,
    },
    /// A collision element has no solid in the collision model (an unreadable mesh, a
    /// degenerate size): nothing collides with it.
    CollisionLeftOut {
        /// The link.
        link: String,
        /// Why.
        reason: LeftOutReason,
    },
}

/// Why a collision element has no solid in the collision model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LeftOutReason {
    /// The mesh file could not be read or parsed.
    #[error("mesh {} cannot be read: {detail}", path.display())]
    MeshUnreadable {
        /// The mesh file.
        path: std::path::PathBuf,
        /// What the mesh loader said.
        detail: String,
    },
    /// The mesh's vertices span no volume (flat or a single point): no convex hull.
    #[error("mesh {} spans no volume", path.display())]
    NoVolume {
        /// The mesh file.
        path: std::path::PathBuf,
    },
    /// A primitive of zero or negative size.
    #[error("degenerate collision primitive")]
    DegeneratePrimitive,
}

impl std::fmt::Display for ModelWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelWarning::MissingMesh {
                link,
                uri,
                fallback,
            } => write!(f, "link `{link}`: mesh `{uri}` not found, using {fallback}"),
            ModelWarning::MimicIgnored { joint } => {
                write!(
                    f,
                    "joint `{joint}`: mimic ignored, loaded as independent joint"
                )
            }
            ModelWarning::CollisionLeftOut { link, reason } => {
                write!(f, "link `{link}`: collision shape left out ({reason})")
            }
        }
    }
}

/// A validated kinematic tree loaded from a URDF.
#[derive(Debug, Clone)]
pub struct RobotDescription {
    /// URDF robot name.
    pub name: String,
    /// All links; parents come before children.
    pub links: Vec<Link>,
    /// All joints, in URDF file order.
    pub joints: Vec<Joint>,
    /// The root link (always index 0).
    pub root_link: LinkId,
    /// Movable joints in URDF file order: the order of every joint vector `q`.
    pub movable_joints: Vec<JointId>,
    /// What the loader worked around.
    pub warnings: Vec<ModelWarning>,
    /// The collision model, built on first use (see [`RobotDescription::collision_model`]).
    pub(crate) collision: std::sync::OnceLock<std::sync::Arc<crate::CollisionModel>>,
}

impl RobotDescription {
    /// Every link's collision solids — primitives and the convex hulls of collision meshes —
    /// built on first use and kept with the description, so a description shared through
    /// the [`crate::ModelRegistry`] hulls its meshes once for validation, grounding and the
    /// twin alike.
    pub fn collision_model(&self) -> &std::sync::Arc<crate::CollisionModel> {
        self.collision
            .get_or_init(|| std::sync::Arc::new(crate::CollisionModel::build(self)))
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.movable_joints.len()
    }

    /// Names of the movable joints, in joint-vector order.
    pub fn movable_joint_names(&self) -> Vec<&str> {
        self.movable_joints
            .iter()
            .map(|&j| self.joints[j].name.as_str())
            .collect()
    }

    /// Limits of the movable joints, in joint-vector order.
    pub fn movable_joint_limits(&self) -> Vec<JointLimits> {
        self.movable_joints
            .iter()
            .map(|&j| self.joints[j].limits)
            .collect()
    }

    /// Finds a link by name.
    pub fn link_id(&self, name: &str) -> Result<LinkId, ModelError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| ModelError::UnknownLink {
                name: name.to_owned(),
                known: self
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Finds a joint by name.
    pub fn joint_id(&self, name: &str) -> Result<JointId, ModelError> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| ModelError::UnknownJoint(name.to_owned()))
    }

    /// Checks a joint vector: right length and every value finite.
    pub fn check_joint_vector(&self, q: &[f64]) -> Result<(), ModelError> {
        if q.len() != self.dof() {
            return Err(ModelError::JointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ModelError::NonFiniteJoint { index, value });
        }
        Ok(())
    }

    /// Checks a joint vector and that every value lies within its joint's limits.
    pub fn check_joint_limits(&self, q: &[f64]) -> Result<(), ModelError> {
        self.check_joint_vector(q)?;
        for (&j, &value) in self.movable_joints.iter().zip(q) {
            let joint = &self.joints[j];
            if !joint.limits.contains(value) {
                return Err(ModelError::OutOfLimits {
                    joint: joint.name.clone(),
                    value,
                    lower: joint.limits.lower,
                    upper: joint.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// Forward kinematics of the whole tree: `root_from_link` for every link, at joint
    /// vector `q` (movable-joint order).
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, ModelError> {
        self.check_joint_vector(q)?;
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        // Links are stored parents-first, so one pass suffices.
        for (id, link) in self.links.iter().enumerate() {
            if let Some(j) = link.parent_joint {
                let joint = &self.joints[j];
                let value = joint.dof_index.map_or(0.0, |i| q[i]);
                poses[id] = poses[joint.parent_link] * joint.parent_from_child(value);
            }
        }
        Ok(poses)
    }

    /// Pose of one link in the root frame at joint vector `q`.
    pub fn link_pose(&self, q: &[f64], link: &str) -> Result<Isometry3<f64>, ModelError> {
        let id = self.link_id(link)?;
        Ok(self.link_poses(q)?[id])
    }

    /// Joints on the path from `base` down to `tip` (fixed joints included), base first.
    pub fn chain_joints(&self, base: &str, tip: &str) -> Result<Vec<JointId>, ModelError> {
        let base_id = self.link_id(base)?;
        let mut link = self.link_id(tip)?;
        let mut joints = Vec::new();
        while link != base_id {
            match self.links[link].parent_joint {
                Some(j) => {
                    joints.push(j);
                    link = self.joints[j].parent_link;
                }
                None => {
                    return Err(ModelError::NotAnAncestor {
                        base: base.to_owned(),
                        tip: tip.to_owned(),
                    });
                }
            }
        }
        joints.reverse();
        Ok(joints)
    }

    /// Total mass of all links, kg.
    pub fn total_mass(&self) -> f64 {
        self.links
            .iter()
            .filter_map(|l| l.inertial.as_ref())
            .map(|i| i.mass)
            .sum()
    }

    /// Mid-range joint vector (0 for unlimited joints).
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.movable_joint_limits()
            .iter()
            .map(|l| l.mid())
            .collect()
    }
}
