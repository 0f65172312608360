//! `feasible_e` for the mobile base: route points on the usable floor and outside obstacles,
//! the go-to-goal controller's predicted path, and the base's footprint (its URDF collision
//! shapes) swept along that path against the scene.

use nalgebra::{Isometry3, Point3, Vector3};
use orcestra_kinematics::mobile::{SkidSteer, base_route, preview_route};
use orcestra_plan::{BaseRoute, Floor, PlacedRobot, RejectionReason, planar_pose, yaw_of};
use orcestra_robot_model::Geometry;

use super::sweep::tag_text;
use crate::preview::Preview;
use crate::scene_model::SceneModel;

/// Time step of the route preview, s.
pub const PREVIEW_DT_S: f64 = 0.05;
/// Height above the floor at which route points are tested for obstacles, m.
pub const OBSTACLE_PROBE_HEIGHT_M: f64 = 0.1;
/// Spacing of the footprint checks along the predicted path, m.
pub const SWEEP_SPACING_M: f64 = 0.05;

/// Clearance the base's collision shapes keep from obstacles along the predicted path, m:
/// the twin's skid-steer base on wheel contact swings a few centimetres wide of the ideal
/// unicycle path the preview predicts (measured by the agreement test), and it aborts on
/// contact.
pub const ROUTE_CLEARANCE_M: f64 = 0.05;

/// A primitive grown by `margin` on every side (meshes as they are).
fn grown(geometry: &Geometry, margin: f64) -> Geometry {
    match geometry {
        Geometry::Box { half_extents } => Geometry::Box {
            half_extents: half_extents.add_scalar(margin),
        },
        Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: radius + margin,
            length: length + 2.0 * margin,
        },
        Geometry::Sphere { radius } => Geometry::Sphere {
            radius: radius + margin,
        },
        Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: radius + margin,
            length: *length,
        },
        other => other.clone(),
    }
}

/// Route points closer than this to the point before them (or to the start) repeat it, m.
pub const REPEATED_POINT_M: f64 = 1e-3;

/// Whether a collision shape's horizontal extent (the corners of its bounding box; a mesh
/// by its frame's origin) lies within the floor's area.
fn shape_over_floor(geometry: &Geometry, world_from_shape: &Isometry3<f64>, floor: &Floor) -> bool {
    let h = match geometry {
        Geometry::Box { half_extents } => *half_extents,
        Geometry::Sphere { radius } => Vector3::repeat(*radius),
        Geometry::Cylinder { radius, length } => Vector3::new(*radius, *radius, length / 2.0),
        Geometry::Capsule { radius, length } => {
            Vector3::new(*radius, *radius, length / 2.0 + radius)
        }
        _ => Vector3::zeros(),
    };
    [-1.0, 1.0].iter().all(|&sx| {
        [-1.0, 1.0].iter().all(|&sy| {
            [-1.0, 1.0].iter().all(|&sz| {
                let p = world_from_shape * Point3::new(sx * h.x, sy * h.y, sz * h.z);
                floor.contains_xy(p.x, p.y)
            })
        })
    })
}

/// The route a plan's points ask for, at `playback_rate`, and the plan index of each route
/// point. A point repeating the one before it (or the start) adds no segment: it is
/// dropped, not reported as a blocked route.
pub fn planned_route(
    robot: &PlacedRobot,
    world_points: &[[f64; 2]],
    playback_rate: f64,
) -> Result<(BaseRoute, Vec<usize>), Vec<RejectionReason>> {
    let start_xy = [
        robot.world_from_base.translation.x,
        robot.world_from_base.translation.y,
    ];
    let mut kept: Vec<usize> = Vec::with_capacity(world_points.len());
    let mut previous = start_xy;
    for (index, &p) in world_points.iter().enumerate() {
        if (p[0] - previous[0]).hypot(p[1] - previous[1]) > REPEATED_POINT_M {
            kept.push(index);
            previous = p;
        }
    }
    if kept.is_empty() {
        // Every point is where the base stands: the route is its last point.
        kept.push(world_points.len().saturating_sub(1));
    }
    let points: Vec<[f64; 2]> = kept
        .iter()
        .filter_map(|&i| world_points.get(i).copied())
        .collect();
    let mut route = base_route(&points, &SkidSteer::scout_v2()).map_err(|e| {
        vec![RejectionReason::RouteBlocked {
            segment: 0,
            obstacle: format!("invalid route: {e}"),
            at: points.first().copied().unwrap_or(start_xy),
        }]
    })?;
    route.max_linear_speed *= playback_rate;
    route.max_angular_speed *= playback_rate;
    Ok((route, kept))
}

/// Checks a route plan; the preview on success.
pub fn check(
    model: &SceneModel,
    robot: &PlacedRobot,
    world_points: &[[f64; 2]],
    playback_rate: f64,
) -> Result<Preview, Vec<RejectionReason>> {
    let scene = model.scene();
    let floor_z = scene.floor.height;
    let own = |tag: &orcestra_grounding::ColliderTag| matches!(tag, orcestra_grounding::ColliderTag::Robot { id, .. } if id == &robot.id);
    let mut reasons = Vec::new();
    for (index, &[x, y]) in world_points.iter().enumerate() {
        if !scene.floor.contains_xy(x, y) {
            reasons.push(RejectionReason::OffFloor { index });
        }
        let probe = Point3::new(x, y, floor_z + OBSTACLE_PROBE_HEIGHT_M);
        if let Some((tag, _)) = model.colliders().deepest_containing(&probe, own) {
            reasons.push(RejectionReason::InsideObstacle {
                index,
                obstacle: tag_text(&tag),
            });
        }
    }
    if !reasons.is_empty() {
        return Err(reasons);
    }
    let (route, kept) = planned_route(robot, world_points, playback_rate)?;
    let plan_index = |i: usize| kept.get(i).copied().unwrap_or(world_points.len() - 1);
    let world_points = route.world_points.clone();
    let world_points = world_points.as_slice();
    let start = robot.world_from_base.translation.vector;
    let start = (start.x, start.y, yaw_of(&robot.world_from_base));
    let preview = preview_route(start, &route, PREVIEW_DT_S).map_err(|e| {
        vec![RejectionReason::RouteBlocked {
            segment: 0,
            obstacle: format!("route cannot be previewed: {e}"),
            at: [start.0, start.1],
        }]
    })?;
    if !preview.reached {
        let last = world_points.len() - 1;
        let end = preview
            .samples
            .last()
            .map_or([start.0, start.1], |s| [s.x, s.y]);
        let goal = world_points[last];
        return Err(vec![RejectionReason::Unreachable {
            index: plan_index(last),
            distance: ((end[0] - goal[0]).powi(2) + (end[1] - goal[1]).powi(2)).sqrt(),
        }]);
    }

    // Footprint sweep: the base's collision shapes at each predicted pose.
    let description = model.description(&robot.id).ok_or_else(|| {
        vec![RejectionReason::NotPlaced {
            robot_id: robot.id.clone(),
        }]
    })?;
    let q = model.current_joints(robot);
    let q = if q.len() == description.dof() {
        q
    } else {
        vec![0.0; description.dof()]
    };
    // The twin drives on to half the route's tolerance from the goal, past where the ideal
    // preview stops: the goal itself, at the last heading, is swept too.
    let mut samples = preview.samples.clone();
    if let (Some(end), Some(&[gx, gy])) = (samples.last().copied(), world_points.last()) {
        samples.push(orcestra_kinematics::mobile::BasePreviewSample {
            x: gx,
            y: gy,
            ..end
        });
    }
    let mut last = None::<[f64; 2]>;
    let mut segment = 0usize;
    for (sample_index, s) in samples.iter().enumerate() {
        // The segment being driven: advance when the next route point is passed.
        while segment < world_points.len() {
            let [gx, gy] = world_points[segment];
            if ((s.x - gx).powi(2) + (s.y - gy).powi(2)).sqrt() <= route.goal_tolerance {
                segment += 1;
            } else {
                break;
            }
        }
        let moved = last.is_none_or(|[lx, ly]| {
            ((s.x - lx).powi(2) + (s.y - ly).powi(2)).sqrt() >= SWEEP_SPACING_M
        });
        if !moved && sample_index + 1 != samples.len() {
            continue;
        }
        last = Some([s.x, s.y]);
        let blocked = |obstacle: String| {
            vec![RejectionReason::RouteBlocked {
                segment: plan_index(segment.min(world_points.len() - 1)),
                obstacle,
                at: [s.x, s.y],
            }]
        };
        // The predicted path, not only the route points, must stay on the floor: a turning
        // arc near the edge can swing past it.
        if !scene.floor.contains_xy(s.x, s.y) {
            return Err(blocked("the floor's edge".into()));
        }
        let moved_robot = PlacedRobot {
            world_from_base: planar_pose(s.x, s.y, robot.world_from_base.translation.z, s.yaw),
            ..robot.clone()
        };
        let poses = model
            .world_link_poses(
                &moved_robot,
                &description.links[description.root_link].name,
                &q,
            )
            .map_err(|e| blocked(e.to_string()))?;
        for (link, world_from_link) in description.links.iter().zip(&poses) {
            for shape in &link.collisions {
                let world_from_shape = world_from_link * shape.link_from_shape;
                // The whole footprint, not only the centre, stays over the floor.
                if !shape_over_floor(&shape.geometry, &world_from_shape, &scene.floor) {
                    return Err(blocked(format!("the floor's edge (link {})", link.name)));
                }
                let grown = grown(&shape.geometry, ROUTE_CLEARANCE_M);
                if let Some(tag) = model
                    .colliders()
                    .first_overlap(&grown, &world_from_shape, own)
                {
                    return Err(blocked(tag_text(&tag)));
                }
            }
        }
    }
    Ok(Preview::Base {
        robot_id: robot.id.clone(),
        duration_s: preview.samples.last().map_or(0.0, |s| s.t),
        predicted_path: preview.samples.iter().map(|s| [s.x, s.y, s.yaw]).collect(),
        route,
    })
}
