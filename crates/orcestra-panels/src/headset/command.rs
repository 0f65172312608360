//! The command panel: predefined commands, a virtual keyboard (letters, digits, space,
//! backspace, enter sends the line as [`OperatorStep::Command`]) and push-to-talk.

use orcestra_operator::{OperatorStep, OperatorView};

use super::{Extra, PanelStatus};
use crate::{Collect, PanelState, sections};

/// Commands offered as buttons (the interpreter understands them in the default scene).
pub const PREDEFINED_COMMANDS: [&str; 6] = [
    "move the gripper to the orange cube",
    "move the gripper to the orange cube, then to the black box",
    "move the orange cube from table a to table b",
    "put the red ball on the other table",
    "drive the scout to the box",
    "move the kuka to the steel drum",
];

/// The keyboard's rows of character keys.
const ROWS: [&str; 4] = ["1234567890", "qwertyuiop", "asdfghjkl'", "zxcvbnm,.-"];

/// The labels of the keyboard's special keys.
pub const SPACE: &str = "Space";
/// Deletes the last character.
pub const BACKSPACE: &str = "Backspace";
/// Sends the line.
pub const ENTER: &str = "Enter";
/// Empties the line.
pub const CLEAR: &str = "Clear line";
/// Held while the operator speaks.
pub const PUSH_TO_TALK: &str = "Hold to talk";

/// Longest line the keyboard builds, characters.
const MAX_LINE: usize = 200;

pub(super) fn show(
    ui: &mut egui::Ui,
    view: &OperatorView,
    state: &mut PanelState,
    status: &PanelStatus,
    out: &mut Collect,
    extra: &mut Extra,
) {
    ui.columns(2, |cols| {
        let [left, right] = cols else { return };
        left.strong("Commands");
        for c in PREDEFINED_COMMANDS {
            let resp = left.add(egui::Button::new(c).wrap());
            out.note(c, &resp);
            if resp.clicked() {
                out.push(OperatorStep::Command(c.to_owned()));
            }
        }
        left.separator();
        let ptt = left.add(
            egui::Button::new(egui::RichText::new(PUSH_TO_TALK).heading())
                .min_size(egui::vec2(160.0, 40.0)),
        );
        out.note(PUSH_TO_TALK, &ptt);
        extra.push_to_talk = ptt.is_pointer_button_down_on();
        if let Some(voice) = &status.voice {
            left.label(voice);
        }
        left.label(sections::gateway_line(view));
        if let Some(c) = &view.pending_command {
            left.label(format!("waiting for: {c}"));
        }
        keyboard(right, state, out);
    });
}

fn keyboard(ui: &mut egui::Ui, state: &mut PanelState, out: &mut Collect) {
    let line = if state.command_text.is_empty() {
        egui::RichText::new("type a command…").weak()
    } else {
        egui::RichText::new(format!("{}|", state.command_text)).monospace()
    };
    egui::Frame::group(ui.style()).show(ui, |ui| {
        ui.set_min_width(ui.available_width());
        ui.add(egui::Label::new(line).wrap());
    });
    ui.spacing_mut().item_spacing = egui::vec2(4.0, 4.0);
    let key = egui::vec2(26.0, 26.0);
    for row in ROWS {
        ui.horizontal(|ui| {
            for c in row.chars() {
                let label = c.to_string();
                let resp = ui.add(egui::Button::new(label.as_str()).min_size(key));
                out.note(label, &resp);
                if resp.clicked() && state.command_text.chars().count() < MAX_LINE {
                    state.command_text.push(c);
                }
            }
        });
    }
    ui.horizontal(|ui| {
        let space = ui.add(egui::Button::new(SPACE).min_size(egui::vec2(100.0, 26.0)));
        out.note(SPACE, &space);
        if space.clicked() && state.command_text.chars().count() < MAX_LINE {
            state.command_text.push(' ');
        }
        if out.button(ui, !state.command_text.is_empty(), BACKSPACE) {
            state.command_text.pop();
        }
        if out.button(ui, !state.command_text.is_empty(), CLEAR) {
            state.command_text.clear();
        }
        let line = state.command_text.trim().to_owned();
        if out.button(ui, !line.is_empty(), ENTER) {
            out.push(OperatorStep::Command(line));
            state.command_text.clear();
        }
    });
}
