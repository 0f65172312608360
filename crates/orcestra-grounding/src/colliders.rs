//! The scene's colliders `C` of eq. (3): parry shapes in the world frame behind a BVH.
//!
//! - Labelled objects: box, sphere, upright cylinder; a mesh object is its bounding box (the
//!   scene stores a mesh's half extents, and grounding needs no finer surface than that).
//! - Support surfaces: a solid block from the floor up to the top face, as the twin and the
//!   collision checks model tables (never thinner than the surface's slab `thickness`).
//! - Placed robots: every link's collision shapes (box, cylinder, capsule, sphere) at the
//!   robot's current joint state, or at the model's home configuration
//!   (`catalogue::home_configuration`) when the scene gives none.
//!   Mesh collision elements are skipped (orcestra's built-in URDFs have none).
//!
//! One BVH over the world AABBs of all shapes makes a ray query logarithmic in the number of
//! colliders; [`SceneColliders::cast_ray`] returns the first hit with its normal and tag.

use std::path::Path;
use std::sync::OnceLock;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_plan::{Floor, ObjectShape, PlacedRobot, RobotModel, Scene};
use orcestra_robot_model::catalogue::home_configuration;
use orcestra_robot_model::{
    Geometry, PackagePath, RobotDescription, builtin_description, load_urdf_file, model_info,
};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Shape};
use serde::{Deserialize, Serialize};

use crate::GroundingError;
use crate::camera::WorldRay;
use crate::convert::{
    aabb_corners, point_from_vector, pose_from_isometry, vector_from_point, vector_from_vector3,
    vector3_from_vector,
};
use crate::cylinder::ZCylinder;

/// What a collider belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ColliderTag {
    /// A labelled scene object.
    Object {
        /// The object's label.
        label: String,
    },
    /// A support surface (table).
    Surface {
        /// The surface's id.
        id: String,
    },
    /// One collision element of a placed robot's link.
    Robot {
        /// The placed robot's id.
        id: String,
        /// The URDF link.
        link: String,
    },
}

/// The first collider a ray meets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RayHit {
    /// Distance along the (unit-direction) ray, m; 0 when the ray starts inside the collider.
    pub t: f64,
    /// Hit point, world frame, m.
    pub point_world: Point3<f64>,
    /// Outward surface normal at the hit point, world frame (unreliable when `t` is 0).
    pub normal_world: Vector3<f64>,
    /// What was hit.
    pub tag: ColliderTag,
    /// Index of the collider in [`SceneColliders::colliders`].
    pub collider: usize,
}

/// A collider as seen from outside: its tag and world AABB.
#[derive(Debug, Clone, PartialEq)]
pub struct ColliderInfo {
    /// What it belongs to.
    pub tag: ColliderTag,
    /// Minimum corner of its world AABB, m.
    pub aabb_min_world: Point3<f64>,
    /// Maximum corner of its world AABB, m.
    pub aabb_max_world: Point3<f64>,
}

/// The primitive shapes grounding casts rays against (an enum, not `dyn Shape`: no
/// allocation per collider and a direct call per ray test).
#[derive(Debug, Clone)]
pub(crate) enum ColliderShape {
    Cuboid(Cuboid),
    Ball(Ball),
    /// Upright along the local z, cast in closed form (see the `cylinder` module).
    Cylinder(ZCylinder),
    Capsule(Capsule),
}

impl ColliderShape {
    fn cast(&self, pose: &Pose, ray: &Ray, max_t: f64) -> Option<f64> {
        match self {
            ColliderShape::Cuboid(s) => s.cast_ray(pose, ray, max_t, true),
            ColliderShape::Ball(s) => s.cast_ray(pose, ray, max_t, true),
            ColliderShape::Cylinder(s) => s.cast(pose, ray, max_t).map(|(t, _)| t),
            ColliderShape::Capsule(s) => s.cast_ray(pose, ray, max_t, true),
        }
    }

    /// Time of impact and outward normal (world).
    fn cast_with_normal(&self, pose: &Pose, ray: &Ray, max_t: f64) -> Option<(f64, Vector)> {
        let hit = match self {
            ColliderShape::Cuboid(s) => s.cast_ray_and_get_normal(pose, ray, max_t, true),
            ColliderShape::Ball(s) => s.cast_ray_and_get_normal(pose, ray, max_t, true),
            ColliderShape::Cylinder(s) => return s.cast(pose, ray, max_t),
            ColliderShape::Capsule(s) => s.cast_ray_and_get_normal(pose, ray, max_t, true),
        };
        hit.map(|h| (h.time_of_impact, h.normal))
    }

    pub(crate) fn aabb(&self, pose: &Pose) -> Aabb {
        match self {
            ColliderShape::Cuboid(s) => Shape::compute_aabb(s, pose),
            ColliderShape::Ball(s) => Shape::compute_aabb(s, pose),
            ColliderShape::Cylinder(s) => s.aabb(pose),
            ColliderShape::Capsule(s) => Shape::compute_aabb(s, pose),
        }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Collider {
    pub(crate) tag: ColliderTag,
    pub(crate) shape: ColliderShape,
    pub(crate) world_from_shape: Pose,
}

/// All colliders of a scene snapshot with a BVH over them. Build it once per snapshot (it is
/// a copy: moving a robot or an object afterwards needs a rebuild).
#[derive(Debug, Clone)]
pub struct SceneColliders {
    pub(crate) colliders: Vec<Collider>,
    pub(crate) bvh: Bvh,
    floor: Floor,
}

impl SceneColliders {
    /// Builds the colliders of every labelled object, support surface and placed robot.
    ///
    /// Errors on an object or surface with a non-positive or non-finite size and on a
    /// built-in robot whose joint vector does not fit its model (wrong length, non-finite).
    /// A custom-URDF robot whose file cannot be loaded is skipped with a warning: grounding
    /// still works on the rest of the scene, and validation reports the robot itself.
    pub fn from_scene(scene: &Scene) -> Result<SceneColliders, GroundingError> {
        let floor = &scene.floor;
        if !(floor.height.is_finite()
            && floor
                .half_extents
                .iter()
                .all(|h| h.is_finite() && *h >= 0.0))
        {
            return Err(invalid_shape(
                "floor",
                "floor",
                format!(
                    "height {} and half extents {:?} must be finite (extents ≥ 0)",
                    floor.height, floor.half_extents
                ),
            ));
        }
        let mut colliders = Vec::new();
        for object in &scene.objects {
            colliders.push(object_collider(
                &object.label,
                &object.shape,
                &object.world_from_object,
            )?);
        }
        for surface in &scene.surfaces {
            let top = surface.height;
            let depth = (top - scene.floor.height).max(surface.thickness);
            let half_extents = [
                surface.half_extents[0],
                surface.half_extents[1],
                0.5 * depth,
            ];
            check_size("surface", &surface.id, &half_extents)?;
            if !(surface.centre.iter().all(|c| c.is_finite())
                && top.is_finite()
                && surface.yaw.is_finite())
            {
                return Err(invalid_shape(
                    "surface",
                    &surface.id,
                    "pose is not finite".to_owned(),
                ));
            }
            let world_from_surface = Isometry3::from_parts(
                Translation3::new(surface.centre[0], surface.centre[1], top - 0.5 * depth),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), surface.yaw),
            );
            colliders.push(Collider {
                tag: ColliderTag::Surface {
                    id: surface.id.clone(),
                },
                shape: ColliderShape::Cuboid(Cuboid::new(vector_from_vector3(&Vector3::from(
                    half_extents,
                )))),
                world_from_shape: pose_from_isometry(&world_from_surface),
            });
        }
        for robot in &scene.robots {
            robot_colliders(robot, &mut colliders)?;
        }
        let aabbs: Vec<Aabb> = colliders
            .iter()
            .map(|c| c.shape.aabb(&c.world_from_shape))
            .collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        tracing::debug!(
            scene = %scene.name,
            colliders = colliders.len(),
            "built grounding colliders"
        );
        Ok(SceneColliders {
            colliders,
            bvh,
            floor: scene.floor.clone(),
        })
    }

    /// The scene's floor (the fallback plane Π of eq. (3)), copied from the snapshot.
    pub fn floor(&self) -> &Floor {
        &self.floor
    }

    /// Number of colliders.
    pub fn len(&self) -> usize {
        self.colliders.len()
    }

    /// Whether there are no colliders at all.
    pub fn is_empty(&self) -> bool {
        self.colliders.is_empty()
    }

    /// Every collider's tag and world AABB, in index order.
    pub fn colliders(&self) -> impl Iterator<Item = ColliderInfo> + '_ {
        self.colliders.iter().map(|c| {
            let (aabb_min_world, aabb_max_world) = aabb_corners(&c.shape.aabb(&c.world_from_shape));
            ColliderInfo {
                tag: c.tag.clone(),
                aabb_min_world,
                aabb_max_world,
            }
        })
    }

    /// The first collider along `ray` (smallest `t ≥ 0`), if any.
    pub fn cast_ray(&self, ray: &WorldRay) -> Option<RayHit> {
        self.cast_ray_within(ray, f64::MAX)
    }

    /// The first collider along `ray` with `t ≤ max_t`, if any.
    pub fn cast_ray_within(&self, ray: &WorldRay, max_t: f64) -> Option<RayHit> {
        if self.colliders.is_empty() || max_t.is_nan() || max_t < 0.0 {
            return None;
        }
        let parry_ray = Ray::new(
            vector_from_point(&ray.origin_world),
            vector_from_vector3(ray.direction_world.as_ref()),
        );
        let (index, t) = self.bvh.cast_ray(&parry_ray, max_t, |leaf, best| {
            let c = self.colliders.get(leaf as usize)?;
            c.shape.cast(&c.world_from_shape, &parry_ray, best)
        })?;
        let index = index as usize;
        let collider = self.colliders.get(index)?;
        // The normal only for the winner: the BVH walk tests times, not normals.
        let normal_world = collider
            .shape
            .cast_with_normal(
                &collider.world_from_shape,
                &parry_ray,
                t * (1.0 + 1e-9) + 1e-12,
            )
            .map(|(_, normal)| vector3_from_vector(normal))
            .unwrap_or_else(|| -ray.direction_world.into_inner());
        Some(RayHit {
            t,
            point_world: point_from_vector(parry_ray.point_at(t)),
            normal_world,
            tag: collider.tag.clone(),
            collider: index,
        })
    }
}

fn invalid_shape(what: &'static str, name: &str, reason: String) -> GroundingError {
    GroundingError::InvalidShape {
        what,
        name: name.to_owned(),
        reason,
    }
}

fn check_size(what: &'static str, name: &str, sizes: &[f64]) -> Result<(), GroundingError> {
    if sizes.iter().all(|s| s.is_finite() && *s > 0.0) {
        Ok(())
    } else {
        Err(invalid_shape(
            what,
            name,
            format!("sizes {sizes:?} must be finite and positive"),
        ))
    }
}

fn object_collider(
    label: &str,
    shape: &ObjectShape,
    world_from_object: &Isometry3<f64>,
) -> Result<Collider, GroundingError> {
    let (shape, world_from_shape) = match shape {
        ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
            check_size("object", label, half_extents)?;
            (
                ColliderShape::Cuboid(Cuboid::new(vector_from_vector3(&Vector3::from(
                    *half_extents,
                )))),
                *world_from_object,
            )
        }
        ObjectShape::Sphere { radius } => {
            check_size("object", label, &[*radius])?;
            (ColliderShape::Ball(Ball::new(*radius)), *world_from_object)
        }
        ObjectShape::Cylinder {
            radius,
            half_height,
        } => {
            check_size("object", label, &[*radius, *half_height])?;
            (
                ColliderShape::Cylinder(ZCylinder {
                    radius: *radius,
                    half_height: *half_height,
                }),
                *world_from_object,
            )
        }
    };
    Ok(Collider {
        tag: ColliderTag::Object {
            label: label.to_owned(),
        },
        shape,
        world_from_shape: pose_from_isometry(&world_from_shape),
    })
}

/// Why a link geometry has no collider shape.
pub(crate) enum LinkShapeError {
    /// Mesh geometry: not loaded here.
    Mesh,
    /// A size is zero, negative or not finite.
    Degenerate(Vec<f64>),
}

/// A URDF link geometry as a collider shape in the element's own frame (every shape here,
/// cylinders and capsules included, is centred on that frame with its axis along z).
pub(crate) fn link_shape(geometry: &Geometry) -> Result<ColliderShape, LinkShapeError> {
    let (shape, sizes) = match geometry {
        Geometry::Box { half_extents } => (
            ColliderShape::Cuboid(Cuboid::new(vector_from_vector3(half_extents))),
            vec![half_extents.x, half_extents.y, half_extents.z],
        ),
        Geometry::Cylinder { radius, length } => (
            ColliderShape::Cylinder(ZCylinder {
                radius: *radius,
                half_height: 0.5 * length,
            }),
            vec![*radius, *length],
        ),
        Geometry::Capsule { radius, length } => (
            ColliderShape::Capsule(Capsule::new_z(0.5 * length, *radius)),
            // A zero-length capsule is a sphere: only the radius must be positive.
            vec![*radius, length + *radius],
        ),
        Geometry::Sphere { radius } => (ColliderShape::Ball(Ball::new(*radius)), vec![*radius]),
        Geometry::Mesh { .. } => return Err(LinkShapeError::Mesh),
    };
    if sizes.iter().all(|s| s.is_finite() && *s > 0.0) {
        Ok(shape)
    } else {
        Err(LinkShapeError::Degenerate(sizes))
    }
}

fn robot_error(robot: &PlacedRobot, reason: impl std::fmt::Display) -> GroundingError {
    GroundingError::Robot {
        id: robot.id.clone(),
        reason: reason.to_string(),
    }
}

/// The robot's description, or `None` (with a warning) for a custom URDF that cannot be
/// loaded.
fn description(robot: &PlacedRobot) -> Result<Option<RobotDescription>, GroundingError> {
    if let RobotModel::Custom { urdf, .. } = &robot.model {
        return match load_urdf_file(Path::new(urdf), &PackagePath::from_env()) {
            Ok(d) => Ok(Some(d)),
            Err(e) => {
                tracing::warn!(robot = %robot.id, urdf = %urdf, error = %e,
                    "custom URDF not loadable: its geometry is left out of grounding");
                Ok(None)
            }
        };
    }
    match cached_builtin(&robot.model) {
        Some(Ok(d)) => Ok(Some(d.clone())),
        Some(Err(e)) => Err(robot_error(robot, e)),
        None => Ok(None),
    }
}

/// The built-in descriptions, parsed once per process: parsing the four embedded URDFs
/// takes milliseconds (most of a default-scene collider build), and they never change.
fn cached_builtin(model: &RobotModel) -> Option<&'static Result<RobotDescription, String>> {
    static CACHE: [OnceLock<Option<Result<RobotDescription, String>>>; 4] = [
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
        OnceLock::new(),
    ];
    let index = RobotModel::BUILTIN.iter().position(|m| m == model)?;
    CACHE[index]
        .get_or_init(|| builtin_description(model).map(|r| r.map_err(|e| e.to_string())))
        .as_ref()
}

/// The configuration of a robot the scene gives no joint vector for, when its model has no
/// home configuration (the Scout's wheels, custom URDFs): zero for every joint, moved into
/// its limits when zero lies outside them.
fn default_configuration(desc: &RobotDescription) -> Vec<f64> {
    desc.movable_joint_limits()
        .iter()
        .map(|l| {
            if l.contains(0.0) || !(l.lower.is_finite() && l.upper.is_finite()) {
                0.0
            } else {
                l.mid()
            }
        })
        .collect()
}

fn robot_colliders(robot: &PlacedRobot, out: &mut Vec<Collider>) -> Result<(), GroundingError> {
    let Some(desc) = description(robot)? else {
        return Ok(());
    };
    let q = if robot.joint_positions.is_empty() {
        let home = home_configuration(&robot.model);
        if home.len() == desc.dof() {
            home.to_vec()
        } else {
            default_configuration(&desc)
        }
    } else {
        robot.joint_positions.clone()
    };
    let root_from_link = desc.link_poses(&q).map_err(|e| robot_error(robot, e))?;
    // `world_from_base` places the model's base link; the tree's poses are in its root.
    let root_from_base = match model_info(&robot.model) {
        Some(info) => {
            let id = desc
                .link_id(info.base_link)
                .map_err(|e| robot_error(robot, e))?;
            root_from_link[id]
        }
        None => Isometry3::identity(),
    };
    let world_from_root = robot.world_from_base * root_from_base.inverse();
    let mut skipped_meshes = 0usize;
    for (link, root_from_this) in desc.links.iter().zip(&root_from_link) {
        let world_from_link = world_from_root * root_from_this;
        for element in &link.collisions {
            let world_from_element = world_from_link * element.link_from_shape;
            let shape = match link_shape(&element.geometry) {
                Ok(shape) => shape,
                Err(LinkShapeError::Mesh) => {
                    skipped_meshes += 1;
                    continue;
                }
                Err(LinkShapeError::Degenerate(sizes)) => {
                    tracing::warn!(robot = %robot.id, link = %link.name, ?sizes,
                        "degenerate collision element skipped");
                    continue;
                }
            };
            out.push(Collider {
                tag: ColliderTag::Robot {
                    id: robot.id.clone(),
                    link: link.name.clone(),
                },
                shape,
                world_from_shape: pose_from_isometry(&world_from_element),
            });
        }
    }
    if skipped_meshes > 0 {
        tracing::warn!(robot = %robot.id, skipped_meshes,
            "mesh collision elements are not grounded against (no mesh loading here)");
    }
    Ok(())
}
