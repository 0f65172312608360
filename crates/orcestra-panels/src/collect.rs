//! What panel code collects while it draws: the operator steps clicked and where its
//! labelled widgets lie (for tests, and for a headset that wants to know what a ray points
//! at).

use orcestra_operator::OperatorStep;

/// A labelled widget's rectangle in the last layout, in egui points.
#[derive(Debug, Clone, PartialEq)]
pub struct WidgetRect {
    /// The widget's label (a button's text).
    pub label: String,
    /// Its rectangle, points.
    pub rect: egui::Rect,
}

/// Steps clicked and widgets laid out during one frame.
#[derive(Debug, Default)]
pub struct Collect {
    /// The operator steps clicked, in order.
    pub steps: Vec<OperatorStep>,
    /// Labelled widgets of the last pass.
    pub widgets: Vec<WidgetRect>,
}

impl Collect {
    /// Adds a button (greyed out unless `enabled`), records it; whether it was clicked.
    pub fn button(&mut self, ui: &mut egui::Ui, enabled: bool, label: impl Into<String>) -> bool {
        let label = label.into();
        let resp = ui.add_enabled(enabled, egui::Button::new(label.as_str()));
        self.note(label, &resp);
        resp.clicked()
    }

    /// Records a widget's rectangle under a label.
    pub fn note(&mut self, label: impl Into<String>, resp: &egui::Response) {
        self.widgets.push(WidgetRect {
            label: label.into(),
            rect: resp.rect,
        });
    }

    /// Queues an operator step.
    pub fn push(&mut self, step: OperatorStep) {
        self.steps.push(step);
    }

    /// The first widget recorded under `label`.
    pub fn widget(&self, label: &str) -> Option<&WidgetRect> {
        self.widgets.iter().find(|w| w.label == label)
    }
}
