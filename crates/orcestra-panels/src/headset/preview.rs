//! The validation / preview panel (the plan's status, the reasons of the last rejection,
//! Confirm / Cancel) and the mode row (Desktop / VR / MR, the host's status line).

use orcestra_operator::{OperatorView, PlanStatus};

use super::{Extra, Mode, PanelStatus};
use crate::{Collect, sections};

pub(super) fn show(ui: &mut egui::Ui, view: &OperatorView, out: &mut Collect) {
    ui.heading(match &view.plan {
        PlanStatus::None => "No plan".to_owned(),
        PlanStatus::Validated { robot, duration_s } => {
            format!("Preview of {robot}: {duration_s:.1} s — confirm or cancel")
        }
        PlanStatus::Rejected { robot } => format!("Plan for {robot} rejected"),
        PlanStatus::Executing { robot } => format!("{robot} is executing"),
    });
    ui.horizontal(|ui| sections::plan_buttons(ui, view, false, out));
    ui.separator();
    egui::ScrollArea::vertical()
        .auto_shrink([false, false])
        .show(ui, |ui| {
            if view.reasons.is_empty() {
                ui.label("No rejection reasons.");
            } else {
                ui.strong("Why the plan was rejected:");
                sections::reasons(ui, view);
            }
            ui.separator();
            sections::messages(ui, view, 3);
        });
}

pub(super) fn mode_row(
    ui: &mut egui::Ui,
    status: &PanelStatus,
    out: &mut Collect,
    extra: &mut Extra,
) {
    ui.horizontal(|ui| {
        for (mode, label) in [
            (Mode::Desktop, "Desktop"),
            (Mode::Vr, "VR"),
            (Mode::Mr, "MR"),
        ] {
            let text = egui::RichText::new(label).heading();
            let resp = ui.selectable_label(status.mode == mode, text);
            out.note(label, &resp);
            if resp.clicked() {
                extra.mode_request = Some(mode);
            }
        }
        ui.separator();
        ui.add(egui::Label::new(status.line.as_str()).wrap());
    });
}
