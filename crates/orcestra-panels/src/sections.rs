//! The panel sections both front ends draw (the desktop's side panels and the headset's
//! world-space panels lay them out differently): catalogue, placement, robots, robot
//! control (tool, joint and TCP jog, reach), waypoints with preview / confirm, episodes, the
//! command line and the plan's status. Each reads the [`OperatorView`] and queues the steps
//! clicked into a [`Collect`].

use orcestra_operator::{Level, OperatorStep, OperatorView, Placement, PlanStatus, SelectedRobot};
use orcestra_plan::{Embodiment, PlacedRobot, RobotModel, ToolModel};

use crate::Collect;

/// Panel inputs that are the operator's own, not the operator workflow's: kept by the front
/// end from frame to frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelState {
    /// Episode file path.
    pub episode_path: String,
    /// TCP jog step, m.
    pub jog_step: f64,
    /// TCP jog rotation step, rad.
    pub jog_rot_step: f64,
    /// The command being typed.
    pub command_text: String,
    /// The controller format the Export button writes (`urscript`, `krl`, ...).
    pub export_format: String,
    /// The file the Export button writes.
    pub export_path: String,
}

impl Default for PanelState {
    fn default() -> Self {
        PanelState {
            episode_path: "episode.json".into(),
            jog_step: 0.02,
            jog_rot_step: 0.1,
            command_text: String::new(),
            export_format: "urscript".into(),
            export_path: "episode.script".into(),
        }
    }
}

/// Red of refusals and rejection reasons.
pub const REASON_RED: egui::Color32 = egui::Color32::from_rgb(200, 30, 30);

/// "Catalogue" and a Place button per built-in model.
pub fn catalogue(ui: &mut egui::Ui, out: &mut Collect) {
    ui.strong("Catalogue");
    for model in RobotModel::BUILTIN {
        if out.button(ui, true, format!("Place {}", model.display_name())) {
            out.push(OperatorStep::StartPlacement {
                model: model.key().to_owned(),
            });
        }
    }
}

fn placement_title(p: &Placement) -> &'static str {
    if p.moving.is_some() {
        "Move robot"
    } else {
        "New robot"
    }
}

/// The placement ghost with x / y / yaw drag values (the desktop's fine-tune), its support
/// or problem, Confirm / Cancel; nothing without a ghost.
pub fn placement_drag(ui: &mut egui::Ui, view: &OperatorView, out: &mut Collect) {
    let Some(p) = &view.placement else { return };
    ui.separator();
    ui.strong(placement_title(p));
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
        out.push(OperatorStep::AimPlacement {
            x,
            y,
            yaw: yaw.to_radians(),
        });
    }
    placement_footer(ui, p, out);
}

/// The placement ghost with nudge buttons (x, y by `step` m, yaw by `yaw_step` rad: a
/// controller ray cannot drag a number finely), its support or problem, Confirm / Cancel;
/// nothing without a ghost.
pub fn placement_nudge(
    ui: &mut egui::Ui,
    view: &OperatorView,
    step: f64,
    yaw_step: f64,
    out: &mut Collect,
) {
    let Some(p) = &view.placement else {
        ui.label("Place a robot from the catalogue, or Move a selected one.");
        return;
    };
    ui.strong(placement_title(p));
    ui.label(format!(
        "x {:.3}  y {:.3}  yaw {:.0}°",
        p.position[0],
        p.position[1],
        p.yaw.to_degrees()
    ));
    let [x, y] = [p.position[0], p.position[1]];
    ui.horizontal(|ui| {
        for (label, dx, dy, dyaw) in [
            ("x −", -step, 0.0, 0.0),
            ("x +", step, 0.0, 0.0),
            ("y −", 0.0, -step, 0.0),
            ("y +", 0.0, step, 0.0),
            ("yaw −", 0.0, 0.0, -yaw_step),
            ("yaw +", 0.0, 0.0, yaw_step),
        ] {
            if out.button(ui, true, label) {
                out.push(OperatorStep::AimPlacement {
                    x: x + dx,
                    y: y + dy,
                    yaw: p.yaw + dyaw,
                });
            }
        }
    });
    placement_footer(ui, p, out);
}

fn placement_footer(ui: &mut egui::Ui, p: &Placement, out: &mut Collect) {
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
        if out.button(ui, true, "Confirm placement") {
            out.push(OperatorStep::ConfirmPlacement);
        }
        if out.button(ui, true, "Cancel") {
            out.push(OperatorStep::CancelPlacement);
        }
    });
}

/// "Robots": a selectable line per robot of the scene.
pub fn robots(ui: &mut egui::Ui, view: &OperatorView, out: &mut Collect) {
    ui.strong("Robots");
    let selected = view.selected.as_ref().map(|s| s.robot.id.as_str());
    for r in &view.scene.robots {
        let label = format!("{} ({})", r.id, r.model.key());
        let resp = ui.selectable_label(selected == Some(r.id.as_str()), label.as_str());
        out.note(label, &resp);
        if resp.clicked() {
            out.push(OperatorStep::Select(r.id.clone()));
        }
    }
}

/// The selected robot's control: heading, Move, reach volume and tool (arms), joint jog,
/// TCP jog (arms).
pub fn robot_control(
    ui: &mut egui::Ui,
    selected: &SelectedRobot,
    busy: bool,
    state: &mut PanelState,
    out: &mut Collect,
) {
    let robot = &selected.robot;
    ui.heading(format!("{} — {}", robot.id, robot.model.display_name()));
    let embodiment = robot.model.embodiment();
    if out.button(ui, true, "Move (reposition)") {
        out.push(OperatorStep::StartMove(robot.id.clone()));
    }
    if embodiment == Embodiment::Manipulator {
        let mut shown = selected.reach_shown;
        let resp = ui.checkbox(&mut shown, "Reach volume");
        out.note("Reach volume", &resp);
        if resp.changed() {
            out.push(if shown {
                OperatorStep::ShowReach(robot.id.clone())
            } else {
                OperatorStep::HideReach(robot.id.clone())
            });
        }
    }
    if embodiment == Embodiment::Manipulator {
        tool_combo(ui, robot, busy, out);
    }
    if !selected.joints.is_empty() {
        egui::CollapsingHeader::new("Joint jog")
            .default_open(embodiment == Embodiment::Manipulator)
            .show(ui, |ui| joint_sliders(ui, selected, busy, out));
    }
    if embodiment == Embodiment::Manipulator {
        egui::CollapsingHeader::new("TCP jog")
            .default_open(true)
            .show(ui, |ui| tcp_jog(ui, state, busy, out));
    }
}

/// What the "Tool" combo shows for a tool (`None`: none).
pub fn tool_name(tool: Option<ToolModel>) -> &'static str {
    tool.map_or("none", |t| t.display_name())
}

/// The "Tool" combo of an arm: none or a catalogue tool; choosing another one queues
/// [`OperatorStep::SetTool`] (the operator refuses what does not fit).
fn tool_combo(ui: &mut egui::Ui, robot: &PlacedRobot, busy: bool, out: &mut Collect) {
    let mut chosen = robot.tool;
    let choices = std::iter::once(None).chain(ToolModel::BUILTIN.into_iter().map(Some));
    let combo = ui.add_enabled_ui(!busy, |ui| {
        egui::ComboBox::from_label("Tool")
            .selected_text(tool_name(robot.tool))
            .show_ui(ui, |ui| {
                for tool in choices {
                    let resp = ui.selectable_value(&mut chosen, tool, tool_name(tool));
                    out.note(tool_name(tool), &resp);
                }
            })
    });
    out.note("Tool", &combo.inner.response);
    if chosen != robot.tool {
        out.push(OperatorStep::SetTool {
            robot: robot.id.clone(),
            tool: chosen,
        });
    }
}

fn joint_sliders(ui: &mut egui::Ui, selected: &SelectedRobot, busy: bool, out: &mut Collect) {
    for (i, joint) in selected.joints.iter().enumerate() {
        let (lo, hi) = (joint.lower.max(-6.3), joint.upper.min(6.3));
        let mut v = selected.joint_positions.get(i).copied().unwrap_or(0.0);
        let resp = ui.add_enabled(
            !busy,
            egui::Slider::new(&mut v, lo..=hi).text(joint.name.as_str()),
        );
        out.note(joint.name.as_str(), &resp);
        if resp.drag_stopped() || (resp.changed() && !resp.dragged()) {
            out.push(OperatorStep::SetJoint {
                robot: selected.robot.id.clone(),
                index: i,
                value: v,
            });
        }
    }
}

fn tcp_jog(ui: &mut egui::Ui, state: &mut PanelState, busy: bool, out: &mut Collect) {
    ui.add(egui::Slider::new(&mut state.jog_step, 0.005..=0.1).text("step m"));
    ui.add(egui::Slider::new(&mut state.jog_rot_step, 0.02..=0.5).text("step rad"));
    let (s, a) = (state.jog_step, state.jog_rot_step);
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        ui.horizontal(|ui| {
            let rot = ["roll", "pitch", "yaw"][axis];
            for (label, sign, turn) in [
                (format!("−{name}"), -1.0, false),
                (format!("+{name}"), 1.0, false),
                (format!("−{rot}"), -1.0, true),
                (format!("+{rot}"), 1.0, true),
            ] {
                if out.button(ui, !busy, label) {
                    let (mut delta, mut rotation) = ([0.0; 3], [0.0; 3]);
                    if turn {
                        rotation[axis] = sign * a;
                    } else {
                        delta[axis] = sign * s;
                    }
                    out.push(OperatorStep::JogTcp { delta, rotation });
                }
            }
        });
    }
}

/// The taught waypoints under `title` (refused ones with their reason; accepted ones editable while a
/// plan is on screen), each removable; Preview / Confirm / Cancel / Clear.
pub fn waypoints(ui: &mut egui::Ui, view: &OperatorView, title: &str, out: &mut Collect) {
    ui.strong(title);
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
                        out.push(OperatorStep::EditWaypoint {
                            index: accepted,
                            position: p,
                        });
                    }
                    accepted += 1;
                }
            }
            if out.button(ui, !busy, "✕") {
                out.push(OperatorStep::RemoveWaypoint(n));
            }
        });
    }
    ui.horizontal(|ui| plan_buttons(ui, view, true, out));
}

/// Preview (when `with_preview`) / Confirm / Cancel / Clear, enabled as the plan allows.
pub fn plan_buttons(ui: &mut egui::Ui, view: &OperatorView, with_preview: bool, out: &mut Collect) {
    let busy = view.executing;
    if with_preview && out.button(ui, !busy, "Preview") {
        out.push(OperatorStep::Preview);
    }
    let can_confirm = matches!(view.plan, PlanStatus::Validated { .. });
    if out.button(ui, can_confirm, "Confirm") {
        out.push(OperatorStep::Confirm);
    }
    if out.button(ui, !busy, "Cancel") {
        out.push(OperatorStep::Cancel);
    }
    if with_preview && out.button(ui, !busy, "Clear") {
        out.push(OperatorStep::ClearWaypoints);
    }
}

/// Save / Load / Replay of the episode at `state.episode_path` (the path itself is the
/// front end's to edit).
pub fn episode_buttons(ui: &mut egui::Ui, view: &OperatorView, path: &str, out: &mut Collect) {
    if out.button(ui, true, "Save") {
        out.push(OperatorStep::SaveEpisode(path.to_owned()));
    }
    if out.button(ui, true, "Load") {
        out.push(OperatorStep::LoadEpisode(path.to_owned()));
    }
    if out.button(ui, !view.executing, "Replay") {
        out.push(OperatorStep::Replay);
    }
}

/// The controller formats of the Export row, with the extension each writes.
pub const EXPORT_FORMATS: [(&str, &str); 5] = [
    ("urscript", "script"),
    ("krl", "src"),
    ("ros2", "yaml"),
    ("unitree", ""),
    ("csv", "csv"),
];

/// Export of the loaded (else the last) episode for a real controller: the format, the
/// file name (its extension follows the format) and Export.
pub fn export_row(
    ui: &mut egui::Ui,
    view: &OperatorView,
    state: &mut PanelState,
    out: &mut Collect,
) {
    ui.horizontal(|ui| {
        let before = state.export_format.clone();
        let combo = egui::ComboBox::from_label("Format")
            .selected_text(state.export_format.as_str())
            .show_ui(ui, |ui| {
                for (format, _) in EXPORT_FORMATS {
                    let resp =
                        ui.selectable_value(&mut state.export_format, format.to_owned(), format);
                    out.note(format, &resp);
                }
            });
        out.note("Format", &combo.response);
        if state.export_format != before {
            state.export_path = with_format_extension(&state.export_path, &state.export_format);
        }
    });
    ui.horizontal(|ui| {
        // Narrow: the side panel keeps its width and the 3D view its share of the window.
        ui.add(egui::TextEdit::singleline(&mut state.export_path).desired_width(150.0));
        let any = view.loaded_episode.is_some() || view.last_episode.is_some();
        if out.button(ui, any && !view.executing, "Export") {
            out.push(OperatorStep::ExportEpisode {
                format: state.export_format.clone(),
                path: state.export_path.clone(),
            });
        }
    });
}

/// `path` with the extension `format` writes (none for a rosbag2 folder).
pub fn with_format_extension(path: &str, format: &str) -> String {
    let ext = EXPORT_FORMATS
        .iter()
        .find(|(f, _)| *f == format)
        .map_or("", |(_, e)| *e);
    let p = std::path::Path::new(path).with_extension(ext);
    p.to_string_lossy().into_owned()
}

/// The desktop's command line: a text box, Run (or Enter), and where commands go.
pub fn command_line(
    ui: &mut egui::Ui,
    view: &OperatorView,
    state: &mut PanelState,
    out: &mut Collect,
) {
    ui.horizontal(|ui| {
        ui.label("Command:");
        let resp = ui.add(
            egui::TextEdit::singleline(&mut state.command_text)
                .desired_width(420.0)
                .hint_text("pick up the orange cube with the ur3"),
        );
        let enter = resp.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        let run = out.button(ui, true, "Run");
        if (run || enter) && !state.command_text.trim().is_empty() {
            out.push(OperatorStep::Command(state.command_text.clone()));
        }
        ui.label(gateway_line(view));
    });
}

/// Where language commands go.
pub fn gateway_line(view: &OperatorView) -> String {
    match &view.gateway_url {
        Some(u) => format!("(gateway {u})"),
        None => "(embedded interpreter)".into(),
    }
}

/// "Plan: …" and the last language plan's groundings.
pub fn plan_status(ui: &mut egui::Ui, view: &OperatorView) {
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
    // What the preview's grasps will do.
    for note in &view.plan_notes {
        ui.label(note.as_str());
    }
}

/// The reasons of the last validation, in red.
pub fn reasons(ui: &mut egui::Ui, view: &OperatorView) {
    for r in &view.reasons {
        ui.colored_label(REASON_RED, r.to_string());
    }
}

/// The status lines, newest last, coloured by level.
pub fn messages(ui: &mut egui::Ui, view: &OperatorView, last: usize) {
    let skip = view.messages.len().saturating_sub(last);
    for (level, text) in view.messages.iter().skip(skip) {
        let color = match level {
            Level::Info => ui.visuals().text_color(),
            Level::Warn => egui::Color32::from_rgb(200, 120, 0),
            Level::Error => egui::Color32::RED,
        };
        ui.colored_label(color, text);
    }
}
