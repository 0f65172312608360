//! The egui panels: catalogue and placement, robot control, teaching and the plan, the
//! language command box, the status panel; text labels over the 3-D view. The panels read
//! the operator's [`OperatorView`] and return the steps the operator clicked.

use orcestra_operator::{Level, OperatorStep, OperatorView, PlanStatus};
use orcestra_plan::{Embodiment, RobotModel};
use orcestra_render::{DrawList, LabelKind, ViewCamera, draw::linear_to_srgb};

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
    /// Episode file path typed by the operator.
    pub episode_path: String,
    /// TCP jog step, m.
    pub jog_step: f64,
    /// TCP jog rotation step, rad.
    pub jog_rot_step: f64,
    /// The command box.
    pub command_text: String,
    /// The click tool.
    pub tool: ClickTool,
    /// Depth of a taught waypoint along the mouse ray, m (mouse wheel in teach mode).
    pub teach_depth: f64,
}

impl Default for UiScratch {
    fn default() -> Self {
        UiScratch {
            episode_path: "episode.json".into(),
            jog_step: 0.02,
            jog_rot_step: 0.1,
            command_text: String::new(),
            tool: ClickTool::Navigate,
            teach_depth: 1.2,
        }
    }
}

fn color32(c: [f32; 4]) -> egui::Color32 {
    let f = |v: f32| (linear_to_srgb(v) * 255.0).round() as u8;
    egui::Color32::from_rgb(f(c[0]), f(c[1]), f(c[2]))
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
    let mut steps = Vec::new();
    labels(ui, draw, camera, size, ppp);
    egui::Panel::left("catalogue")
        .default_size(230.0)
        .show(ui, |ui| left_panel(ui, view, scratch, &mut steps));
    egui::Panel::right("control")
        .default_size(290.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| right_panel(ui, view, scratch, &mut steps));
        });
    egui::Panel::bottom("status")
        .default_size(150.0)
        .show(ui, |ui| status_panel(ui, view, scratch, &mut steps));
    steps
}

fn labels(ui: &mut egui::Ui, draw: &DrawList, camera: &ViewCamera, size: (u32, u32), ppp: f32) {
    let painter = ui.ctx().layer_painter(egui::LayerId::background());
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

fn left_panel(
    ui: &mut egui::Ui,
    view: &OperatorView,
    scratch: &mut UiScratch,
    steps: &mut Vec<OperatorStep>,
) {
    ui.heading("orcestra");
    ui.label("Drag: orbit · right/shift-drag: pan · wheel: zoom (teach: depth, ctrl: zoom)");
    ui.separator();
    ui.strong("Catalogue");
    for model in RobotModel::BUILTIN {
        if ui
            .button(format!("Place {}", model.display_name()))
            .clicked()
        {
            steps.push(OperatorStep::StartPlacement {
                model: model.key().to_owned(),
            });
        }
    }
    if let Some(p) = &view.placement {
        ui.separator();
        ui.strong(if p.moving.is_some() {
            "Move robot"
        } else {
            "New robot"
        });
        let (mut x, mut y, mut yaw) = (p.position[0], p.position[1], p.yaw.to_degrees());
        let mut changed = false;
        ui.horizontal(|ui| {
            changed |= ui
                .add(egui::DragValue::new(&mut x).speed(0.01).prefix("x "))
                .changed();
            changed |= ui
                .add(egui::DragValue::new(&mut y).speed(0.01).prefix("y "))
                .changed();
        });
        changed |= ui
            .add(egui::Slider::new(&mut yaw, -180.0..=180.0).text("yaw °"))
            .changed();
        if changed {
            steps.push(OperatorStep::AimPlacement {
                x,
                y,
                yaw: yaw.to_radians(),
            });
        }
        match &p.problem {
            Some(problem) => {
                ui.colored_label(egui::Color32::RED, problem.to_string());
            }
            None => {
                ui.label(format!(
                    "on {} at z {:.2}",
                    p.surface.as_deref().unwrap_or("the floor"),
                    p.position[2]
                ));
            }
        }
        ui.horizontal(|ui| {
            if ui.button("Confirm placement").clicked() {
                steps.push(OperatorStep::ConfirmPlacement);
            }
            if ui.button("Cancel").clicked() {
                steps.push(OperatorStep::CancelPlacement);
            }
        });
    }
    ui.separator();
    ui.strong("Robots");
    let selected = view.selected.as_ref().map(|s| s.robot.id.as_str());
    for r in &view.scene.robots {
        if ui
            .selectable_label(
                selected == Some(r.id.as_str()),
                format!("{} ({})", r.id, r.model.key()),
            )
            .clicked()
        {
            steps.push(OperatorStep::Select(r.id.clone()));
        }
    }
    ui.separator();
    ui.strong("Click tool");
    ui.horizontal(|ui| {
        ui.radio_value(&mut scratch.tool, ClickTool::Navigate, "Navigate");
        ui.radio_value(&mut scratch.tool, ClickTool::Teach, "Teach");
        if view.placement.is_some() {
            ui.radio_value(&mut scratch.tool, ClickTool::Place, "Place");
        }
    });
    if scratch.tool == ClickTool::Teach {
        ui.add(egui::Slider::new(&mut scratch.teach_depth, 0.2..=8.0).text("depth m"));
    }
}

fn right_panel(
    ui: &mut egui::Ui,
    view: &OperatorView,
    scratch: &mut UiScratch,
    steps: &mut Vec<OperatorStep>,
) {
    let Some(selected) = &view.selected else {
        ui.label("Select or place a robot.");
        return;
    };
    let robot = &selected.robot;
    ui.heading(format!("{} — {}", robot.id, robot.model.display_name()));
    let busy = view.executing;
    let embodiment = robot.model.embodiment();
    if ui.button("Move (reposition)").clicked() {
        steps.push(OperatorStep::StartMove(robot.id.clone()));
    }
    if embodiment == Embodiment::Manipulator {
        let mut shown = selected.reach_shown;
        if ui.checkbox(&mut shown, "Reach volume").changed() {
            steps.push(if shown {
                OperatorStep::ShowReach(robot.id.clone())
            } else {
                OperatorStep::HideReach(robot.id.clone())
            });
        }
    }
    if !selected.joints.is_empty() {
        egui::CollapsingHeader::new("Joint jog")
            .default_open(embodiment == Embodiment::Manipulator)
            .show(ui, |ui| joint_sliders(ui, selected, busy, steps));
    }
    if embodiment == Embodiment::Manipulator {
        egui::CollapsingHeader::new("TCP jog")
            .default_open(true)
            .show(ui, |ui| tcp_jog(ui, scratch, busy, steps));
    }
    ui.separator();
    waypoints(ui, view, embodiment, steps);
    ui.separator();
    ui.strong("Episodes");
    ui.text_edit_singleline(&mut scratch.episode_path);
    ui.horizontal(|ui| {
        let path = scratch.episode_path.clone();
        if ui.button("Save").clicked() {
            steps.push(OperatorStep::SaveEpisode(path.clone()));
        }
        if ui.button("Load").clicked() {
            steps.push(OperatorStep::LoadEpisode(path));
        }
        if ui.add_enabled(!busy, egui::Button::new("Replay")).clicked() {
            steps.push(OperatorStep::Replay);
        }
    });
}

fn joint_sliders(
    ui: &mut egui::Ui,
    selected: &orcestra_operator::SelectedRobot,
    busy: bool,
    steps: &mut Vec<OperatorStep>,
) {
    for (i, joint) in selected.joints.iter().enumerate() {
        let (lo, hi) = (joint.lower.max(-6.3), joint.upper.min(6.3));
        let mut v = selected.joint_positions.get(i).copied().unwrap_or(0.0);
        let resp = ui.add_enabled(
            !busy,
            egui::Slider::new(&mut v, lo..=hi).text(joint.name.as_str()),
        );
        if resp.drag_stopped() || (resp.changed() && !resp.dragged()) {
            steps.push(OperatorStep::SetJoint {
                robot: selected.robot.id.clone(),
                index: i,
                value: v,
            });
        }
    }
}

fn tcp_jog(ui: &mut egui::Ui, scratch: &mut UiScratch, busy: bool, steps: &mut Vec<OperatorStep>) {
    ui.add(egui::Slider::new(&mut scratch.jog_step, 0.005..=0.1).text("step m"));
    ui.add(egui::Slider::new(&mut scratch.jog_rot_step, 0.02..=0.5).text("step rad"));
    let (s, a) = (scratch.jog_step, scratch.jog_rot_step);
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        ui.horizontal(|ui| {
            let rot = ["roll", "pitch", "yaw"][axis];
            for (label, sign, turn) in [
                (format!("−{name}"), -1.0, false),
                (format!("+{name}"), 1.0, false),
                (format!("−{rot}"), -1.0, true),
                (format!("+{rot}"), 1.0, true),
            ] {
                if ui.add_enabled(!busy, egui::Button::new(label)).clicked() {
                    let (mut delta, mut rotation) = ([0.0; 3], [0.0; 3]);
                    if turn {
                        rotation[axis] = sign * a;
                    } else {
                        delta[axis] = sign * s;
                    }
                    steps.push(OperatorStep::JogTcp { delta, rotation });
                }
            }
        });
    }
}

fn waypoints(
    ui: &mut egui::Ui,
    view: &OperatorView,
    embodiment: Embodiment,
    steps: &mut Vec<OperatorStep>,
) {
    ui.strong(if embodiment == Embodiment::MobileBase {
        "Route (Teach tool: click the floor)"
    } else {
        "Waypoints (Teach tool: click)"
    });
    let busy = view.executing;
    let editable = matches!(
        view.plan,
        PlanStatus::Validated { .. } | PlanStatus::Rejected { .. }
    );
    let mut accepted = 0;
    for (n, w) in view.waypoints.iter().enumerate() {
        ui.horizontal(|ui| {
            match &w.refused {
                Some(reason) => {
                    ui.colored_label(
                        egui::Color32::RED,
                        format!(
                            "refused ({:.2}, {:.2}, {:.2}): {reason}",
                            w.world.x, w.world.y, w.world.z
                        ),
                    );
                }
                None => {
                    let mut p = [w.world.x, w.world.y, w.world.z];
                    ui.label(format!("{}", accepted + 1));
                    let mut changed = false;
                    for v in &mut p {
                        let r = ui.add_enabled(
                            editable,
                            egui::DragValue::new(v).speed(0.005).max_decimals(3),
                        );
                        // Applied when a drag ends or a typed value is committed.
                        changed |= r.drag_stopped() || (r.changed() && !r.dragged());
                    }
                    if changed {
                        steps.push(OperatorStep::EditWaypoint {
                            index: accepted,
                            position: p,
                        });
                    }
                    accepted += 1;
                }
            }
            if ui.add_enabled(!busy, egui::Button::new("✕")).clicked() {
                steps.push(OperatorStep::RemoveWaypoint(n));
            }
        });
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(!busy, egui::Button::new("Preview"))
            .clicked()
        {
            steps.push(OperatorStep::Preview);
        }
        let can_confirm = matches!(view.plan, PlanStatus::Validated { .. });
        if ui
            .add_enabled(can_confirm, egui::Button::new("Confirm"))
            .clicked()
        {
            steps.push(OperatorStep::Confirm);
        }
        if ui.add_enabled(!busy, egui::Button::new("Cancel")).clicked() {
            steps.push(OperatorStep::Cancel);
        }
        if ui.add_enabled(!busy, egui::Button::new("Clear")).clicked() {
            steps.push(OperatorStep::ClearWaypoints);
        }
    });
}

fn status_panel(
    ui: &mut egui::Ui,
    view: &OperatorView,
    scratch: &mut UiScratch,
    steps: &mut Vec<OperatorStep>,
) {
    ui.horizontal(|ui| {
        ui.label("Command:");
        let resp = ui.add(
            egui::TextEdit::singleline(&mut scratch.command_text)
                .desired_width(420.0)
                .hint_text("pick up the orange cube with the ur3"),
        );
        let enter = resp.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("Run").clicked() || enter) && !scratch.command_text.trim().is_empty() {
            steps.push(OperatorStep::Command(scratch.command_text.clone()));
        }
        ui.label(match &view.gateway_url {
            Some(u) => format!("(gateway {u})"),
            None => "(embedded interpreter)".into(),
        });
    });
    ui.horizontal(|ui| {
        ui.strong(format!("Plan: {}", view.plan.name()));
        if !view.groundings.is_empty() {
            let g: Vec<String> = view
                .groundings
                .iter()
                .map(|g| g.label.clone().unwrap_or_default())
                .collect();
            ui.label(format!("groundings: {}", g.join(", ")));
        }
    });
    for r in &view.reasons {
        ui.colored_label(egui::Color32::from_rgb(200, 30, 30), r.to_string());
    }
    egui::ScrollArea::vertical()
        .stick_to_bottom(true)
        .show(ui, |ui| {
            for (level, text) in &view.messages {
                let color = match level {
                    Level::Info => ui.visuals().text_color(),
                    Level::Warn => egui::Color32::from_rgb(200, 120, 0),
                    Level::Error => egui::Color32::RED,
                };
                ui.colored_label(color, text);
            }
        });
}
