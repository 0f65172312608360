//! Determinism, image projections, round trips, helpful "not understood" reasons, and hostile
//! input that must be answered with an error, never a panic.

mod common;

use common::*;
use orcestra_interpreter::{
    InterpretError, InterpreterOptions, MAX_COMMAND_CHARS, MODEL_NAME, benchmark_commands,
    interpret, interpret_with,
};
use orcestra_plan::{ResponseSource, VlmResponse, WaypointTarget};

fn seed_commands() -> Vec<&'static str> {
    let mut v = vec![
        "move the gripper to the orange cube, then to the black box",
        "move the gripper to the bottle of milk, then to the hammer",
        "move the object from one table to the other",
        "drive the scout to the box",
        "raise the G1's left hand to the bottle",
        "move the orange cube from table a to table b",
        "put the red ball on the other table",
        "touch the red ball",
        "move the gripper to the cube",
    ];
    v.extend(benchmark_commands().into_iter().map(|(_, c, _)| c));
    v
}

#[test]
fn same_input_gives_byte_identical_json() {
    let scene = default_scene();
    for cmd in seed_commands() {
        let a = json(&ok_on(&scene, cmd).response);
        let b = json(&ok_on(&scene.clone(), cmd).response);
        assert_eq!(a, b, "{cmd}");
    }
}

#[test]
fn timing_is_the_only_difference_and_is_optional() {
    let scene = default_scene();
    let cmd = "move the gripper to the orange cube, then to the black box";
    let timed = interpret(cmd, &scene).expect("understood");
    let t = timed.diagnostics.timings_ms.get("interpreter").copied();
    assert!(t.is_some_and(|t| t >= 0.0 && t.is_finite()), "{t:?}");
    let mut untimed = interpret_with(cmd, &scene, &NO_TIMING).expect("understood");
    assert!(untimed.diagnostics.timings_ms.is_empty());
    untimed.diagnostics.timings_ms = timed.diagnostics.timings_ms.clone();
    assert_eq!(untimed, timed);
    assert_eq!(
        timed.diagnostics.source,
        ResponseSource::EmbeddedInterpreter
    );
    assert_eq!(timed.diagnostics.model, MODEL_NAME);
    assert!(InterpreterOptions::default().record_timing);
}

#[test]
fn responses_round_trip_through_the_document_loader() {
    let scene = default_scene();
    for cmd in seed_commands() {
        let r = ok_on(&scene, cmd).response;
        let text = json(&r);
        let back: VlmResponse = orcestra_plan::io::from_json_str(&text, "<test>")
            .unwrap_or_else(|e| panic!("{cmd}: {e}"));
        assert_eq!(back, r, "{cmd}");
    }
}

#[test]
fn every_waypoint_grounding_exists_and_ids_are_sequential() {
    let scene = default_scene();
    for cmd in seed_commands() {
        let r = ok_on(&scene, cmd).response;
        for (k, g) in r.groundings.iter().enumerate() {
            assert_eq!(g.id, format!("g{}", k + 1), "{cmd}");
            assert!((0.0..=1.0).contains(&g.confidence), "{cmd}");
        }
        for w in &r.plan.waypoints {
            if let WaypointTarget::Grounding(id) = &w.target {
                assert!(r.grounding(id).is_some(), "{cmd}: dangling {id}");
            }
            if let WaypointTarget::Metric(p) = &w.target {
                assert!(p.iter().all(|v| v.is_finite()), "{cmd}");
            }
        }
    }
}

#[test]
fn grounding_boxes_lie_in_the_image_and_contain_the_grasp_point() {
    let scene = default_scene();
    let mut checked = 0;
    for cmd in seed_commands() {
        let r = ok_on(&scene, cmd).response;
        for g in &r.groundings {
            let b = bbox(g);
            assert!(b.iter().all(|v| (0.0..=1000.0).contains(v)), "{cmd}: {b:?}");
            assert!(b[0] < b[2] && b[1] < b[3], "{cmd}: {b:?}");
            let obj = scene.objects.iter().find(|o| o.label == g.label).unwrap();
            let [u, v] = project(&scene, obj.world_grasp_point()).expect("in front");
            if (0.0..=1000.0).contains(&u) && (0.0..=1000.0).contains(&v) {
                assert!(
                    b[0] <= u && u <= b[2] && b[1] <= v && v <= b[3],
                    "{cmd}: {} ({u}, {v}) {b:?}",
                    g.label
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn objects_out_of_view_or_without_camera_are_named_by_label() {
    let i = ok("move the big arm to the large crate");
    assert!(i.response.groundings.is_empty());
    assert_eq!(
        i.response.plan.waypoints[0].target,
        WaypointTarget::Object("large crate".into())
    );
    assert_eq!(i.references[0].grounding, None);
    assert!(
        i.response
            .diagnostics
            .text
            .contains("not in the camera view")
    );

    let mut scene = default_scene();
    scene.camera = None;
    let r = ok_on(
        &scene,
        "move the gripper to the orange cube, then to the black box",
    )
    .response;
    assert!(r.groundings.is_empty());
    assert_eq!(waypoint_labels(&r), ["orange cube", "black box"]);
    assert!(matches!(
        r.plan.waypoints[0].target,
        WaypointTarget::Object(_)
    ));
    // Without a grounding, κ could not reach validation: an ambiguity is refused instead.
    let why = reason_on(&scene, "move the gripper to the cube");
    assert!(
        why.contains("ambiguous") && why.contains("green cube"),
        "{why}"
    );
}

#[test]
fn a_camera_behind_the_objects_gives_no_groundings() {
    let mut scene = default_scene();
    if let Some(cam) = scene.camera.as_mut() {
        // Turn the camera half way round about its vertical image axis: it looks away.
        let flip = nalgebra::UnitQuaternion::from_axis_angle(
            &nalgebra::Vector3::y_axis(),
            std::f64::consts::PI,
        );
        cam.world_from_camera.rotation *= flip;
    }
    let r = ok_on(&scene, "move the gripper to the orange cube").response;
    assert!(r.groundings.is_empty(), "{:?}", r.groundings);
}

#[test]
fn unknown_objects_name_the_known_labels() {
    let why = reason("move the gripper to the purple elephant");
    assert!(why.contains("no object matches 'purple elephant'"), "{why}");
    assert!(
        why.contains("orange cube") && why.contains("traffic cone"),
        "{why}"
    );
    let why = reason("move the orange cube from table b to table a");
    assert!(
        why.contains("on table_b") && why.contains("green cube"),
        "{why}"
    );
}

#[test]
fn unknown_verbs_and_missing_verbs_are_explained() {
    let why = reason("fly to the moon");
    assert!(why.contains("no robot in the scene can do 'fly'"), "{why}");
    let why = reason("the orange cube");
    assert!(why.contains("no verb found"), "{why}");
    let why = reason("hello there, how are you");
    assert!(why.contains("no verb found"), "{why}");
    let why = reason("raise the left hand");
    assert!(why.contains("no target"), "{why}");
    let why = reason("move the orange cube");
    assert!(why.contains("where should"), "{why}");
}

#[test]
fn robots_that_are_not_placed_are_refused_with_the_placed_list() {
    let mut scene = default_scene();
    scene.robots.retain(|r| r.id != "kr600");
    let why = reason_on(&scene, "move the kuka to the orange cube");
    assert!(why.contains("no robot named 'kuka'"), "{why}");
    assert!(
        why.contains("placed robots: ur3 (ur3), scout (scout_v2), g1 (g1)"),
        "{why}"
    );
    let why = reason("move the drone to the orange cube");
    assert!(why.contains("no robot named 'drone'"), "{why}");
    let why = reason("drive the ur3 to the box");
    assert!(
        why.contains("needs a mobile base") && why.contains("scout"),
        "{why}"
    );
    let why = reason("raise the g1's left hand to the bottle, then drive the scout to the box");
    assert!(why.contains("one command per robot"), "{why}");
    let empty = orcestra_plan::Scene::empty("empty", [3.0, 3.0]);
    let why = reason_on(&empty, "move the gripper to the cube");
    assert!(
        why.contains("no object matches") || why.contains("no placed robots"),
        "{why}"
    );
}

#[test]
fn hostile_input_is_an_error_never_a_panic() {
    let scene = default_scene();
    let junk: String = (0..10_240)
        .map(|i| (b'!' + (i * 7 % 90) as u8) as char)
        .collect();
    let long_word = "a".repeat(900);
    let unicode = "移动夹爪到橙色立方体 🚀 \u{202e}\u{0000}\u{feff}";
    for cmd in [
        "",
        "   \n\t  ",
        "...,,,!!!",
        junk.as_str(),
        long_word.as_str(),
        unicode,
        "move the gripper to NaN",
        "move the gripper to inf, then to -inf",
        "move the gripper to 1e309",
        "move the gripper to 0.3 0.2 0.9",
        "move the gripper to [NaN, 0, 0]",
        "then then then and and",
        "it",
        "put it there",
        "move move move move",
        "drive",
        "the the the",
        "table a",
    ] {
        match run_on(&scene, cmd) {
            Err(InterpretError::NotUnderstood { command, reason }) => {
                assert!(!reason.is_empty());
                assert!(command.chars().count() <= 121, "echo is truncated");
            }
            Err(e) => panic!("{cmd:?}: unexpected {e}"),
            Ok(r) => panic!("{cmd:?}: understood as {}", r.response.intent.summary),
        }
    }
    let too_long = "move the gripper to the orange cube ".repeat(40);
    assert!(too_long.chars().count() > MAX_COMMAND_CHARS);
    assert!(reason(&too_long).contains("characters long"));
}

#[test]
fn unicode_around_a_valid_command_still_works() {
    let r = ok("«Move the gripper to the orange cube» — then to the black box 🙂").response;
    assert_eq!(waypoint_labels(&r), ["orange cube", "black box"]);
    let r = ok("raise the G1\u{2019}s left hand to the bottle").response;
    assert_eq!(r.plan.target_robot, "g1");
}

/// A small deterministic generator (no `rand` dependency): word salad from the lexicon and
/// the scene, every result an error or a loadable response.
#[test]
fn word_salad_never_panics_and_every_answer_loads() {
    let scene = default_scene();
    let words = [
        "move", "the", "gripper", "to", "orange", "cube", "then", "black", "box", "drive", "scout",
        "raise", "g1", "left", "hand", "bottle", "put", "on", "other", "table", "a", "b", "from",
        "it", "and", "push", "kuka", "big", "arm", "small", "milk", "of", ",", ".", "with", "up",
        "pick", "one", "object", "fly", "3", "nan", "side", "floor", "hammer",
    ];
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut understood = 0;
    for _ in 0..3000 {
        let n = 1 + (next() % 12) as usize;
        let cmd: Vec<&str> = (0..n)
            .map(|_| words[(next() % words.len() as u64) as usize])
            .collect();
        let cmd = cmd.join(" ");
        match run_on(&scene, &cmd) {
            Ok(i) => {
                understood += 1;
                let text = json(&i.response);
                let back: VlmResponse = orcestra_plan::io::from_json_str(&text, "<salad>")
                    .unwrap_or_else(|e| panic!("{cmd}: {e}"));
                assert_eq!(back, i.response);
            }
            Err(InterpretError::NotUnderstood { reason, .. }) => assert!(!reason.is_empty()),
            Err(e) => panic!("{cmd}: {e}"),
        }
    }
    assert!(understood > 0);
}

#[test]
fn unusable_scene_numbers_are_their_own_error() {
    let mut scene = default_scene();
    scene.objects[0].world_from_object.translation.vector.x = f64::NAN;
    match run_on(&scene, "move the gripper to the orange cube") {
        Err(InterpretError::InvalidScene { reason }) => assert!(reason.contains("orange cube")),
        other => panic!("{other:?}"),
    }
}
