//! The scene's colliders `C` of eq. (3): parry shapes in the world frame behind a BVH.
//!
//! - Labelled objects: box, sphere, upright cylinder; a mesh object is its bounding box (the
//!   scene stores a mesh's half extents, and grounding needs no finer surface than that).
//! - Support surfaces: a solid block from the floor up to the top face, as the twin and the
//!   collision checks model tables (never thinner than the surface's slab `thickness`).
//! - Placed robots: every link's solids of the model's collision model (box, cylinder,
//!   capsule, sphere, and the convex hull of each collision mesh: STL, OBJ, COLLADA) from
//!   the shared [`ModelRegistry`], at the robot's current joint state, or at the model's
//!   default joints when the scene gives none.
//!
//! One BVH over the world AABBs of all shapes makes a ray query logarithmic in the number of
//! colliders; [`SceneColliders::cast_ray`] returns the first hit with its normal and tag.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_plan::{Floor, ObjectShape, PlacedRobot, RobotModel, Scene};
use orcestra_robot_model::{CollisionGeometry, ConvexHull, LoadedModel, ModelRegistry};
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
    /// The convex hull of a collision mesh (shared with the robot's collision model).
    Hull(Arc<ConvexHull>),
}

impl ColliderShape {
    fn cast(&self, pose: &Pose, ray: &Ray, max_t: f64) -> Option<f64> {
        match self {
            ColliderShape::Cuboid(s) => s.cast_ray(pose, ray, max_t, true),
            ColliderShape::Ball(s) => s.cast_ray(pose, ray, max_t, true),
            ColliderShape::Cylinder(s) => s.cast(pose, ray, max_t).map(|(t, _)| t),
            ColliderShape::Capsule(s) => s.cast_ray(pose, ray, max_t, true),
            ColliderShape::Hull(h) => h.polyhedron().cast_ray(pose, ray, max_t, true),
        }
    }

    /// Time of impact and outward normal (world).
    fn cast_with_normal(&self, pose: &Pose, ray: &Ray, max_t: f64) -> Option<(f64, Vector)> {
        let hit = match self {
            ColliderShape::Cuboid(s) => s.cast_ray_and_get_normal(pose, ray, max_t, true),
            ColliderShape::Ball(s) => s.cast_ray_and_get_normal(pose, ray, max_t, true),
            ColliderShape::Cylinder(s) => return s.cast(pose, ray, max_t),
            ColliderShape::Capsule(s) => s.cast_ray_and_get_normal(pose, ray, max_t, true),
            ColliderShape::Hull(h) => h
                .polyhedron()
                .cast_ray_and_get_normal(pose, ray, max_t, true),
        };
        hit.map(|h| (h.time_of_impact, h.normal))
    }

    pub(crate) fn aabb(&self, pose: &Pose) -> Aabb {
        match self {
            ColliderShape::Cuboid(s) => Shape::compute_aabb(s, pose),
            ColliderShape::Ball(s) => Shape::compute_aabb(s, pose),
            ColliderShape::Cylinder(s) => s.aabb(pose),
            ColliderShape::Capsule(s) => Shape::compute_aabb(s, pose),
            ColliderShape::Hull(h) => Shape::compute_aabb(h.polyhedron(), pose),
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

/// A collision solid as a collider shape in the solid's own frame (every shape here,
/// cylinders and capsules included, is centred on that frame with its axis along z).
pub(crate) fn link_shape(geometry: &CollisionGeometry) -> ColliderShape {
    match geometry {
        CollisionGeometry::Box { half_extents } => {
            ColliderShape::Cuboid(Cuboid::new(vector_from_vector3(half_extents)))
        }
        CollisionGeometry::Cylinder { radius, length } => ColliderShape::Cylinder(ZCylinder {
            radius: *radius,
            half_height: 0.5 * length,
        }),
        CollisionGeometry::Capsule { radius, length } => {
            ColliderShape::Capsule(Capsule::new_z(0.5 * length, *radius))
        }
        CollisionGeometry::Sphere { radius } => ColliderShape::Ball(Ball::new(*radius)),
        CollisionGeometry::ConvexHull(hull) => ColliderShape::Hull(hull.clone()),
    }
}

fn robot_error(robot: &PlacedRobot, reason: impl std::fmt::Display) -> GroundingError {
    GroundingError::Robot {
        id: robot.id.clone(),
        reason: reason.to_string(),
    }
}

/// The robot's loaded model from the shared registry, or `None` (with a warning) for a
/// custom URDF that cannot be loaded.
fn loaded_model(robot: &PlacedRobot) -> Result<Option<Arc<LoadedModel>>, GroundingError> {
    match ModelRegistry::shared().get(&robot.model, None) {
        Ok(m) => Ok(Some(m)),
        Err(e) if matches!(robot.model, RobotModel::Custom { .. }) => {
            tracing::warn!(robot = %robot.id, error = %e,
                "custom URDF not loadable: its geometry is left out of grounding");
            Ok(None)
        }
        Err(e) => Err(robot_error(robot, e)),
    }
}

fn robot_colliders(robot: &PlacedRobot, out: &mut Vec<Collider>) -> Result<(), GroundingError> {
    let Some(model) = loaded_model(robot)? else {
        return Ok(());
    };
    let q = model.joints_of(robot);
    let world_from_links = model
        .world_link_poses(&robot.world_from_base, &q)
        .map_err(|e| robot_error(robot, e))?;
    link_colliders(
        &robot.id,
        &model.description,
        &model.collision,
        &world_from_links,
        out,
    );
    tool_colliders(robot, &model, &world_from_links, out);
    Ok(())
}

/// The solids of the tool on an arm's flange, open, tagged as links of the robot. A tool
/// that does not fit the robot is left out with a warning (validation refuses its plans).
fn tool_colliders(
    robot: &PlacedRobot,
    model: &orcestra_robot_model::LoadedModel,
    world_from_links: &[nalgebra::Isometry3<f64>],
    out: &mut Vec<Collider>,
) {
    let tool = match orcestra_robot_model::ModelRegistry::shared().tool_of(robot) {
        Ok(Some(tool)) => tool,
        Ok(None) => return,
        Err(e) => {
            tracing::warn!(robot = %robot.id, error = %e, "tool left out of grounding");
            return;
        }
    };
    let Some(world_from_flange) = model.tool_link.and_then(|l| world_from_links.get(l)) else {
        return;
    };
    let Ok(world_from_tool_links) = tool.world_link_poses(world_from_flange, &tool.open_joints())
    else {
        return;
    };
    link_colliders(
        &robot.id,
        &tool.description,
        &tool.collision,
        &world_from_tool_links,
        out,
    );
}

/// Every link's collision solids at `world_from_links`, tagged as links of robot `id`.
fn link_colliders(
    id: &str,
    description: &orcestra_robot_model::RobotDescription,
    collision: &orcestra_robot_model::CollisionModel,
    world_from_links: &[nalgebra::Isometry3<f64>],
    out: &mut Vec<Collider>,
) {
    for (index, (link, world_from_link)) in
        description.links.iter().zip(world_from_links).enumerate()
    {
        for element in collision.link_shapes(index) {
            out.push(Collider {
                tag: ColliderTag::Robot {
                    id: id.to_owned(),
                    link: link.name.clone(),
                },
                shape: link_shape(&element.geometry),
                world_from_shape: pose_from_isometry(&(world_from_link * element.link_from_shape)),
            });
        }
    }
}
