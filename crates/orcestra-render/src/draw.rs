//! The draw list: plain data the renderer draws, independent of device and camera.
//!
//! Colours in a draw list are **linear** RGBA with straight alpha; [`srgb`] converts the
//! sRGB colours of scene files and URDF materials.

use std::sync::Arc;

use nalgebra::Matrix4;

use crate::mesh::{CpuMesh, MeshId, Primitive};
use crate::panels::PanelQuad;

/// Linear RGBA, straight (not premultiplied) alpha, each 0..1.
pub type LinearRgba = [f32; 4];

/// An sRGB colour (0..1 per channel) with alpha, as linear RGBA.
pub fn srgb(rgb: [f32; 3], alpha: f32) -> LinearRgba {
    let f = |c: f32| {
        let c = c.clamp(0.0, 1.0);
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(rgb[0]), f(rgb[1]), f(rgb[2]), alpha.clamp(0.0, 1.0)]
}

/// A linear channel value as sRGB, 0..1.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Which mesh an item draws.
#[derive(Debug, Clone)]
pub enum MeshRef {
    /// A built-in unit primitive.
    Primitive(Primitive),
    /// A mesh loaded from a file (uploaded to the GPU on first use, keyed by its id).
    Mesh(Arc<CpuMesh>),
}

impl MeshRef {
    /// Sorting and batching key.
    pub(crate) fn key(&self) -> (u8, u64) {
        match self {
            MeshRef::Primitive(p) => (0, *p as u64),
            MeshRef::Mesh(m) => (1, m.id.0),
        }
    }

    /// The loaded mesh's id, if any.
    pub fn mesh_id(&self) -> Option<MeshId> {
        match self {
            MeshRef::Primitive(_) => None,
            MeshRef::Mesh(m) => Some(m.id),
        }
    }
}

/// One mesh instance.
#[derive(Debug, Clone)]
pub struct DrawItem {
    /// The mesh.
    pub mesh: MeshRef,
    /// World from mesh, scale included.
    pub world_from_mesh: Matrix4<f32>,
    /// Linear colour; alpha < 1 draws it translucent, sorted back to front.
    pub color: LinearRgba,
    /// How much the light shades it: 1 fully lit, 0 flat colour (markers stay readable).
    pub shading: f32,
}

impl DrawItem {
    /// Whether it goes to the translucent pass.
    pub fn is_translucent(&self) -> bool {
        self.color[3] < 0.999
    }
}

/// A rectangle outline in image space (the 2-D overlay: grounding boxes of the VLM).
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayBox {
    /// Top-left corner as fractions of the image, x right, y down, 0..1.
    pub min: [f32; 2],
    /// Bottom-right corner as fractions of the image.
    pub max: [f32; 2],
    /// Linear colour.
    pub color: LinearRgba,
    /// Outline thickness, pixels.
    pub thickness_px: f32,
}

/// What a text label belongs to (the renderer draws no text; UIs draw labels at the
/// projected position).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LabelKind {
    /// A labelled scene object.
    Object,
    /// A placed robot.
    Robot,
    /// A taught waypoint (its number).
    Waypoint,
    /// Why a waypoint was refused.
    Rejection,
    /// A grounding hit.
    Grounding,
    /// The placement ghost.
    Placement,
}

/// A text label anchored at a world point.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Anchor, world, m.
    pub world: [f64; 3],
    /// Text.
    pub text: String,
    /// What it labels.
    pub kind: LabelKind,
    /// Linear colour.
    pub color: LinearRgba,
}

/// Everything one frame shows, in the world frame (z up).
#[derive(Debug, Clone)]
pub struct DrawList {
    /// Mesh instances, opaque and translucent mixed (the renderer sorts).
    pub items: Vec<DrawItem>,
    /// Image-space rectangles drawn over the 3-D view (mono only: head-locked boxes make
    /// no sense per eye, so a stereo frame leaves them out).
    pub overlay_boxes: Vec<OverlayBox>,
    /// Textured world-space panels (mono and stereo; see [`crate::panels`]).
    pub panels: Vec<PanelQuad>,
    /// Text labels for a UI to draw.
    pub labels: Vec<Label>,
    /// Clear colour, linear.
    pub background: LinearRgba,
    /// What the builder worked around (unloadable meshes, ...), one line each.
    pub warnings: Vec<String>,
}

impl Default for DrawList {
    fn default() -> Self {
        DrawList {
            items: Vec::new(),
            overlay_boxes: Vec::new(),
            panels: Vec::new(),
            labels: Vec::new(),
            background: srgb(BACKGROUND_SRGB, 1.0),
            warnings: Vec::new(),
        }
    }
}

/// The clear colour of every draw list unless changed, sRGB.
pub const BACKGROUND_SRGB: [f32; 3] = [0.80, 0.86, 0.92];

impl DrawList {
    /// Number of translucent items.
    pub fn translucent_count(&self) -> usize {
        self.items.iter().filter(|i| i.is_translucent()).count()
    }

    /// Appends another list's items, boxes, panels, labels and warnings.
    pub fn extend(&mut self, other: DrawList) {
        self.items.extend(other.items);
        self.overlay_boxes.extend(other.overlay_boxes);
        self.panels.extend(other.panels);
        self.labels.extend(other.labels);
        self.warnings.extend(other.warnings);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip() {
        for v in [0.0f32, 0.02, 0.2, 0.5, 0.9, 1.0] {
            let lin = srgb([v, v, v], 1.0)[0];
            assert!((linear_to_srgb(lin) - v).abs() < 1e-5, "{v}");
        }
    }
}
