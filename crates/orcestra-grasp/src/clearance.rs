//! Room for the tool: the plan-view footprints and heights of the tool's collision solids at
//! a TCP pose (jaws at an opening), swept straight up along the approach, against the
//! objects standing around the grasp or the placement.

use nalgebra::{Isometry3, Vector2, Vector3};
use orcestra_plan::{LabelledObject, Scene};
use orcestra_robot_model::{CollisionGeometry, LoadedTool};

use crate::footprint::{Footprint, is_upright, object_footprint, object_vertical_range};

/// One tool solid in plan view: its footprint and vertical range `[bottom, top]`, world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolSolid {
    /// Footprint in world xy (exact for an upright box, else the bounding rectangle).
    pub footprint: Footprint,
    /// Vertical range, world z, m.
    pub z_range: [f64; 2],
}

/// The tool's solids with its TCP at `world_from_tcp` and the jaws `opening_m` apart (a
/// vacuum plate has no jaws), each swept `sweep_up_m` straight up (the approach or retreat
/// of a top-down grasp).
pub fn tool_solids(
    tool: &LoadedTool,
    world_from_tcp: &Isometry3<f64>,
    opening_m: f64,
    sweep_up_m: f64,
) -> Vec<ToolSolid> {
    let world_from_flange = world_from_tcp * tool.flange_from_tcp.inverse();
    let q = tool.joints_at_opening(opening_m);
    let Ok(poses) = tool.world_link_poses(&world_from_flange, &q) else {
        return Vec::new();
    };
    let mut solids = Vec::new();
    for (link, world_from_link) in poses.iter().enumerate() {
        for shape in tool.collision.link_shapes(link) {
            let world_from_shape = world_from_link * shape.link_from_shape;
            let points = shape.geometry.outline_points(&world_from_shape);
            let (lo, hi) = points.iter().fold(
                (
                    Vector3::repeat(f64::INFINITY),
                    Vector3::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
            );
            if !lo.iter().chain(hi.iter()).all(|v| v.is_finite()) {
                continue;
            }
            let footprint = match &shape.geometry {
                CollisionGeometry::Box { half_extents } if is_upright(&world_from_shape) => {
                    let t = world_from_shape.translation.vector;
                    Footprint::Rect {
                        centre: Vector2::new(t.x, t.y),
                        half_extents: Vector2::new(half_extents.x, half_extents.y),
                        yaw: orcestra_plan::yaw_of(&world_from_shape),
                    }
                }
                _ => Footprint::Rect {
                    centre: Vector2::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y)),
                    half_extents: Vector2::new(0.5 * (hi.x - lo.x), 0.5 * (hi.y - lo.y)),
                    yaw: 0.0,
                },
            };
            solids.push(ToolSolid {
                footprint,
                z_range: [lo.z, hi.z + sweep_up_m.max(0.0)],
            });
        }
    }
    solids
}

/// The first object (scene order) other than those in `skip` that one of `solids` would
/// hit: vertical ranges overlapping and footprints intersecting.
pub fn first_hit<'a>(
    scene: &'a Scene,
    solids: &[ToolSolid],
    skip: &[&str],
) -> Option<&'a LabelledObject> {
    scene
        .objects
        .iter()
        .filter(|o| !skip.contains(&o.label.as_str()))
        .find(|o| {
            let [bottom, top] = object_vertical_range(o);
            let footprint = object_footprint(o);
            solids.iter().any(|s| {
                s.z_range[0] < top
                    && s.z_range[1] > bottom
                    && footprint.distance_to(&s.footprint) <= 0.0
            })
        })
}
