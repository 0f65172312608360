//! The desktop's UI: the operator's panels from [`orcestra_panels::desktop`] (shared with
//! the headset), text labels over the 3-D view, and what is the window's own: the click
//! tool and the teach depth the mouse wheel sets.

use orcestra_operator::{OperatorStep, OperatorView};
use orcestra_panels::PanelState;
use orcestra_render::{DrawList, ViewCamera};

/// What a click in the 3-D view does (the desktop's input mapping).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ClickTool {
    /// Orbit / pan / zoom only.
    #[default]
    Navigate,
    /// The placement ghost follows the mouse; a click places.
    Place,
    /// Clicks teach waypoints (arms: on the mouse ray at the teach depth; a base: on the
    /// floor).
    Teach,
}

/// UI inputs that are the desktop's own, not the operator's.
#[derive(Debug)]
pub struct UiScratch {
    /// Episode path, jog steps, the command box.
    pub panels: PanelState,
    /// The click tool.
    pub tool: ClickTool,
    /// Depth of a taught waypoint along the mouse ray, m (mouse wheel in teach mode).
    pub teach_depth: f64,
}

impl Default for UiScratch {
    fn default() -> Self {
        UiScratch {
            panels: PanelState::default(),
            tool: ClickTool::Navigate,
            teach_depth: 1.2,
        }
    }
}

/// Draws the whole UI for one frame; returns the operator steps clicked.
pub fn draw(
    ui: &mut egui::Ui,
    view: &OperatorView,
    scratch: &mut UiScratch,
    draw: &DrawList,
    camera: &ViewCamera,
    size: (u32, u32),
    ppp: f32,
) -> Vec<OperatorStep> {
    orcestra_panels::desktop::view_labels(ui, draw, camera, size, ppp);
    let (panels, tool, depth) = (
        &mut scratch.panels,
        &mut scratch.tool,
        &mut scratch.teach_depth,
    );
    orcestra_panels::desktop::draw(ui, view, panels, |ui| click_tool(ui, view, tool, depth))
}

fn click_tool(ui: &mut egui::Ui, view: &OperatorView, tool: &mut ClickTool, depth: &mut f64) {
    ui.strong("Click tool");
    ui.horizontal(|ui| {
        ui.radio_value(tool, ClickTool::Navigate, "Navigate");
        ui.radio_value(tool, ClickTool::Teach, "Teach");
        if view.placement.is_some() {
            ui.radio_value(tool, ClickTool::Place, "Place");
        }
    });
    if *tool == ClickTool::Teach {
        ui.add(egui::Slider::new(depth, 0.2..=8.0).text("depth m"));
    }
}
