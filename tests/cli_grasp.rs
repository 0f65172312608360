//! The CLI on the pick-and-place scene: what an execution moved, and a grasp refused.

mod common;
use common::{code, distance, orcestra, stdout_json};

/// `plan --confirm --json` on the pick-and-place scene reports the object the execution
/// moved, where it ended and where the plan put it; a grasp the gripper cannot make is
/// refused by name and nothing runs.
#[test]
fn plan_reports_the_objects_an_execution_moved() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/pick_place.json");
    let out = orcestra(&[
        "plan",
        "--scene",
        scene,
        "--command",
        "move the orange cube to table b",
        "--confirm",
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let run = stdout_json(&out);
    assert_eq!(run["execution"]["outcome"]["status"], "completed");
    let moved = run["objects_moved"].as_array().unwrap();
    assert_eq!(moved.len(), 1, "{moved:?}");
    assert_eq!(moved[0]["label"], "orange cube");
    let error = distance(&moved[0]["final_position"], &moved[0]["planned_position"]);
    assert!(error < 0.02, "{error} m from the plan");
    assert!(
        moved[0]["final_position"][1].as_f64().unwrap() > 0.38,
        "on table b"
    );
    let slip = run["execution"]["grasps"][0]["max_slip_m"]
        .as_f64()
        .unwrap();
    assert!(slip <= 0.005, "slipped {slip} m");

    let out = orcestra(&[
        "plan",
        "--scene",
        scene,
        "--command",
        "move the black box to table b",
        "--confirm",
        "--json",
    ]);
    assert_eq!(code(&out), 1, "{}", String::from_utf8_lossy(&out.stdout));
    let refused = stdout_json(&out);
    assert_eq!(refused["executed"], false);
    assert!(
        refused["report"].to_string().contains("object_too_wide"),
        "{}",
        refused["report"]
    );
}
