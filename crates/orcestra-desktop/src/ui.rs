//! The egui panels: catalogue and placement, robot control, teaching and the plan, the
//! language command box, the status panel; text labels over the 3-D view.

use orcestra_plan::{Embodiment, RobotModel};
use orcestra_render::{DrawList, LabelKind, ViewCamera, draw::linear_to_srgb};

use orcestra_operator::{AppState, Level, PlanStage, Tool};

/// Per-frame UI inputs that are not part of the state.
#[derive(Debug, Default)]
pub struct UiScratch {
    /// Episode file path typed by the operator.
    pub episode_path: String,
    /// TCP jog step, m.
    pub jog_step: f64,
    /// TCP jog rotation step, rad.
    pub jog_rot_step: f64,
}

fn report(state: &mut AppState, r: Result<(), String>) {
    if let Err(e) = r {
        state.say(Level::Warn, e);
    }
}

fn color32(c: [f32; 4]) -> egui::Color32 {
    let f = |v: f32| (linear_to_srgb(v) * 255.0).round() as u8;
    egui::Color32::from_rgb(f(c[0]), f(c[1]), f(c[2]))
}

/// Draws the whole UI for one frame.
pub fn draw(
    ui: &mut egui::Ui,
    state: &mut AppState,
    scratch: &mut UiScratch,
    draw: &DrawList,
    camera: &ViewCamera,
    size: (u32, u32),
    ppp: f32,
) {
    labels(ui, draw, camera, size, ppp);
    egui::Panel::left("catalogue")
        .default_size(230.0)
        .show(ui, |ui| left_panel(ui, state));
    egui::Panel::right("control")
        .default_size(290.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| right_panel(ui, state, scratch));
        });
    egui::Panel::bottom("status")
        .default_size(150.0)
        .show(ui, |ui| status_panel(ui, state));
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

fn left_panel(ui: &mut egui::Ui, state: &mut AppState) {
    ui.heading("orcestra");
    ui.label("Drag: orbit · right/shift-drag: pan · wheel: zoom (teach: depth, ctrl: zoom)");
    ui.separator();
    ui.strong("Catalogue");
    for model in RobotModel::BUILTIN {
        if ui
            .button(format!("Place {}", model.display_name()))
            .clicked()
        {
            state.begin_placement(model);
        }
    }
    if let Some(p) = state.placement.clone() {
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
            state.update_placement(x, y, yaw.to_radians());
        }
        match &p.problem {
            Some(problem) => {
                ui.colored_label(egui::Color32::RED, problem);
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
                let r = state.confirm_placement().map(|_| ());
                report(state, r);
            }
            if ui.button("Cancel").clicked() {
                state.cancel_placement();
            }
        });
    }
    ui.separator();
    ui.strong("Robots");
    let ids: Vec<(String, String)> = state
        .scene
        .robots
        .iter()
        .map(|r| (r.id.clone(), r.model.key().to_owned()))
        .collect();
    for (id, key) in ids {
        let selected = state.selected.as_deref() == Some(id.as_str());
        if ui
            .selectable_label(selected, format!("{id} ({key})"))
            .clicked()
        {
            let r = state.select(&id);
            report(state, r);
        }
    }
    ui.separator();
    ui.strong("Click tool");
    ui.horizontal(|ui| {
        ui.radio_value(&mut state.tool, Tool::Navigate, "Navigate");
        ui.radio_value(&mut state.tool, Tool::Teach, "Teach");
        if state.placement.is_some() {
            ui.radio_value(&mut state.tool, Tool::Place, "Place");
        }
    });
    if state.tool == Tool::Teach {
        ui.add(egui::Slider::new(&mut state.teach_depth, 0.2..=8.0).text("depth m"));
    }
}

fn right_panel(ui: &mut egui::Ui, state: &mut AppState, scratch: &mut UiScratch) {
    let Some(robot) = state.selected_robot().cloned() else {
        ui.label("Select or place a robot.");
        return;
    };
    ui.heading(format!("{} — {}", robot.id, robot.model.display_name()));
    let busy = state.executing();
    let embodiment = robot.model.embodiment();
    if ui.button("Move (reposition)").clicked() {
        let r = state.begin_move(&robot.id);
        report(state, r);
    }
    if embodiment == Embodiment::Manipulator {
        let mut shown = state.reach_shown.contains(&robot.id);
        if ui.checkbox(&mut shown, "Reach volume").changed() {
            if shown {
                state.reach_shown.insert(robot.id.clone());
            } else {
                state.reach_shown.remove(&robot.id);
            }
        }
    }
    if let Ok(visual) = state.models.get(&robot.model)
        && visual.description.dof() > 0
    {
        let names: Vec<String> = visual
            .description
            .movable_joint_names()
            .iter()
            .map(|s| s.to_string())
            .collect();
        let limits = visual.description.movable_joint_limits();
        let q = if robot.joint_positions.len() == names.len() {
            robot.joint_positions.clone()
        } else {
            visual.default_joints.clone()
        };
        egui::CollapsingHeader::new("Joint jog")
            .default_open(embodiment == Embodiment::Manipulator)
            .show(ui, |ui| {
                for (i, name) in names.iter().enumerate() {
                    let (lo, hi) = (limits[i].lower.max(-6.3), limits[i].upper.min(6.3));
                    let mut v = q[i];
                    let resp = ui.add_enabled(
                        !busy,
                        egui::Slider::new(&mut v, lo..=hi).text(name.as_str()),
                    );
                    if resp.drag_stopped() || (resp.changed() && !resp.dragged()) {
                        let r = state.set_joint(&robot.id, i, v);
                        report(state, r);
                    }
                }
            });
    }
    if embodiment == Embodiment::Manipulator {
        egui::CollapsingHeader::new("TCP jog")
            .default_open(true)
            .show(ui, |ui| {
                if scratch.jog_step == 0.0 {
                    scratch.jog_step = 0.02;
                    scratch.jog_rot_step = 0.1;
                }
                ui.add(egui::Slider::new(&mut scratch.jog_step, 0.005..=0.1).text("step m"));
                ui.add(egui::Slider::new(&mut scratch.jog_rot_step, 0.02..=0.5).text("step rad"));
                let s = scratch.jog_step;
                let a = scratch.jog_rot_step;
                let mut jog = None;
                for (axis, name) in ["x", "y", "z"].iter().enumerate() {
                    ui.horizontal(|ui| {
                        let mut d = [0.0; 3];
                        if ui
                            .add_enabled(!busy, egui::Button::new(format!("−{name}")))
                            .clicked()
                        {
                            d[axis] = -s;
                            jog = Some((d, [0.0; 3]));
                        }
                        if ui
                            .add_enabled(!busy, egui::Button::new(format!("+{name}")))
                            .clicked()
                        {
                            d[axis] = s;
                            jog = Some((d, [0.0; 3]));
                        }
                        let rot = ["roll", "pitch", "yaw"][axis];
                        let mut r = [0.0; 3];
                        if ui
                            .add_enabled(!busy, egui::Button::new(format!("−{rot}")))
                            .clicked()
                        {
                            r[axis] = -a;
                            jog = Some(([0.0; 3], r));
                        }
                        if ui
                            .add_enabled(!busy, egui::Button::new(format!("+{rot}")))
                            .clicked()
                        {
                            r[axis] = a;
                            jog = Some(([0.0; 3], r));
                        }
                    });
                }
                if let Some((d, r)) = jog {
                    let res = state.jog_tcp(d, r);
                    report(state, res);
                }
            });
    }
    ui.separator();
    ui.strong(if embodiment == Embodiment::MobileBase {
        "Route (Teach tool: click the floor)"
    } else {
        "Waypoints (Teach tool: click)"
    });
    let editable = matches!(
        state.stage,
        PlanStage::Validated(_) | PlanStage::Rejected(_)
    );
    let mut edit = None;
    let mut accepted = 0;
    for w in &state.waypoints {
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
                ui.horizontal(|ui| {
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
                        edit = Some((accepted, p));
                    }
                });
                accepted += 1;
            }
        }
    }
    if let Some((i, p)) = edit {
        let r = state.edit_waypoint(i, p);
        report(state, r);
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(!busy, egui::Button::new("Preview"))
            .clicked()
        {
            let r = state.preview();
            report(state, r);
        }
        let can_confirm = matches!(state.stage, PlanStage::Validated(_));
        if ui
            .add_enabled(can_confirm, egui::Button::new("Confirm"))
            .clicked()
        {
            let r = state.confirm();
            report(state, r);
        }
        if ui.add_enabled(!busy, egui::Button::new("Cancel")).clicked() {
            state.cancel();
        }
        if ui.add_enabled(!busy, egui::Button::new("Clear")).clicked() {
            state.clear_waypoints();
        }
    });
    ui.separator();
    ui.strong("Episodes");
    if scratch.episode_path.is_empty() {
        scratch.episode_path = "episode.json".into();
    }
    ui.text_edit_singleline(&mut scratch.episode_path);
    ui.horizontal(|ui| {
        let path = std::path::PathBuf::from(&scratch.episode_path);
        if ui.button("Save").clicked() {
            let r = state.save_episode(&path);
            report(state, r);
        }
        if ui.button("Load").clicked() {
            let r = state.load_episode(&path);
            report(state, r);
        }
        if ui.add_enabled(!busy, egui::Button::new("Replay")).clicked() {
            let r = state.replay_episode();
            report(state, r);
        }
    });
}

fn status_panel(ui: &mut egui::Ui, state: &mut AppState) {
    ui.horizontal(|ui| {
        ui.label("Command:");
        let resp = ui.add(
            egui::TextEdit::singleline(&mut state.command_text)
                .desired_width(420.0)
                .hint_text("pick up the orange cube with the ur3"),
        );
        let enter = resp.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("Run").clicked() || enter) && !state.command_text.trim().is_empty() {
            let text = state.command_text.clone();
            let r = state.request_command(&text);
            report(state, r);
        }
        ui.label(match &state.gateway_url {
            Some(u) => format!("(gateway {u})"),
            None => "(embedded interpreter)".into(),
        });
    });
    ui.horizontal(|ui| {
        ui.strong(format!("Plan: {}", state.stage.name()));
        if !state.groundings.is_empty() {
            let g: Vec<String> = state
                .groundings
                .iter()
                .map(|g| g.label.clone().unwrap_or_default())
                .collect();
            ui.label(format!("groundings: {}", g.join(", ")));
        }
    });
    for r in &state.reasons {
        ui.colored_label(egui::Color32::from_rgb(200, 30, 30), r);
    }
    egui::ScrollArea::vertical()
        .stick_to_bottom(true)
        .show(ui, |ui| {
            for (level, text) in &state.messages {
                let color = match level {
                    Level::Info => ui.visuals().text_color(),
                    Level::Warn => egui::Color32::from_rgb(200, 120, 0),
                    Level::Error => egui::Color32::RED,
                };
                ui.colored_label(color, text);
            }
        });
}
