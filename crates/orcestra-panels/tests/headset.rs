//! The headset panels driven like a controller ray would: a press and release at a
//! widget's uv gives its operator step; the keyboard builds a command; the mode row and
//! push-to-talk report to the host.

use orcestra_operator::{Operator, OperatorStep, OperatorView, PlanStatus, StepOutcome};
use orcestra_panels::headset::{ENTER, PREDEFINED_COMMANDS, PUSH_TO_TALK};
use orcestra_panels::{
    HeadsetPanels, MainTab, Mode, PanelInput, PanelKind, PanelOutput, PanelStatus,
};

/// Drives panels frame by frame with a clock.
struct Driver {
    panels: HeadsetPanels,
    status: PanelStatus,
    time_s: f64,
}

impl Driver {
    fn new() -> Driver {
        Driver {
            panels: HeadsetPanels::new(),
            status: PanelStatus::default(),
            time_s: 0.0,
        }
    }

    fn frame(
        &mut self,
        kind: PanelKind,
        view: &OperatorView,
        uv: Option<[f32; 2]>,
        pressed: bool,
    ) -> PanelOutput {
        self.time_s += 1.0 / 72.0;
        let input = PanelInput {
            pointer_uv: uv,
            pressed,
            time_s: self.time_s,
        };
        let mut out = self.panels.run(kind, view, input, &self.status);
        // Nothing is painted here: the texture updates are dropped on purpose (epaint's
        // debug builds assert that none is dropped unapplied).
        out.textures_delta.clear();
        out
    }

    /// Lays the panel out, then points at `label` and presses and releases the trigger:
    /// the steps of every frame.
    fn click(&mut self, kind: PanelKind, view: &OperatorView, label: &str) -> Vec<OperatorStep> {
        let layout = self.frame(kind, view, None, false);
        let uv = layout.widget_uv(label).unwrap_or_else(|| {
            let labels: Vec<_> = layout.widgets.iter().map(|w| w.label.as_str()).collect();
            panic!("no widget {label:?} on {kind:?}: {labels:?}")
        });
        assert!(
            uv.iter().all(|c| (0.0..=1.0).contains(c)),
            "{label} lies on the panel: {uv:?}"
        );
        let mut steps = layout.steps;
        for pressed in [false, true, false] {
            steps.extend(self.frame(kind, view, Some(uv), pressed).steps);
        }
        steps
    }
}

fn operator() -> Operator {
    Operator::new(orcestra_plan::default_scene(), None).expect("the default scene loads")
}

/// The UR3 selected with two reachable waypoints taught and previewed (the operator
/// crate's taught-plan workflow).
fn previewed() -> Operator {
    let mut op = operator();
    for step in [
        OperatorStep::Select("ur3".into()),
        OperatorStep::AddWaypoint([0.2686, 0.30235, 1.00365]),
        OperatorStep::AddWaypoint([0.2486, 0.44235, 0.96365]),
        OperatorStep::Preview,
    ] {
        op.apply(step).expect("the step is accepted");
    }
    assert!(
        matches!(op.view().plan, PlanStatus::Validated { .. }),
        "{:?}",
        op.view().plan
    );
    op
}

#[test]
fn confirm_on_the_preview_panel_confirms_the_previewed_plan() {
    let mut op = previewed();
    let view = op.view();
    let mut d = Driver::new();
    let steps = d.click(PanelKind::Preview, &view, "Confirm");
    assert_eq!(steps, vec![OperatorStep::Confirm]);
    let outcome = op
        .apply(OperatorStep::Confirm)
        .expect("confirm is accepted");
    assert!(
        matches!(outcome, StepOutcome::ExecutionStarted { .. }),
        "{outcome:?}"
    );
}

#[test]
fn confirm_without_a_plan_is_greyed_out_and_cancel_still_works() {
    let view = operator().view();
    let mut d = Driver::new();
    assert_eq!(d.click(PanelKind::Preview, &view, "Confirm"), vec![]);
    assert_eq!(
        d.click(PanelKind::Preview, &view, "Cancel"),
        vec![OperatorStep::Cancel]
    );
}

#[test]
fn typing_hi_and_enter_on_the_keyboard_sends_the_command() {
    let view = operator().view();
    let mut d = Driver::new();
    let mut steps = Vec::new();
    for key in ["h", "i"] {
        steps.extend(d.click(PanelKind::Command, &view, key));
    }
    assert!(steps.is_empty(), "keys only type: {steps:?}");
    assert_eq!(d.panels.state.command_text, "hi");
    let sent = d.click(PanelKind::Command, &view, ENTER);
    assert_eq!(sent, vec![OperatorStep::Command("hi".into())]);
    assert!(d.panels.state.command_text.is_empty(), "the line is sent");
}

#[test]
fn a_predefined_command_is_sent_at_a_click() {
    let view = operator().view();
    let mut d = Driver::new();
    let c = PREDEFINED_COMMANDS[0];
    assert_eq!(
        d.click(PanelKind::Command, &view, c),
        vec![OperatorStep::Command(c.into())]
    );
}

#[test]
fn push_to_talk_is_reported_while_held() {
    let view = operator().view();
    let mut d = Driver::new();
    let layout = d.frame(PanelKind::Command, &view, None, false);
    let uv = layout
        .widget_uv(PUSH_TO_TALK)
        .expect("a push-to-talk button");
    assert!(
        !d.frame(PanelKind::Command, &view, Some(uv), false)
            .push_to_talk
    );
    let held: Vec<bool> = (0..3)
        .map(|_| {
            d.frame(PanelKind::Command, &view, Some(uv), true)
                .push_to_talk
        })
        .collect();
    assert!(held.iter().skip(1).all(|h| *h), "held: {held:?}");
    assert!(
        !d.frame(PanelKind::Command, &view, Some(uv), false)
            .push_to_talk
    );
}

#[test]
fn the_mode_row_requests_a_mode_and_shows_the_host_line() {
    let view = operator().view();
    let mut d = Driver::new();
    d.status.line = "MR unavailable: the runtime offers no passthrough, showing VR".into();
    let layout = d.frame(PanelKind::Mode, &view, None, false);
    let uv = layout.widget_uv("MR").expect("an MR button");
    let mut requests = Vec::new();
    for pressed in [false, true, false] {
        requests.extend(
            d.frame(PanelKind::Mode, &view, Some(uv), pressed)
                .mode_request,
        );
    }
    assert_eq!(requests, vec![Mode::Mr]);
}

#[test]
fn the_robot_tab_jogs_the_selected_arm() {
    let mut op = operator();
    op.apply(OperatorStep::Select("ur3".into()))
        .expect("select");
    let view = op.view();
    let mut d = Driver::new();
    assert_eq!(d.click(PanelKind::Main, &view, "Robot"), vec![]);
    assert_eq!(d.panels.tab, MainTab::Robot);
    let steps = d.click(PanelKind::Main, &view, "+z");
    let [OperatorStep::JogTcp { delta, rotation }] = steps.as_slice() else {
        panic!("one TCP jog: {steps:?}");
    };
    assert!(
        delta[2] > 0.0 && delta[0] == 0.0 && delta[1] == 0.0,
        "{delta:?}"
    );
    assert_eq!(*rotation, [0.0; 3]);
}

#[test]
fn placement_nudges_move_the_ghost() {
    let mut op = operator();
    op.apply(OperatorStep::StartPlacement {
        model: "ur3".into(),
    })
    .expect("placement starts");
    let view = op.view();
    let p = view.placement.clone().expect("a ghost");
    let mut d = Driver::new();
    let steps = d.click(PanelKind::Main, &view, "x +");
    let [OperatorStep::AimPlacement { x, y, yaw }] = steps.as_slice() else {
        panic!("one aim: {steps:?}");
    };
    assert!(
        (x - p.position[0] - d.panels.nudge_step).abs() < 1e-9,
        "{x}"
    );
    assert!((y - p.position[1]).abs() < 1e-9 && (yaw - p.yaw).abs() < 1e-9);
}

#[test]
fn a_pointer_off_the_panel_or_not_finite_is_no_input() {
    let view = operator().view();
    let mut d = Driver::new();
    for uv in [[1.5, 0.5], [f32::NAN, 0.2], [-0.1, 0.3]] {
        let out = d.frame(PanelKind::Preview, &view, Some(uv), true);
        assert!(out.steps.is_empty() && !out.hovering);
    }
}

#[test]
fn the_robot_tab_mounts_a_gripper_through_the_tool_combo() {
    let mut op = operator();
    op.apply(OperatorStep::Select("ur3".into()))
        .expect("select");
    let view = op.view();
    let mut d = Driver::new();
    assert_eq!(d.click(PanelKind::Main, &view, "Robot"), vec![]);
    // The combo opens at a click; its entries are the catalogue's tools and none.
    assert_eq!(d.click(PanelKind::Main, &view, "Tool"), vec![]);
    let gripper = orcestra_plan::ToolModel::ParallelGripper85;
    let steps = d.click(PanelKind::Main, &view, gripper.display_name());
    assert_eq!(
        steps,
        vec![OperatorStep::SetTool {
            robot: "ur3".into(),
            tool: Some(gripper),
        }]
    );
    let outcome = op
        .apply(steps[0].clone())
        .expect("the gripper fits the UR3");
    assert_eq!(outcome.kind(), "tool_set");
    let view = op.view();
    assert_eq!(view.scene.robot("ur3").and_then(|r| r.tool), Some(gripper));
    // The Scout is no arm: no tool combo on its tab.
    op.apply(OperatorStep::Select("scout".into()))
        .expect("select");
    let layout = d.frame(PanelKind::Main, &op.view(), None, false);
    assert!(layout.widget_uv("Tool").is_none());
}
