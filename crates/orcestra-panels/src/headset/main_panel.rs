//! The main panel: tabs for placement (catalogue, nudges of the ghost, the robots), robot
//! control (joint and TCP jog, reach), teaching (waypoints, preview) and episodes.

use orcestra_operator::{OperatorStep, OperatorView};
use orcestra_plan::Embodiment;

use crate::{Collect, PanelState, sections};

/// The main panel's tabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MainTab {
    /// Catalogue, placement fine-tuning, the robots.
    Place,
    /// The selected robot's joint and TCP jog, reach volume.
    Robot,
    /// Waypoints, remove / clear, preview.
    Teach,
    /// Save, load, replay.
    Episodes,
}

impl MainTab {
    /// Every tab, in order.
    pub const ALL: [MainTab; 4] = [
        MainTab::Place,
        MainTab::Robot,
        MainTab::Teach,
        MainTab::Episodes,
    ];

    /// The tab's title.
    pub fn title(self) -> &'static str {
        match self {
            MainTab::Place => "Place",
            MainTab::Robot => "Robot",
            MainTab::Teach => "Teach",
            MainTab::Episodes => "Episodes",
        }
    }
}

pub(super) fn show(
    ui: &mut egui::Ui,
    view: &OperatorView,
    state: &mut PanelState,
    (tab, nudge, slots): (&mut MainTab, &mut f64, &[String]),
    out: &mut Collect,
) {
    ui.horizontal(|ui| {
        for t in MainTab::ALL {
            let resp = ui.selectable_label(*tab == t, egui::RichText::new(t.title()).heading());
            out.note(t.title(), &resp);
            if resp.clicked() {
                *tab = t;
            }
        }
    });
    ui.separator();
    egui::ScrollArea::vertical()
        .auto_shrink([false, false])
        .show(ui, |ui| match *tab {
            MainTab::Place => place(ui, view, nudge, out),
            MainTab::Robot => robot(ui, view, state, out),
            MainTab::Teach => teach(ui, view, out),
            MainTab::Episodes => episodes(ui, view, state, slots, out),
        });
}

fn place(ui: &mut egui::Ui, view: &OperatorView, nudge: &mut f64, out: &mut Collect) {
    ui.horizontal_wrapped(|ui| sections::catalogue(ui, out));
    ui.separator();
    ui.horizontal(|ui| {
        ui.label("Nudge step:");
        for (label, step) in [("1 cm", 0.01), ("5 cm", 0.05), ("20 cm", 0.2)] {
            let resp = ui.selectable_label(*nudge == step, label);
            out.note(label, &resp);
            if resp.clicked() {
                *nudge = step;
            }
        }
    });
    sections::placement_nudge(ui, view, *nudge, 15f64.to_radians(), out);
    ui.separator();
    sections::robots(ui, view, out);
}

fn robot(ui: &mut egui::Ui, view: &OperatorView, state: &mut PanelState, out: &mut Collect) {
    match &view.selected {
        Some(selected) => sections::robot_control(ui, selected, view.executing, state, out),
        None => {
            ui.label("Select a robot on the Place tab.");
        }
    }
}

fn teach(ui: &mut egui::Ui, view: &OperatorView, out: &mut Collect) {
    let Some(selected) = &view.selected else {
        ui.label("Select a robot on the Place tab.");
        return;
    };
    let title = if selected.robot.model.embodiment() == Embodiment::MobileBase {
        "Route (point at the floor, pull the trigger)"
    } else {
        "Waypoints (point with the controller, pull the trigger)"
    };
    sections::waypoints(ui, view, title, out);
}

fn episodes(
    ui: &mut egui::Ui,
    view: &OperatorView,
    state: &mut PanelState,
    slots: &[String],
    out: &mut Collect,
) {
    ui.horizontal_wrapped(|ui| {
        ui.label("File:");
        for slot in slots {
            let resp = ui.selectable_label(state.episode_path == *slot, slot.as_str());
            out.note(slot.as_str(), &resp);
            if resp.clicked() {
                state.episode_path.clone_from(slot);
            }
        }
    });
    ui.label(format!("Selected: {}", state.episode_path));
    let path = state.episode_path.clone();
    ui.horizontal(|ui| sections::episode_buttons(ui, view, &path, out));
    ui.separator();
    let describe = |e: &orcestra_plan::Episode| format!("{} ({})", e.name, e.robot_id);
    ui.label(match &view.last_episode {
        Some(e) => format!("Last executed: {} — Save writes it", describe(e)),
        None => "Nothing executed yet: Save has nothing to write.".into(),
    });
    ui.label(match &view.loaded_episode {
        Some(e) => format!("Loaded: {} — Replay previews it", describe(e)),
        None => "No episode loaded.".into(),
    });
    if matches!(view.plan, orcestra_operator::PlanStatus::Validated { .. })
        && out.button(ui, true, "Confirm replay")
    {
        out.push(OperatorStep::Confirm);
    }
}
