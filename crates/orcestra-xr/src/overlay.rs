//! What the headset draws on top of the operator's view: the controller ray with its hit
//! point, the teach marker; MR drops the background so the room shows through.

use nalgebra::{Isometry3, Point3, Vector3};
use orcestra_operator::{OperatorView, picking};
use orcestra_render::{
    DrawList, LinearRgba, Overlays, PathKind, Polyline, SceneDrawer, WaypointMarker, WaypointState,
};

use crate::interaction::{Interaction, XrTool};

/// Ray length when it hits nothing, m.
pub const RAY_LENGTH_M: f64 = 3.0;
/// Ray colour (linear) and tube radius, m.
pub const RAY_STYLE: (LinearRgba, f64) = ([0.9, 0.9, 1.0, 0.8], 0.002);

/// The draw list of one headset frame: the operator's scene and overlays, plus the ray
/// (ending at its hit on a support, a panel is drawn by the panels) and the teach marker.
pub fn draw_list(
    drawer: &mut SceneDrawer,
    view: &OperatorView,
    interaction: &Interaction,
    world_from_aim: Option<Isometry3<f64>>,
    transparent: bool,
) -> DrawList {
    let mut overlays: Overlays = view.overlays.clone();
    if let Some(aim) = world_from_aim {
        let origin = aim * Point3::origin();
        let dir = nalgebra::Unit::new_normalize(aim * -Vector3::z());
        let hit = picking::support_hit(&view.scene, &origin, &dir)
            .filter(|h| h.distance < RAY_LENGTH_M * 3.0);
        let end = match (&hit, interaction.tool) {
            (_, XrTool::Teach) => interaction.teach_marker(&(origin, dir)),
            (Some(h), _) => h.point,
            (None, _) => origin + dir.into_inner() * RAY_LENGTH_M,
        };
        overlays.polylines.push(Polyline {
            points: vec![origin, end],
            kind: PathKind::Custom {
                color: RAY_STYLE.0,
                radius: RAY_STYLE.1,
            },
        });
        if interaction.tool == XrTool::Teach || hit.is_some() {
            overlays.waypoints.push(WaypointMarker {
                world: end,
                state: WaypointState::Selected,
                label: None,
            });
        }
    }
    drawer.options.floor = !transparent;
    let mut draw = match drawer.draw_list(&view.scene, &view.robot_states, &overlays) {
        Ok(d) => d,
        Err(e) => {
            tracing::warn!("drawing the scene: {e}");
            DrawList::default()
        }
    };
    // Image-space boxes belong to the 2-D view the command was sent with, not to an eye.
    draw.overlay_boxes.clear();
    if transparent {
        draw.background = [0.0, 0.0, 0.0, 0.0];
    }
    draw
}
