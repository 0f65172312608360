//! This frame's controller input as operator steps: the ray on a panel drives that panel,
//! elsewhere the controller mapping applies.

use super::XrApp;
use crate::interaction::Intent;
use crate::mode::Mode;
use crate::panels::PanelHit;

impl XrApp {
    /// Turns this frame's controller input into operator steps and app intents: the ray on
    /// a panel drives that panel; elsewhere the controller mapping applies.
    pub(super) fn apply_controllers(&mut self, dt: f64) {
        let ray = self.right_ray();
        let edges = self.interaction.trigger_edges(&self.input.right);
        let hit: Option<PanelHit> = ray.as_ref().and_then(|r| self.panels.hit(r));
        let status = orcestra_panels::PanelStatus {
            mode: self.decision.effective,
            line: self.decision.note.map_or_else(
                || format!("mode: {}", crate::mode::mode_name(self.decision.effective)),
                String::from,
            ),
            voice: self.push_to_talk.then(|| "recording…".to_owned()),
        };
        let panel = self.panels.run(
            &self.gpu.device,
            &self.gpu.queue,
            &self.view,
            hit,
            edges.trigger_held,
            &status,
        );
        for step in panel.steps {
            let _ = self.step(step);
        }
        if let Some(mode) = panel.mode_request {
            self.set_mode(mode);
        }
        if self.push_to_talk && !panel.push_to_talk {
            crate::language::push_to_talk_released(self);
        }
        self.push_to_talk = panel.push_to_talk;
        let intents = self.interaction.update(
            &self.input,
            edges,
            ray.as_ref(),
            hit.is_some(),
            &self.view,
            dt,
        );
        for intent in intents {
            match intent {
                Intent::Step(step) => {
                    let _ = self.step(step);
                }
                Intent::ToggleMode => {
                    let next = if self.decision.effective == Mode::Mr {
                        Mode::Vr
                    } else {
                        Mode::Mr
                    };
                    self.set_mode(next);
                }
                Intent::TogglePanels => self.panels.visible = !self.panels.visible,
            }
        }
    }
}
