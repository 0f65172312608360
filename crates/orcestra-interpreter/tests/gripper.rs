//! Pick, place and relocate with gripper actions and spatial relations on the pick-and-place
//! scene (a parallel gripper on the UR3, a vacuum plate on the KR 600): intents, waypoint
//! targets and gripper actions field by field; the tool-less default scene keeps its
//! relocation path and says why; relation frames, distances, unknown and ambiguous
//! references, and placing with nothing held.

mod common;

use common::*;
use orcestra_interpreter::{LIFT_OFFSET, PRE_GRASP_OFFSET};
use orcestra_plan::{
    GripperAction, IntentAction, ProposedWaypoint, RelationTarget, Scene, SpatialRelation,
    VlmResponse, WaypointTarget, pick_place_scene,
};

/// What the release waypoint of a row names.
#[derive(Debug, Clone, Copy)]
enum Dest {
    /// A table by id.
    Surface(&'static str),
    /// A relation to a reference object's label, with the gap.
    Rel(SpatialRelation, &'static str, Option<f64>),
}

use SpatialRelation::{Behind, InFrontOf, LeftOf, NextTo, On, RightOf};

/// `(command, robot, carried object, destination)`: relocations on the pick-and-place scene.
const RELOCATIONS: &[(&str, &str, &str, Dest)] = &[
    (
        "move the orange cube to table b",
        "ur3",
        "orange cube",
        Dest::Surface("table_b"),
    ),
    (
        "move the bottle to the other table",
        "ur3",
        "bottle of milk",
        Dest::Surface("table_b"),
    ),
    (
        "put the cube in the black box",
        "ur3",
        "orange cube",
        Dest::Rel(On, "black box", None),
    ),
    (
        "put the cube into the black box",
        "ur3",
        "orange cube",
        Dest::Rel(On, "black box", None),
    ),
    (
        "move the cube on the black box",
        "ur3",
        "orange cube",
        Dest::Rel(On, "black box", None),
    ),
    (
        "put the red ball onto the yellow box",
        "ur3",
        "red ball",
        Dest::Rel(On, "yellow box", None),
    ),
    (
        "put the red ball left of the blue cup",
        "ur3",
        "red ball",
        Dest::Rel(LeftOf, "blue cup", None),
    ),
    (
        "put the red ball to the right of the blue cup",
        "ur3",
        "red ball",
        Dest::Rel(RightOf, "blue cup", None),
    ),
    (
        "put the hammer in front of the black box",
        "ur3",
        "hammer",
        Dest::Rel(InFrontOf, "black box", None),
    ),
    (
        "carry the hammer behind the bottle",
        "ur3",
        "hammer",
        Dest::Rel(Behind, "bottle of milk", None),
    ),
    (
        "put the green cube next to the yellow box",
        "ur3",
        "green cube",
        Dest::Rel(NextTo, "yellow box", None),
    ),
    (
        "put the orange cube beside the hammer",
        "ur3",
        "orange cube",
        Dest::Rel(NextTo, "hammer", None),
    ),
    (
        "put the orange cube by the hammer",
        "ur3",
        "orange cube",
        Dest::Rel(NextTo, "hammer", None),
    ),
    (
        "place the cube 10 cm from the black box",
        "ur3",
        "orange cube",
        Dest::Rel(NextTo, "black box", Some(0.1)),
    ),
    (
        "put the blue crate on stand b",
        "kr600",
        "blue crate",
        Dest::Surface("stand_b"),
    ),
];

/// `(command, gap in metres)`: every way of saying a distance.
const DISTANCES: &[(&str, f64)] = &[
    ("place the orange cube 10 cm from the black box", 0.10),
    ("place the orange cube 0.1 m from the black box", 0.10),
    ("place the orange cube 100 mm from the black box", 0.10),
    (
        "place the orange cube 5 centimetres from the black box",
        0.05,
    ),
    ("place the orange cube 15cm away from the black box", 0.15),
    (
        "place the orange cube five centimeters from the black box",
        0.05,
    ),
];

/// The label a waypoint target names (through its grounding when it has one).
fn named(r: &VlmResponse, target: &WaypointTarget) -> String {
    match target {
        WaypointTarget::Grounding(id) => r
            .grounding(id)
            .map_or_else(|| format!("missing {id}"), |g| g.label.clone()),
        WaypointTarget::Object(label) => label.clone(),
        other => format!("{other:?}"),
    }
}

fn grasp(label: &str) -> Option<GripperAction> {
    Some(GripperAction::Grasp {
        object: label.to_owned(),
    })
}

fn expected_target(d: Dest) -> WaypointTarget {
    match d {
        Dest::Surface(id) => WaypointTarget::Surface(id.to_owned()),
        Dest::Rel(relation, reference, distance_m) => WaypointTarget::Relation(RelationTarget {
            relation,
            reference: reference.to_owned(),
            distance_m,
        }),
    }
}

/// Asserts a release waypoint at `dest` and the reference's grounding (all references of
/// these rows are in the camera view).
fn assert_release(r: &VlmResponse, w: &ProposedWaypoint, dest: Dest, cmd: &str) {
    assert_release_blind(w, dest, cmd);
    if let Dest::Rel(_, reference, _) = dest {
        assert!(
            r.groundings.iter().any(|g| g.label == reference),
            "{cmd}: no grounding of {reference}: {:?}",
            r.groundings
        );
    }
}

/// Asserts a release waypoint at `dest` (no camera: no groundings to check).
fn assert_release_blind(w: &ProposedWaypoint, dest: Dest, cmd: &str) {
    assert_eq!(w.target, expected_target(dest), "{cmd}");
    assert_eq!(w.gripper, Some(GripperAction::Release), "{cmd}");
    assert_eq!(w.offset, None, "{cmd}");
}

fn holding(scene: &Scene, robot: &str, label: &str) -> Scene {
    let mut s = scene.clone();
    for r in &mut s.robots {
        if r.id == robot {
            r.holding = Some(label.to_owned());
        }
    }
    s
}

#[test]
fn relocations_with_a_gripper_grasp_then_release_at_the_destination() {
    let scene = pick_place_scene();
    for &(cmd, robot, object, dest) in RELOCATIONS {
        let r = ok_on(&scene, cmd).response;
        assert_eq!(r.intent.action, IntentAction::Relocate, "{cmd}");
        assert_eq!(r.plan.target_robot, robot, "{cmd}");
        let w = &r.plan.waypoints;
        assert_eq!(w.len(), 2, "{cmd}: {w:?}");
        assert_eq!(named(&r, &w[0].target), object, "{cmd}");
        assert!(
            matches!(
                w[0].target,
                WaypointTarget::Grounding(_) | WaypointTarget::Object(_)
            ),
            "{cmd}"
        );
        assert_eq!(w[0].gripper, grasp(object), "{cmd}");
        assert_eq!(w[0].offset, None, "{cmd}");
        assert_release(&r, &w[1], dest, cmd);
        assert!(
            r.diagnostics.text.contains("gripper: "),
            "{cmd}: {}",
            r.diagnostics.text
        );
    }
}

#[test]
fn the_first_grounding_is_the_carried_object_and_the_second_the_reference() {
    let r = ok_on(&pick_place_scene(), "put the red ball left of the blue cup").response;
    let labels: Vec<(&str, &str)> = r
        .groundings
        .iter()
        .map(|g| (g.id.as_str(), g.label.as_str()))
        .collect();
    assert_eq!(labels, [("g1", "red ball"), ("g2", "blue cup")]);
    assert_eq!(
        r.plan.waypoints[0].target,
        WaypointTarget::Grounding("g1".into())
    );
    assert!(r.groundings.iter().all(|g| g.confidence >= 0.9));
    assert_eq!(
        r.intent.summary,
        "ur3: carry red ball from table_a left of blue cup"
    );
}

#[test]
fn pick_up_is_one_grasp_waypoint() {
    let scene = pick_place_scene();
    for (cmd, object) in [
        ("pick up the orange cube", "orange cube"),
        ("grab the bottle", "bottle of milk"),
        ("grasp the hammer", "hammer"),
    ] {
        let r = ok_on(&scene, cmd).response;
        assert_eq!(r.intent.action, IntentAction::Pick, "{cmd}");
        assert_eq!(r.plan.target_robot, "ur3", "{cmd}");
        assert_eq!(r.plan.waypoints.len(), 1, "{cmd}");
        let w = &r.plan.waypoints[0];
        assert_eq!(w.target, WaypointTarget::Grounding("g1".into()), "{cmd}");
        assert_eq!(r.groundings[0].label, object, "{cmd}");
        assert_eq!(w.gripper, grasp(object), "{cmd}");
        assert_eq!(w.offset, None, "{cmd}");
    }
}

#[test]
fn placing_what_the_robot_holds_is_one_release_waypoint() {
    let scene = holding(&pick_place_scene(), "ur3", "orange cube");
    let rows = [
        ("put it down on table b", Dest::Surface("table_b")),
        ("place the cube on table b", Dest::Surface("table_b")),
        (
            "put the orange cube on the other table",
            Dest::Surface("table_b"),
        ),
        (
            "drop it left of the cup",
            Dest::Rel(LeftOf, "blue cup", None),
        ),
        (
            "set it down 5 cm behind the hammer",
            Dest::Rel(Behind, "hammer", Some(0.05)),
        ),
    ];
    for (cmd, dest) in rows {
        let r = ok_on(&scene, cmd).response;
        assert_eq!(r.intent.action, IntentAction::Place, "{cmd}");
        assert_eq!(r.plan.target_robot, "ur3", "{cmd}");
        assert_eq!(r.plan.waypoints.len(), 1, "{cmd}: {:?}", r.plan.waypoints);
        assert_release(&r, &r.plan.waypoints[0], dest, cmd);
        assert!(
            r.intent.summary.starts_with("ur3: put orange cube down "),
            "{cmd}: {}",
            r.intent.summary
        );
        assert!(
            !r.groundings.iter().any(|g| g.label == "orange cube"),
            "{cmd}"
        );
    }
    // The held object is the one named, even when the robot is named too.
    let r = ok_on(&scene, "ur3, put it on the black box").response;
    assert_eq!(r.intent.action, IntentAction::Place);
    assert_release(
        &r,
        &r.plan.waypoints[0],
        Dest::Rel(On, "black box", None),
        "named",
    );
    // Another object than the held one is still a relocation.
    let r = ok_on(&scene, "move the red ball to table b").response;
    assert_eq!(r.intent.action, IntentAction::Relocate);
    assert_eq!(r.plan.waypoints.len(), 2);
}

#[test]
fn placing_with_nothing_held_or_without_a_gripper_is_not_understood() {
    for cmd in ["put it down on table b", "drop it left of the cup"] {
        let why = reason_on(&pick_place_scene(), cmd);
        assert!(why.contains("nothing is held"), "{cmd}: {why}");
        assert!(why.contains("holding"), "{cmd}: {why}");
    }
    let why = reason_on(
        &holding(&default_scene(), "ur3", "orange cube"),
        "put it down on table b",
    );
    assert!(why.contains("ur3 has no gripper"), "{why}");
    // Two robots holding: which one?
    let both = holding(
        &holding(&pick_place_scene(), "ur3", "orange cube"),
        "kr600",
        "blue crate",
    );
    let why = reason_on(&both, "put it down on stand b");
    assert!(
        why.contains("ur3 holds orange cube") && why.contains("kr600 holds blue crate"),
        "{why}"
    );
    let r = ok_on(&both, "kr600, put it down on stand b").response;
    assert_eq!(r.plan.target_robot, "kr600");
    assert_eq!(r.intent.action, IntentAction::Place);
}

#[test]
fn without_a_tool_relocation_keeps_its_path_and_says_why() {
    let cmd = "move the orange cube from table a to table b";
    let r = ok_on(&default_scene(), cmd).response;
    assert_eq!(r.intent.action, IntentAction::Relocate);
    let w = &r.plan.waypoints;
    assert_eq!(w.len(), 5);
    let g = WaypointTarget::Grounding("g1".into());
    let offsets: Vec<_> = w[..3].iter().map(|w| (&w.target, w.offset)).collect();
    assert_eq!(
        offsets,
        [
            (&g, Some(PRE_GRASP_OFFSET)),
            (&g, None),
            (&g, Some(LIFT_OFFSET))
        ]
    );
    assert!(w.iter().all(|w| w.gripper.is_none()));
    let (above, place) = (metric(&r, 3), metric(&r, 4));
    assert!((above[2] - place[2] - LIFT_OFFSET[2]).abs() < 1e-9);
    assert_eq!(
        r.intent.summary,
        "ur3: carry orange cube from table_a to table_b"
    );
    assert!(
        r.diagnostics.text.lines().any(|l| l
            == "ur3 has no gripper (scene `tool`): the tool goes over the object and over the destination; the object stays where it is"),
        "{}",
        r.diagnostics.text
    );
    // The same scene with the tools removed gives the same plan as the default scene.
    let mut bare = pick_place_scene();
    bare.robots.iter_mut().for_each(|r| r.tool = None);
    assert_eq!(ok_on(&bare, cmd).response.plan, r.plan);
    // Pick without a tool keeps its approach, grasp point and lift (the benchmark's "pick
    // up" commands), also with the line.
    let r = ok_on(&default_scene(), "pick up the green cube").response;
    assert_eq!(r.plan.waypoints.len(), 3);
    assert!(r.diagnostics.text.contains("ur3 has no gripper"));
    // Relations beyond on/next to need the gripper.
    let why = reason_on(&default_scene(), "put the red ball left of the blue cup");
    assert!(
        why.contains("needs a gripper") && why.contains("ur3"),
        "{why}"
    );
}

#[test]
fn relation_frames_are_the_camera_view_or_the_robot_base() {
    let cmd = "put the red ball left of the blue cup";
    let scene = pick_place_scene();
    assert!(scene.camera.is_some());
    let text = ok_on(&scene, cmd).response.diagnostics.text;
    assert!(
        text.lines()
            .any(|l| l == "relations from the operator's view (scene camera)"),
        "{text}"
    );
    assert!(!text.contains("base frame"));
    let mut blind = scene.clone();
    blind.camera = None;
    let r = ok_on(&blind, cmd).response;
    let text = &r.diagnostics.text;
    assert!(
        text.lines()
            .any(|l| l == "relations in ur3's base frame (no camera)"),
        "{text}"
    );
    assert!(r.groundings.is_empty());
    assert_eq!(
        r.plan.waypoints[0].target,
        WaypointTarget::Object("red ball".into())
    );
    assert_release_blind(
        &r.plan.waypoints[1],
        Dest::Rel(LeftOf, "blue cup", None),
        cmd,
    );
    // A table destination is no relation: no frame line.
    let text = ok_on(&scene, "move the orange cube to table b")
        .response
        .diagnostics
        .text;
    assert!(!text.contains("relations "), "{text}");
}

#[test]
fn distances_parse_in_any_unit() {
    let scene = pick_place_scene();
    for &(cmd, gap) in DISTANCES {
        let r = ok_on(&scene, cmd).response;
        match &r.plan.waypoints[1].target {
            WaypointTarget::Relation(t) => {
                assert_eq!(t.relation, NextTo, "{cmd}");
                assert_eq!(t.reference, "black box", "{cmd}");
                let got = t.distance_m.unwrap_or(f64::NAN);
                assert!((got - gap).abs() < 1e-12, "{cmd}: {got}");
            }
            other => panic!("{cmd}: {other:?}"),
        }
    }
    let r = ok_on(&scene, "put the red ball 5 cm left of the blue cup").response;
    assert_release(
        &r,
        &r.plan.waypoints[1],
        Dest::Rel(LeftOf, "blue cup", Some(0.05)),
        "left",
    );
    // "on" ignores a distance; gaps beyond a metre and numbers without a relation are refused.
    let why = reason_on(&scene, "place the orange cube 5 m from the black box");
    assert!(why.contains("gap of 5 m"), "{why}");
    let why = reason_on(&scene, "move the orange cube 5 cm up");
    assert!(why.contains("numbers"), "{why}");
}

#[test]
fn unknown_and_ambiguous_references_name_the_candidates() {
    let scene = pick_place_scene();
    let why = reason_on(&scene, "put the orange cube next to the unicorn");
    assert!(
        why.contains("unicorn") && why.contains("black box"),
        "{why}"
    );
    // In view but ambiguous: grounded with κ ≤ 0.5 (validation rejects it), rivals named.
    let r = ok_on(&scene, "put the orange cube right of the box").response;
    let g2 = &r.groundings[1];
    assert_eq!(g2.label, "black box");
    assert!(g2.confidence <= 0.5, "{}", g2.confidence);
    assert!(
        r.diagnostics
            .text
            .contains("equally likely: yellow box, cardboard box"),
        "{}",
        r.diagnostics.text
    );
    // Out of view and ambiguous: not understood, with both crates named.
    let why = reason_on(&scene, "put the orange cube next to the crate");
    assert!(
        why.contains("large crate") && why.contains("blue crate"),
        "{why}"
    );
    // The carried object is never its own reference.
    let why = reason_on(&scene, "put the hammer next to the hammer");
    assert!(why.contains("hammer"), "{why}");
}

#[test]
fn sequences_merge_pick_and_place_and_chain_relocations() {
    let scene = pick_place_scene();
    let r = ok_on(&scene, "pick up the orange cube and put it on table b").response;
    assert_eq!(r.intent.action, IntentAction::Relocate);
    assert_eq!(r.plan.waypoints.len(), 2);
    assert_eq!(r.plan.waypoints[0].gripper, grasp("orange cube"));
    assert_release(&r, &r.plan.waypoints[1], Dest::Surface("table_b"), "merge");
    let r = ok_on(
        &scene,
        "pick up the orange cube, then put it left of the cup",
    )
    .response;
    assert_eq!(r.plan.waypoints.len(), 2);
    assert_release(
        &r,
        &r.plan.waypoints[1],
        Dest::Rel(LeftOf, "blue cup", None),
        "then",
    );
    let r = ok_on(&scene, "put the orange cube and the red ball on table b").response;
    let actions: Vec<(String, Option<&str>)> = r
        .plan
        .waypoints
        .iter()
        .map(|w| {
            (
                named_or_surface(&r, &w.target),
                w.gripper.as_ref().map(|g| g.name()),
            )
        })
        .collect();
    assert_eq!(
        actions,
        [
            ("orange cube".to_owned(), Some("grasp")),
            ("table_b".to_owned(), Some("release")),
            ("red ball".to_owned(), Some("grasp")),
            ("table_b".to_owned(), Some("release")),
        ]
    );
    // Motion with a relation word is still a plain approach (no gripper).
    let r = ok_on(&scene, "move the gripper to the left of the hammer").response;
    assert_eq!(r.intent.action, IntentAction::MoveTo);
    assert_eq!(waypoint_labels(&r), ["hammer"]);
    assert!(r.plan.waypoints.iter().all(|w| w.gripper.is_none()));
}

fn named_or_surface(r: &VlmResponse, target: &WaypointTarget) -> String {
    match target {
        WaypointTarget::Surface(id) => id.clone(),
        other => named(r, other),
    }
}

#[test]
fn relocations_prefer_a_robot_with_a_tool_that_reaches() {
    // A second UR3 with the gripper where the first stands; the first loses its gripper.
    let mut scene = pick_place_scene();
    let mut twin = scene.robots[0].clone();
    twin.id = "ur3_twin".into();
    scene.robots[0].tool = None;
    scene.robots.push(twin);
    let r = ok_on(&scene, "move the orange cube to table b").response;
    assert_eq!(r.plan.target_robot, "ur3_twin");
    assert_eq!(r.plan.waypoints.len(), 2);
    let r = ok_on(&scene, "pick up the red ball").response;
    assert_eq!(r.plan.target_robot, "ur3_twin");
    assert_eq!(r.intent.action, IntentAction::Pick);
    // Motion has no preference: the tie goes to the first in the scene.
    let r = ok_on(&scene, "move the gripper to the orange cube").response;
    assert_eq!(r.plan.target_robot, "ur3");
    // The crate is beyond both UR3s: the KR 600 with its vacuum plate carries it.
    let r = ok_on(&scene, "put the blue crate on stand b").response;
    assert_eq!(r.plan.target_robot, "kr600");
    // Naming the robot without a tool keeps the tool-less path.
    let r = ok_on(&scene, "ur3, move the orange cube to table b").response;
    assert_eq!(r.plan.target_robot, "ur3");
    assert_eq!(r.plan.waypoints.len(), 5);
}
