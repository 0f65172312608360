//! The desktop window's layout of the sections: catalogue and robots on the left, robot
//! control, waypoints and episodes on the right, command line and status at the bottom,
//! text labels over the 3-D view. The window's own controls (its click tool) go into the
//! left panel through a callback.

use orcestra_operator::{OperatorStep, OperatorView};
use orcestra_plan::Embodiment;
use orcestra_render::{DrawList, ViewCamera};

use crate::{Collect, PanelState, labels, sections};

/// Draws the desktop's panels for one frame, `left_extra` at the bottom of the left panel;
/// returns the operator steps clicked.
pub fn draw(
    ui: &mut egui::Ui,
    view: &OperatorView,
    state: &mut PanelState,
    left_extra: impl FnOnce(&mut egui::Ui),
) -> Vec<OperatorStep> {
    let mut out = Collect::default();
    egui::Panel::left("catalogue")
        .default_size(230.0)
        .show(ui, |ui| {
            ui.heading("orcestra");
            ui.label(
                "Drag: orbit · right/shift-drag: pan · wheel: zoom (teach: depth, ctrl: zoom)",
            );
            ui.separator();
            sections::catalogue(ui, &mut out);
            sections::placement_drag(ui, view, &mut out);
            ui.separator();
            sections::robots(ui, view, &mut out);
            ui.separator();
            left_extra(ui);
        });
    egui::Panel::right("control")
        .default_size(290.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| right_panel(ui, view, state, &mut out));
        });
    egui::Panel::bottom("status")
        .default_size(150.0)
        .show(ui, |ui| {
            sections::command_line(ui, view, state, &mut out);
            sections::plan_status(ui, view);
            sections::reasons(ui, view);
            egui::ScrollArea::vertical()
                .stick_to_bottom(true)
                .show(ui, |ui| sections::messages(ui, view, usize::MAX));
        });
    out.steps
}

/// Draws the draw list's text labels where they project in the 3-D view (`size` in pixels,
/// `ppp` pixels per point), behind the panels.
pub fn view_labels(
    ui: &mut egui::Ui,
    draw: &DrawList,
    camera: &ViewCamera,
    size: (u32, u32),
    ppp: f32,
) {
    labels::paint(
        &ui.ctx().layer_painter(egui::LayerId::background()),
        draw,
        camera,
        size,
        ppp,
    );
}

fn right_panel(ui: &mut egui::Ui, view: &OperatorView, state: &mut PanelState, out: &mut Collect) {
    let Some(selected) = &view.selected else {
        ui.label("Select or place a robot.");
        return;
    };
    sections::robot_control(ui, selected, view.executing, state, out);
    ui.separator();
    let title = if selected.robot.model.embodiment() == Embodiment::MobileBase {
        "Route (Teach tool: click the floor)"
    } else {
        "Waypoints (Teach tool: click)"
    };
    sections::waypoints(ui, view, title, out);
    ui.separator();
    ui.strong("Episodes");
    ui.text_edit_singleline(&mut state.episode_path);
    let path = state.episode_path.clone();
    ui.horizontal(|ui| sections::episode_buttons(ui, view, &path, out));
    ui.label("Export (validated where the robot stands):");
    sections::export_row(ui, view, state, out);
}
