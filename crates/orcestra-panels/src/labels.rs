//! Text labels of a draw list (waypoint numbers, rejection reasons, object names) painted
//! where they project through a camera.

use orcestra_render::{DrawList, LabelKind, ViewCamera, draw::linear_to_srgb};

fn color32(c: [f32; 4]) -> egui::Color32 {
    let f = |v: f32| (linear_to_srgb(v) * 255.0).round() as u8;
    egui::Color32::from_rgb(f(c[0]), f(c[1]), f(c[2]))
}

/// Paints the labels of `draw` seen by `camera` in a `size`-pixel view (`ppp` pixels per
/// point); labels behind the camera are left out.
pub fn paint(
    painter: &egui::Painter,
    draw: &DrawList,
    camera: &ViewCamera,
    size: (u32, u32),
    ppp: f32,
) {
    for l in &draw.labels {
        let p = nalgebra::Point3::from(l.world);
        let Some(([x, y], _)) = camera.project(&p, size) else {
            continue;
        };
        let pos = egui::pos2(x as f32 / ppp, y as f32 / ppp);
        let (font, color) = match l.kind {
            LabelKind::Rejection => (
                egui::FontId::proportional(14.0),
                egui::Color32::from_rgb(230, 20, 20),
            ),
            LabelKind::Waypoint | LabelKind::Grounding | LabelKind::Placement => {
                (egui::FontId::proportional(13.0), color32(l.color))
            }
            _ => (
                egui::FontId::proportional(11.0),
                egui::Color32::from_gray(25),
            ),
        };
        painter.text(pos, egui::Align2::CENTER_BOTTOM, &l.text, font, color);
    }
}
