//! Overlap and containment queries on the scene's colliders, for validation's collision
//! checks: an arm link swept along a trajectory, a base footprint along a route, a target
//! point inside an obstacle. They share the colliders and the BVH that grounding builds, so
//! "what the ray hits" and "what the arm collides with" are the same geometry.
//!
//! Shapes are the collision model's solids (`orcestra_robot_model::CollisionGeometry`,
//! mesh hulls included) or URDF primitives ([`QueryGeometry`]); a raw URDF mesh element has
//! no solid until the collision model hulls it, so it overlaps nothing here.

use std::borrow::Cow;

use nalgebra::{Isometry3, Point3};
use orcestra_robot_model::{CollisionGeometry, Geometry};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Rotation};
use parry3d_f64::query::{contact, intersection_test};
use parry3d_f64::shape::{Cylinder, Shape};

use crate::colliders::{ColliderShape, ColliderTag, SceneColliders, link_shape};
use crate::convert::{pose_from_isometry, vector_from_point};

impl ColliderShape {
    /// Runs `f` on the parry shape and pose of this collider (our z-axis cylinder becomes
    /// parry's y-axis one, turned onto z).
    fn with_parry<R>(&self, pose: &Pose, f: impl FnOnce(&dyn Shape, &Pose) -> R) -> R {
        match self {
            ColliderShape::Cuboid(s) => f(s, pose),
            ColliderShape::Ball(s) => f(s, pose),
            ColliderShape::Capsule(s) => f(s, pose),
            ColliderShape::Hull(h) => f(h.polyhedron(), pose),
            ColliderShape::Cylinder(c) => {
                let cylinder = Cylinder::new(c.half_height, c.radius);
                let y_to_z =
                    Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
                f(&cylinder, &(*pose * y_to_z))
            }
        }
    }

    /// How deep `p` (world) lies inside the solid, or `None` outside it.
    fn depth_of(&self, pose: &Pose, p: parry3d_f64::math::Vector) -> Option<f64> {
        if let ColliderShape::Cylinder(c) = self {
            let local = pose.inverse_transform_point(p);
            let radial = (local.x * local.x + local.y * local.y).sqrt();
            let depth = (c.radius - radial).min(c.half_height - local.z.abs());
            return (depth >= 0.0).then_some(depth);
        }
        self.with_parry(pose, |shape, pose| {
            let projection = shape.project_point(pose, p, false);
            projection
                .is_inside
                .then(|| (projection.point - p).length())
        })
    }
}

/// Whether two shapes overlap. An unsupported pair counts as overlapping (a collision
/// check must not pass what it cannot test).
fn shapes_overlap(a: &ColliderShape, pose_a: &Pose, b: &ColliderShape, pose_b: &Pose) -> bool {
    a.with_parry(pose_a, |sa, pa| {
        b.with_parry(pose_b, |sb, pb| match intersection_test(pa, sa, pb, sb) {
            Ok(i) => i.intersecting,
            Err(_) => {
                tracing::warn!("unsupported shape pair in an overlap test: counted as overlapping");
                true
            }
        })
    })
}

/// Whether two shapes come within `margin` of each other (touching and overlapping
/// included). An unsupported pair counts as within (a clearance check must not pass what
/// it cannot test).
fn shapes_within(
    a: &ColliderShape,
    pose_a: &Pose,
    b: &ColliderShape,
    pose_b: &Pose,
    margin: f64,
) -> bool {
    if margin <= 0.0 {
        return shapes_overlap(a, pose_a, b, pose_b);
    }
    a.with_parry(pose_a, |sa, pa| {
        b.with_parry(pose_b, |sb, pb| match contact(pa, sa, pb, sb, margin) {
            Ok(c) => c.is_some(),
            Err(_) => {
                tracing::warn!("unsupported shape pair in a clearance test: counted as too close");
                true
            }
        })
    })
}

/// What a collision query takes: a collision model's solid, or a URDF primitive.
pub trait QueryGeometry {
    /// The solid, `None` when there is none (a raw mesh element, a degenerate size).
    fn solid(&self) -> Option<Cow<'_, CollisionGeometry>>;
}

impl QueryGeometry for CollisionGeometry {
    fn solid(&self) -> Option<Cow<'_, CollisionGeometry>> {
        Some(Cow::Borrowed(self))
    }
}

impl QueryGeometry for Geometry {
    fn solid(&self) -> Option<Cow<'_, CollisionGeometry>> {
        CollisionGeometry::from_primitive(self).map(Cow::Owned)
    }
}

fn query_shape<G: QueryGeometry + ?Sized>(geometry: &G) -> Option<ColliderShape> {
    geometry.solid().map(|g| link_shape(&g))
}

/// Whether two solids at world poses overlap (touching counts). A geometry without a solid
/// overlaps nothing.
pub fn geometries_overlap<A: QueryGeometry + ?Sized, B: QueryGeometry + ?Sized>(
    a: &A,
    world_from_a: &Isometry3<f64>,
    b: &B,
    world_from_b: &Isometry3<f64>,
) -> bool {
    match (query_shape(a), query_shape(b)) {
        (Some(sa), Some(sb)) => shapes_overlap(
            &sa,
            &pose_from_isometry(world_from_a),
            &sb,
            &pose_from_isometry(world_from_b),
        ),
        _ => false,
    }
}

impl SceneColliders {
    /// The collider with the lowest index that overlaps `geometry` placed at
    /// `world_from_shape`, among those `skip` returns `false` for (skip the robot's own
    /// links, objects the tool may touch). Touching counts as overlapping.
    pub fn first_overlap<G: QueryGeometry + ?Sized>(
        &self,
        geometry: &G,
        world_from_shape: &Isometry3<f64>,
        skip: impl Fn(&ColliderTag) -> bool,
    ) -> Option<ColliderTag> {
        let shape = query_shape(geometry)?;
        let pose = pose_from_isometry(world_from_shape);
        let aabb = shape.aabb(&pose);
        let mut candidates: Vec<u32> = self.bvh.intersect_aabb(&aabb).collect();
        candidates.sort_unstable();
        candidates.into_iter().find_map(|i| {
            let c = self.colliders.get(i as usize)?;
            (!skip(&c.tag) && shapes_overlap(&shape, &pose, &c.shape, &c.world_from_shape))
                .then(|| c.tag.clone())
        })
    }

    /// The collider with the lowest index that comes within `margin` of `geometry` placed at
    /// `world_from_shape` (overlapping and touching included), among those `skip` returns
    /// `false` for: a clearance test, for planners that keep away from what they pass.
    /// `margin` 0 is [`SceneColliders::first_overlap`].
    pub fn first_within<G: QueryGeometry + ?Sized>(
        &self,
        geometry: &G,
        world_from_shape: &Isometry3<f64>,
        margin: f64,
        skip: impl Fn(&ColliderTag) -> bool,
    ) -> Option<ColliderTag> {
        if margin.is_nan() || margin <= 0.0 {
            return self.first_overlap(geometry, world_from_shape, skip);
        }
        let shape = query_shape(geometry)?;
        let pose = pose_from_isometry(world_from_shape);
        let aabb = shape.aabb(&pose).loosened(margin);
        let mut candidates: Vec<u32> = self.bvh.intersect_aabb(&aabb).collect();
        candidates.sort_unstable();
        candidates.into_iter().find_map(|i| {
            let c = self.colliders.get(i as usize)?;
            (!skip(&c.tag) && shapes_within(&shape, &pose, &c.shape, &c.world_from_shape, margin))
                .then(|| c.tag.clone())
        })
    }

    /// The collider `point_world` lies deepest inside, with that depth (distance to its
    /// surface, m), among those `skip` returns `false` for; `None` when the point is in free
    /// space. A point on a surface is inside at depth 0.
    pub fn deepest_containing(
        &self,
        point_world: &Point3<f64>,
        skip: impl Fn(&ColliderTag) -> bool,
    ) -> Option<(ColliderTag, f64)> {
        if !point_world.coords.iter().all(|c| c.is_finite()) {
            return None;
        }
        let p = vector_from_point(point_world);
        let mut candidates: Vec<u32> = self.bvh.intersect_aabb(&Aabb::new(p, p)).collect();
        candidates.sort_unstable();
        let mut best: Option<(usize, f64)> = None;
        for i in candidates {
            let Some(c) = self.colliders.get(i as usize) else {
                continue;
            };
            if skip(&c.tag) {
                continue;
            }
            if let Some(depth) = c.shape.depth_of(&c.world_from_shape, p)
                && best.is_none_or(|(_, d)| depth > d)
            {
                best = Some((i as usize, depth));
            }
        }
        best.and_then(|(i, depth)| Some((self.colliders.get(i)?.tag.clone(), depth)))
    }
}
