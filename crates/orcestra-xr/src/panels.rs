//! World-space panels on the headset: the operator's egui panels (orcestra-panels) painted
//! into textures, shown as quads the renderer draws in both eyes, laid out around where the
//! operator stands; the controller ray's hit on a quad becomes that panel's pointer.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_operator::{OperatorStep, OperatorView};
use orcestra_panels::{
    HeadsetPanels, Mode, PanelInput, PanelKind, PanelPainter, PanelStatus, WidgetUv,
};
use orcestra_render::{DrawList, PanelId, PanelQuad, Renderer};

use crate::interaction::Ray;

/// Where each panel stands in the operator's start frame (stage, y up, −z forward): centre
/// (x right, y up, z back), m, and yaw towards the operator, rad.
fn stage_placement(kind: PanelKind) -> ([f64; 3], f64) {
    match kind {
        PanelKind::Main => ([-0.42, 1.2, -0.5], 0.6),
        PanelKind::Command => ([0.0, 0.98, -0.55], 0.0),
        PanelKind::Preview => ([0.42, 1.2, -0.5], -0.6),
        PanelKind::Mode => ([0.0, 1.42, -0.6], 0.0),
    }
}

/// The renderer's id of a panel's texture.
pub fn panel_id(kind: PanelKind) -> PanelId {
    PanelId(PanelKind::ALL.iter().position(|k| *k == kind).unwrap_or(0) as u32)
}

/// A ray's hit on a panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelHit {
    /// Which panel.
    pub kind: PanelKind,
    /// Texture coordinates, (0,0) top left.
    pub uv: [f64; 2],
    /// Distance along the ray, m.
    pub distance: f64,
}

/// What a panel showed when last painted.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Painted {
    kind: PanelKind,
    pointer_uv: Option<[f32; 2]>,
    pressed: bool,
    signature: u64,
    at_s: f64,
    passes: u32,
}

/// What the panels did this frame.
#[derive(Debug, Default)]
pub struct PanelFrame {
    /// Steps clicked.
    pub steps: Vec<OperatorStep>,
    /// A mode button clicked.
    pub mode_request: Option<Mode>,
    /// Push-to-talk held.
    pub push_to_talk: bool,
}

/// The panels, their painter and their quads.
pub struct XrPanels {
    panels: HeadsetPanels,
    painter: PanelPainter,
    quads: Vec<(PanelKind, PanelQuad)>,
    widgets: Vec<(PanelKind, Vec<WidgetUv>)>,
    start: std::time::Instant,
    /// Per panel: what it showed when last painted (the pointer, the view's signature), and
    /// when; a panel is laid out and painted again only when that changes, or twice a
    /// second (painting four panels every frame costs more than drawing the scene).
    painted: Vec<Painted>,
    /// Shown (the menu button toggles).
    pub visible: bool,
}

impl XrPanels {
    /// Panels for a world anchored at `world_from_stage`, their textures registered with the
    /// renderer.
    pub fn new(
        device: &wgpu::Device,
        renderer: &mut Renderer,
        world_from_stage: &Isometry3<f64>,
        episodes_dir: Option<&std::path::Path>,
    ) -> Self {
        let painter = PanelPainter::new(device);
        let mut panels = HeadsetPanels::new();
        if let Some(dir) = episodes_dir {
            panels.episode_slots = panels
                .episode_slots
                .iter()
                .map(|slot| dir.join(slot).to_string_lossy().into_owned())
                .collect();
            if let Some(first) = panels.episode_slots.first() {
                panels.state.episode_path = first.clone();
            }
        }
        for kind in PanelKind::ALL {
            if let Err(e) = renderer.set_panel_texture(panel_id(kind), painter.texture_view(kind)) {
                tracing::warn!(?kind, "panel texture: {e}");
            }
        }
        XrPanels {
            panels,
            painter,
            quads: layout(world_from_stage),
            widgets: Vec::new(),
            start: std::time::Instant::now(),
            painted: Vec::new(),
            visible: true,
        }
    }

    /// The quads (world).
    pub fn quads(&self) -> &[(PanelKind, PanelQuad)] {
        &self.quads
    }

    /// The nearest panel the ray hits.
    pub fn hit(&self, ray: &Ray) -> Option<PanelHit> {
        if !self.visible {
            return None;
        }
        self.quads
            .iter()
            .filter_map(|(kind, quad)| {
                quad.uv_of_ray(&ray.0, &ray.1)
                    .map(|(distance, uv)| PanelHit {
                        kind: *kind,
                        uv,
                        distance,
                    })
            })
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }

    /// Where a labelled widget of the last frame lies in the world (its centre), for
    /// pointing at it.
    pub fn widget_world(&self, kind: PanelKind, label: &str) -> Option<Point3<f64>> {
        let (_, widgets) = self.widgets.iter().find(|(k, _)| *k == kind)?;
        let w = widgets.iter().find(|w| w.label == label)?;
        let c = w.center();
        let (_, quad) = self.quads.iter().find(|(k, _)| *k == kind)?;
        Some(quad.world_at_uv([c[0] as f64, c[1] as f64]))
    }

    /// Runs every panel with this frame's pointer and paints it into its texture.
    pub fn run(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &OperatorView,
        hit: Option<PanelHit>,
        trigger_held: bool,
        status: &PanelStatus,
    ) -> PanelFrame {
        let mut frame = PanelFrame::default();
        let time_s = self.start.elapsed().as_secs_f64();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("orcestra panels"),
        });
        let signature = view_signature(view, status);
        for kind in PanelKind::ALL {
            let on = hit.filter(|h| h.kind == kind && self.visible);
            let input = PanelInput {
                pointer_uv: on.map(|h| [h.uv[0] as f32, h.uv[1] as f32]),
                pressed: on.is_some() && trigger_held,
                time_s,
            };
            let last = self.painted.iter().position(|p| p.kind == kind);
            let fresh = last.map(|i| self.painted[i]).is_some_and(|p| {
                // egui settles its layout over the first passes.
                p.passes >= 3
                    && p.pointer_uv == input.pointer_uv
                    && p.pressed == input.pressed
                    && p.signature == signature
                    && time_s - p.at_s < 0.5
            });
            if fresh {
                continue;
            }
            let entry = Painted {
                kind,
                pointer_uv: input.pointer_uv,
                pressed: input.pressed,
                signature,
                at_s: time_s,
                passes: last.map_or(0, |i| self.painted[i].passes).saturating_add(1),
            };
            match last {
                Some(i) => self.painted[i] = entry,
                None => self.painted.push(entry),
            }
            let out = self.panels.run(kind, view, input, status);
            frame.steps.extend(out.steps.iter().cloned());
            frame.mode_request = frame.mode_request.or(out.mode_request);
            frame.push_to_talk |= out.push_to_talk;
            self.widgets.retain(|(k, _)| *k != kind);
            self.widgets.push((kind, out.widgets.clone()));
            // Every output is painted (texture uploads such as the font atlas come once).
            self.painter.paint(device, queue, &mut encoder, out);
        }
        queue.submit([encoder.finish()]);
        frame
    }

    /// Adds the visible quads to a draw list.
    pub fn draw(&self, draw: &mut DrawList) {
        if self.visible {
            draw.panels.extend(self.quads.iter().map(|(_, quad)| *quad));
        }
    }
}

/// The quads for a world anchored at `world_from_stage`.
pub fn layout(world_from_stage: &Isometry3<f64>) -> Vec<(PanelKind, PanelQuad)> {
    PanelKind::ALL
        .into_iter()
        .map(|kind| {
            let ([x, y, z], yaw) = stage_placement(kind);
            // Panel plane = its local x-y, normal +z towards the operator (stage +z), y up.
            let stage_from_panel = Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), yaw),
            );
            let [w, h] = orcestra_panels::panel_size_m(kind);
            (
                kind,
                PanelQuad {
                    id: panel_id(kind),
                    world_from_panel: world_from_stage * stage_from_panel,
                    width_m: w as f64,
                    height_m: h as f64,
                },
            )
        })
        .collect()
}

/// A cheap fingerprint of what the panels show of the operator's state.
fn view_signature(view: &OperatorView, status: &PanelStatus) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    format!(
        "{:?}|{}|{:?}|{:?}|{}|{}|{:?}|{}|{}|{:?}|{:?}",
        view.plan,
        view.waypoints.len(),
        view.placement.as_ref().map(|p| (p.position, p.yaw)),
        view.selected
            .as_ref()
            .map(|s| (&s.robot.id, &s.joint_positions)),
        view.messages.len(),
        view.executing,
        view.pending_command,
        view.reasons.len(),
        view.executions_done,
        status.line,
        status.voice,
    )
    .hash(&mut h);
    h.finish()
}
