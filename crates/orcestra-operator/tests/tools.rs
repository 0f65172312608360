//! Tools in the operator's animation and state: the jaws move in the robot states drawn
//! while the twin executes a grasp (from the twin's own tool joints), and an arm that holds
//! what it picked keeps it (and its tool) until it puts it down.

use orcestra_operator::{Operator, OperatorStep, StepOutcome};

fn pick_place_operator() -> Operator {
    let mut op = Operator::new(orcestra_plan::pick_place_scene(), None).expect("the scene loads");
    op.set_fast_playback(true);
    op
}

#[test]
fn the_jaws_close_and_open_in_the_animation_of_a_relocation() {
    let mut op = pick_place_operator();
    let outcome = op
        .apply(OperatorStep::Command(
            "move the orange cube to table b".into(),
        ))
        .expect("the command is understood");
    assert_eq!(outcome.kind(), "validated", "{outcome:?}");
    op.apply(OperatorStep::Confirm).expect("confirmed");
    let mut openings = Vec::new();
    let start = std::time::Instant::now();
    while op.executing() {
        assert!(start.elapsed().as_secs() < 300, "the execution ends");
        let end = op.poll();
        if let Some(state) = op.view().robot_states.get("ur3") {
            // Each jaw joint is half the opening.
            openings.push(state.tool_joints.iter().sum::<f64>());
        }
        if let Some(end) = end {
            assert!(
                matches!(end.result, orcestra_operator::ExecutionResult::Done(_)),
                "{end:?}"
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    assert!(openings.len() > 10, "animated: {} states", openings.len());
    let widest = openings.iter().copied().fold(f64::MIN, f64::max);
    let narrowest = openings.iter().copied().fold(f64::MAX, f64::min);
    // Open (the 85 mm stroke) on approach, closed while the cube is carried, open again
    // after the release. (The twin reports the jaws nearly shut on the held 5 cm cube.)
    assert!(widest > 0.08, "widest opening {widest}");
    assert!(narrowest < 0.055, "narrowest opening {narrowest}");
    let last = openings.last().copied().unwrap_or_default();
    assert!(last > 0.08, "open after the release: {last}");
}

#[test]
fn an_arm_holding_what_it_picked_keeps_its_tool() {
    let mut op = pick_place_operator();
    let outcome = op.apply(OperatorStep::Command("pick up the orange cube".into()));
    let Ok(StepOutcome::Validated { .. }) = outcome else {
        panic!("a pick is planned: {outcome:?}");
    };
    op.apply(OperatorStep::Confirm).expect("confirmed");
    let end = op.apply(OperatorStep::WaitExecution).expect("it ends");
    assert_eq!(end.kind(), "executed", "{end:?}");
    let ur3 = op.scene().robot("ur3").expect("the UR3");
    assert_eq!(ur3.holding.as_deref(), Some("orange cube"));
    // The drawn state keeps the jaws closed on the cube.
    let closed: f64 = op.view().robot_states["ur3"].tool_joints.iter().sum();
    assert!(closed < 0.055, "jaws at {closed}");
    let refused = op
        .apply(OperatorStep::SetTool {
            robot: "ur3".into(),
            tool: None,
        })
        .expect_err("no tool change while holding");
    assert_eq!(refused.kind(), "holding_object", "{}", refused.chain());
}
