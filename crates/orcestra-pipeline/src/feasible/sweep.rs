//! Swept collision checks of a robot's links along sampled configurations, against the
//! scene's colliders and against its own other links. The links' solids are the model's
//! collision model (`RobotDescription::collision_model`: primitives and the convex hulls
//! of collision meshes), the same geometry grounding casts rays at and the twin collides.

use nalgebra::Isometry3;
use orcestra_grounding::{ColliderTag, geometries_overlap};
use orcestra_plan::{Floor, PlacedRobot, RejectionReason};
use orcestra_robot_model::{CollisionGeometry, Geometry, LinkId, RobotDescription};

use crate::scene_model::SceneModel;

/// Which links to check against the scene and which pairs against each other. Nothing may
/// touch: the physics twin aborts on any contact of a moving link, so validation predicts
/// exactly that.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// Links checked against the scene (the moving ones).
    pub moving_links: Vec<LinkId>,
    /// Pairs of links checked against each other.
    pub self_pairs: Vec<(LinkId, LinkId)>,
}

/// Links that move when any of the movable joints in `joints` moves: the subtree below the
/// first movable joint of the robot.
pub fn links_below_first_movable(description: &RobotDescription) -> Vec<LinkId> {
    (0..description.links.len())
        .filter(|&l| {
            let mut link = l;
            while let Some(j) = description.links[link].parent_joint {
                if description.joints[j].kind.is_movable() {
                    return true;
                }
                link = description.joints[j].parent_link;
            }
            false
        })
        .filter(|&l| description.collision_model().has_shapes(l))
        .collect()
}

/// The rigid body a link belongs to: the nearest ancestor (or itself) whose parent joint
/// is movable, or the root. Links of one body never collide with each other.
pub fn body_of(description: &RobotDescription, mut link: LinkId) -> LinkId {
    while let Some(j) = description.links[link].parent_joint {
        if description.joints[j].kind.is_movable() {
            return link;
        }
        link = description.joints[j].parent_link;
    }
    link
}

/// Pairs of links with collision geometry that may be checked against each other: on
/// different bodies, not adjacent (directly jointed bodies touch by design), not already
/// overlapping at `q_reference` (shapes that overlap at rest are modelling slack, like
/// MoveIt's "default" disabled pairs), and both modelled by primitives: a mesh link's convex
/// hull covers the hollows of a concave link, so two hulls of one arm overlap where the links
/// pass each other (the vendor UR3's upper arm and wrist 1). Against the scene the hulls
/// count (the twin collides the same hulls); the twin checks no self-collision at all.
pub fn self_collision_pairs(
    description: &RobotDescription,
    q_reference: &[f64],
    links: &[LinkId],
) -> Vec<(LinkId, LinkId)> {
    let poses = match description.link_poses(q_reference) {
        Ok(p) => p,
        Err(_) => return Vec::new(),
    };
    let parent_body = |body: LinkId| {
        description.links[body]
            .parent_joint
            .map(|j| body_of(description, description.joints[j].parent_link))
    };
    let mut pairs = Vec::new();
    for (i, &a) in links.iter().enumerate() {
        for &b in &links[i + 1..] {
            let (ba, bb) = (body_of(description, a), body_of(description, b));
            if ba == bb || parent_body(ba) == Some(bb) || parent_body(bb) == Some(ba) {
                continue;
            }
            if has_hull(description, a) || has_hull(description, b) {
                continue;
            }
            if links_overlap(description, a, &poses[a], b, &poses[b]) {
                continue;
            }
            pairs.push((a, b));
        }
    }
    pairs
}

fn has_hull(description: &RobotDescription, link: LinkId) -> bool {
    description
        .collision_model()
        .link_shapes(link)
        .iter()
        .any(|s| matches!(s.geometry, CollisionGeometry::ConvexHull(_)))
}

fn links_overlap(
    description: &RobotDescription,
    a: LinkId,
    world_from_a: &Isometry3<f64>,
    b: LinkId,
    world_from_b: &Isometry3<f64>,
) -> bool {
    let collision = description.collision_model();
    collision.link_shapes(a).iter().any(|sa| {
        collision.link_shapes(b).iter().any(|sb| {
            geometries_overlap(
                &sa.geometry,
                &(world_from_a * sa.link_from_shape),
                &sb.geometry,
                &(world_from_b * sb.link_from_shape),
            )
        })
    })
}

/// Largest absolute difference between two joint vectors (rad, or m for prismatic joints).
pub fn largest_joint_step(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Text for a collider in reasons: `table_a`, `orange cube`, `robot kr600/link_2`.
pub fn tag_text(tag: &ColliderTag) -> String {
    match tag {
        ColliderTag::Object { label } => label.clone(),
        ColliderTag::Surface { id } => id.clone(),
        ColliderTag::Robot { id, link } => format!("robot {id}/{link}"),
    }
}

/// Checks one configuration's world link poses; the first collision found as a reason.
pub fn check_configuration(
    model: &SceneModel,
    robot: &PlacedRobot,
    description: &RobotDescription,
    world_from_links: &[Isometry3<f64>],
    spec: &SweepSpec,
    sample: usize,
) -> Option<RejectionReason> {
    check_configuration_within(
        model,
        robot,
        description,
        world_from_links,
        spec,
        sample,
        0.0,
    )
}

/// [`check_configuration`] with a clearance: a moving link closer than `clearance` (m) to
/// the scene counts as a collision (planners keep this distance where they can; own-link
/// pairs are checked for overlap only).
pub fn check_configuration_within(
    model: &SceneModel,
    robot: &PlacedRobot,
    description: &RobotDescription,
    world_from_links: &[Isometry3<f64>],
    spec: &SweepSpec,
    sample: usize,
    clearance: f64,
) -> Option<RejectionReason> {
    let collision = description.collision_model();
    for &link in &spec.moving_links {
        for shape in collision.link_shapes(link) {
            let world_from_shape = world_from_links[link] * shape.link_from_shape;
            let hit = model.colliders().first_within(
                &shape.geometry,
                &world_from_shape,
                clearance,
                |tag| matches!(tag, ColliderTag::Robot { id, .. } if id == &robot.id),
            );
            if let Some(tag) = hit {
                return Some(RejectionReason::Collision {
                    sample,
                    link: description.links[link].name.clone(),
                    with: tag_text(&tag),
                });
            }
        }
    }
    for &(a, b) in &spec.self_pairs {
        if links_overlap(
            description,
            a,
            &world_from_links[a],
            b,
            &world_from_links[b],
        ) {
            return Some(RejectionReason::Collision {
                sample,
                link: description.links[a].name.clone(),
                with: format!("own link {}", description.links[b].name),
            });
        }
    }
    None
}

/// Calls `check(sample, q)` on the samples a sweep must look at: the first, the last, and
/// every one where the joints moved by `joint_step` since the last checked — or, when
/// `arc` gives each sample's path length, where the path moved on by its spacing.
pub fn for_each_due_sample<E>(
    points: &[orcestra_plan::JointTrajectoryPoint],
    arc: Option<(&[f64], f64)>,
    joint_step: f64,
    mut check: impl FnMut(usize, &[f64]) -> Result<(), E>,
) -> Result<(), E> {
    let mut last_q: Option<&[f64]> = None;
    let mut last_s = f64::NEG_INFINITY;
    for (sample, point) in points.iter().enumerate() {
        let q = point.positions.as_slice();
        let joints_moved = last_q.is_none_or(|l| largest_joint_step(l, q) >= joint_step);
        let (s, path_moved) = match arc {
            Some((lengths, spacing)) => {
                let s = lengths.get(sample).copied().unwrap_or(0.0);
                (s, s - last_s >= spacing)
            }
            None => (0.0, false),
        };
        if !joints_moved && !path_moved && sample + 1 != points.len() {
            continue;
        }
        last_q = Some(q);
        last_s = s;
        check(sample, q)?;
    }
    Ok(())
}

/// `first` then `second` (which starts where `first` ends), one time line.
pub fn concatenate(
    mut first: orcestra_plan::JointTrajectory,
    second: orcestra_plan::JointTrajectory,
) -> orcestra_plan::JointTrajectory {
    let offset = first.duration();
    let skip = usize::from(!first.points.is_empty());
    first
        .points
        .extend(second.points.into_iter().skip(skip).map(|p| {
            orcestra_plan::JointTrajectoryPoint {
                time_from_start: p.time_from_start + offset,
                ..p
            }
        }));
    first
}

/// The first of `links` whose collision shapes come within [`super::arm::FLOOR_CLEARANCE_M`] of the
/// floor (or below it) over the floor's area, at world link poses `world_from_links`. The
/// floor is the twin's slab: a link past its edge falls free, and meets nothing.
pub fn floor_contact(
    description: &RobotDescription,
    world_from_links: &[nalgebra::Isometry3<f64>],
    links: &[LinkId],
    floor: &Floor,
) -> Option<LinkId> {
    links.iter().copied().find(|&link| {
        description.links[link].collisions.iter().any(|shape| {
            let world_from_shape = world_from_links[link] * shape.link_from_shape;
            let centre = world_from_shape.translation.vector;
            lowest_point_z(&shape.geometry, &world_from_shape)
                .is_some_and(|z| z < floor.height + super::arm::FLOOR_CLEARANCE_M)
                && floor.contains_xy(centre.x, centre.y)
        })
    })
}

/// Exact lowest world z of a primitive shape (its support point along −z); `None` for
/// meshes, which the collision model's hulls answer.
pub fn lowest_point_z(
    geometry: &Geometry,
    world_from_shape: &nalgebra::Isometry3<f64>,
) -> Option<f64> {
    let axes = world_from_shape.rotation.to_rotation_matrix();
    let m = axes.matrix();
    // z components of the shape's own x, y, z axes in the world.
    let (ax, ay, az) = (m[(2, 0)], m[(2, 1)], m[(2, 2)]);
    let centre_z = world_from_shape.translation.z;
    let drop = match geometry {
        Geometry::Box { half_extents } => {
            ax.abs() * half_extents.x + ay.abs() * half_extents.y + az.abs() * half_extents.z
        }
        Geometry::Sphere { radius } => *radius,
        // Axis along the shape's z: the rim's lowest point and the axis's end.
        Geometry::Cylinder { radius, length } => {
            az.abs() * length / 2.0 + radius * (1.0 - az * az).max(0.0).sqrt()
        }
        Geometry::Capsule { radius, length } => az.abs() * length / 2.0 + radius,
        Geometry::Mesh { .. } => return None,
    };
    Some(centre_z - drop)
}
