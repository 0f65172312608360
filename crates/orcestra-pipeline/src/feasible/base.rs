//! `feasible_e` for the mobile base: route points on the usable floor and outside obstacles,
//! the go-to-goal controller's predicted path, and the base's footprint (its URDF collision
//! shapes) swept along that path against the scene.

use nalgebra::Point3;
use orcestra_kinematics::mobile::{SkidSteer, base_route, preview_route};
use orcestra_plan::{PlacedRobot, RejectionReason, planar_pose, yaw_of};

use super::sweep::tag_text;
use crate::preview::Preview;
use crate::scene_model::SceneModel;

/// Time step of the route preview, s.
pub const PREVIEW_DT_S: f64 = 0.05;
/// Height above the floor at which route points are tested for obstacles, m.
pub const OBSTACLE_PROBE_HEIGHT_M: f64 = 0.1;
/// Spacing of the footprint checks along the predicted path, m.
pub const SWEEP_SPACING_M: f64 = 0.05;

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
    let mut route = base_route(world_points, &SkidSteer::scout_v2()).map_err(|e| {
        vec![RejectionReason::RouteBlocked {
            segment: 0,
            obstacle: format!("invalid route: {e}"),
            at: world_points[0],
        }]
    })?;
    route.max_linear_speed *= playback_rate;
    route.max_angular_speed *= playback_rate;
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
            index: last,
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
    let mut last = None::<[f64; 2]>;
    let mut segment = 0usize;
    for (sample_index, s) in preview.samples.iter().enumerate() {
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
        if !moved && sample_index + 1 != preview.samples.len() {
            continue;
        }
        last = Some([s.x, s.y]);
        // The predicted path, not only the route points, must stay on the floor: a turning
        // arc near the edge can swing past it.
        if !scene.floor.contains_xy(s.x, s.y) {
            return Err(vec![RejectionReason::RouteBlocked {
                segment: segment.min(world_points.len() - 1),
                obstacle: "the floor's edge".into(),
                at: [s.x, s.y],
            }]);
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
            .map_err(|e| {
                vec![RejectionReason::RouteBlocked {
                    segment,
                    obstacle: e.to_string(),
                    at: [s.x, s.y],
                }]
            })?;
        for (link, world_from_link) in description.links.iter().zip(&poses) {
            for shape in &link.collisions {
                let world_from_shape = world_from_link * shape.link_from_shape;
                if let Some(tag) =
                    model
                        .colliders()
                        .first_overlap(&shape.geometry, &world_from_shape, own)
                {
                    return Err(vec![RejectionReason::RouteBlocked {
                        segment: segment.min(world_points.len() - 1),
                        obstacle: tag_text(&tag),
                        at: [s.x, s.y],
                    }]);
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
