//! The seed's command families on the default scene: plan kind, target robot, waypoints in
//! order, labels and κ ranges; robot naming and inference; colour, size and alias matching;
//! the benchmark command list.

mod common;

use common::*;
use orcestra_interpreter::{
    APPROACH_OFFSET, LIFT_OFFSET, PRE_GRASP_OFFSET, REACH_OFFSET, benchmark_commands,
};
use orcestra_plan::{Hand, IntentAction, ObjectCategory, PlanKind, WaypointTarget};

#[test]
fn gripper_to_orange_cube_then_black_box() {
    let i = ok("move the gripper to the orange cube, then to the black box");
    let r = &i.response;
    assert_eq!(r.intent.action, IntentAction::MoveTo);
    assert_eq!(r.plan.kind, PlanKind::ArmTcpPath);
    assert_eq!(r.plan.target_robot, "ur3");
    assert_eq!(waypoint_labels(r), ["orange cube", "black box"]);
    assert_eq!(
        r.plan.waypoints[0].target,
        WaypointTarget::Grounding("g1".into())
    );
    assert_eq!(
        r.plan.waypoints[1].target,
        WaypointTarget::Grounding("g2".into())
    );
    assert!(
        r.plan
            .waypoints
            .iter()
            .all(|w| w.offset == Some(APPROACH_OFFSET))
    );
    assert!(
        r.groundings.iter().all(|g| g.confidence >= 0.9),
        "{:?}",
        r.groundings
    );
    assert!(!r.plan.contact_allowed);
    assert_eq!(r.plan.hand, None);
    assert_eq!(
        r.intent.summary,
        "ur3: move the tool to orange cube, then black box"
    );
}

#[test]
fn gripper_to_bottle_of_milk_then_hammer() {
    let r = ok("move the gripper to the bottle of milk, then to the hammer").response;
    assert_eq!(r.plan.target_robot, "ur3");
    assert_eq!(waypoint_labels(&r), ["bottle of milk", "hammer"]);
    assert!(r.groundings.iter().all(|g| g.confidence >= 0.9));
    let milk = ok("move the gripper to the milk").response;
    assert_eq!(waypoint_labels(&milk), ["bottle of milk"]);
    assert!(
        (0.8..0.9).contains(&milk.groundings[0].confidence),
        "alias κ"
    );
}

#[test]
fn object_from_one_table_to_the_other_is_an_ambiguous_relocation() {
    let scene = default_scene();
    let i = ok("move the object from one table to the other");
    let r = &i.response;
    assert_eq!(r.intent.action, IntentAction::Relocate);
    assert_eq!(r.plan.kind, PlanKind::ArmTcpPath);
    assert_eq!(r.plan.target_robot, "ur3");
    assert_eq!(r.plan.waypoints.len(), 5);
    // Many objects stand on the tables: the nearest is chosen, with κ below τ = 0.5.
    assert_eq!(r.groundings.len(), 1);
    assert!(
        r.groundings[0].confidence < 0.5,
        "{}",
        r.groundings[0].confidence
    );
    assert!(!i.references[0].alternatives.is_empty());
    assert!(
        r.diagnostics.text.contains("ambiguous"),
        "{}",
        r.diagnostics.text
    );
    // The object's table is the source; the place point is over a different table.
    let src = scene
        .objects
        .iter()
        .find(|o| o.label == r.groundings[0].label)
        .unwrap();
    let c = src.world_from_object.translation.vector;
    let place = metric(r, 4);
    let on_src = scene
        .surfaces
        .iter()
        .find(|s| s.contains_xy(c.x, c.y))
        .unwrap();
    let on_dst = scene
        .surfaces
        .iter()
        .find(|s| s.contains_xy(place[0], place[1]))
        .unwrap();
    assert_ne!(on_src.id, on_dst.id);
    assert!(place[2] > on_dst.height);
}

#[test]
fn named_relocation_approaches_grasps_lifts_and_places_above_the_destination() {
    let scene = default_scene();
    let r = ok("move the orange cube from table a to table b").response;
    assert_eq!(r.intent.action, IntentAction::Relocate);
    assert_eq!(r.plan.target_robot, "ur3");
    assert_eq!(r.groundings.len(), 1);
    assert_eq!(r.groundings[0].label, "orange cube");
    assert!(r.groundings[0].confidence >= 0.9);
    let w = &r.plan.waypoints;
    assert_eq!(w.len(), 5);
    let g = WaypointTarget::Grounding("g1".into());
    assert_eq!((&w[0].target, w[0].offset), (&g, Some(PRE_GRASP_OFFSET)));
    assert_eq!((&w[1].target, w[1].offset), (&g, None));
    assert_eq!((&w[2].target, w[2].offset), (&g, Some(LIFT_OFFSET)));
    let (above, place) = (metric(&r, 3), metric(&r, 4));
    let table_b = scene.surfaces.iter().find(|s| s.id == "table_b").unwrap();
    assert!(table_b.contains_xy(place[0], place[1]));
    assert_eq!((above[0], above[1]), (place[0], place[1]));
    assert!((above[2] - place[2] - LIFT_OFFSET[2]).abs() < 1e-9);
    // TCP at the cube's top while its bottom clears the table by 1 cm: 0.75 + 0.05 + 0.01.
    assert!((place[2] - 0.81).abs() < 1e-6, "{place:?}");
    // The spot keeps clear of what already stands on table b.
    for o in scene.objects.iter().filter(|o| o.label != "orange cube") {
        let c = o.world_from_object.translation.vector;
        if table_b.contains_xy(c.x, c.y) {
            let d = ((c.x - place[0]).powi(2) + (c.y - place[1]).powi(2)).sqrt();
            assert!(d > 0.06, "{} too close ({d})", o.label);
        }
    }
}

#[test]
fn put_on_the_other_table_and_pick_and_place_merge() {
    let scene = default_scene();
    let table_b = scene.surfaces.iter().find(|s| s.id == "table_b").unwrap();
    for cmd in [
        "put the red ball on the other table",
        "pick up the red ball and put it on table b",
        "Pick up the red ball, then place it onto table b.",
    ] {
        let r = ok(cmd).response;
        assert_eq!(r.intent.action, IntentAction::Relocate, "{cmd}");
        assert_eq!(r.plan.waypoints.len(), 5, "{cmd}");
        assert_eq!(r.groundings[0].label, "red ball");
        let p = metric(&r, 4);
        assert!(table_b.contains_xy(p[0], p[1]), "{cmd}: {p:?}");
    }
}

#[test]
fn two_relocations_place_apart() {
    let r = ok("put the orange cube and the red ball on table b").response;
    assert_eq!(r.plan.waypoints.len(), 10);
    let (a, b) = (metric(&r, 4), metric(&r, 9));
    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    assert!(d > 0.035 + 0.03 + 0.03, "{a:?} {b:?}");
}

#[test]
fn drive_scout_to_the_box_stops_short_on_the_floor() {
    let scene = default_scene();
    let i = ok("drive the scout to the box");
    let r = &i.response;
    assert_eq!(r.intent.action, IntentAction::DriveTo);
    assert_eq!(r.plan.kind, PlanKind::BaseRoute);
    assert_eq!(r.plan.target_robot, "scout");
    assert_eq!(r.plan.waypoints.len(), 1);
    assert_eq!(i.references.len(), 1);
    assert_eq!(i.references[0].label, "cardboard box");
    let k = i.references[0].confidence;
    assert!(k > 0.5 && k < 0.85, "context-resolved ambiguity: {k}");
    let boxc = scene
        .objects
        .iter()
        .find(|o| o.label == "cardboard box")
        .unwrap();
    // The goal is a grounded reference: the box, offset from its grasp point to the floor.
    let w = &r.plan.waypoints[0];
    assert_eq!(w.target, WaypointTarget::Object("cardboard box".into()));
    let gp = boxc.world_grasp_point();
    let o = w.offset.expect("an offset to the stop point");
    let goal = [gp.x + o[0], gp.y + o[1], gp.z + o[2]];
    assert!((goal[2] - scene.floor.height).abs() < 1e-4);
    let b = boxc.world_from_object.translation.vector;
    let s = scene
        .robot("scout")
        .unwrap()
        .world_from_base
        .translation
        .vector;
    // On the segment from the scout to the box, short of the box by more than half a scout.
    let (dx, dy) = (b.x - s.x, b.y - s.y);
    let cross = dx * (goal[1] - s.y) - dy * (goal[0] - s.x);
    assert!(cross.abs() < 1e-3, "on the line");
    let to_box = ((b.x - goal[0]).powi(2) + (b.y - goal[1]).powi(2)).sqrt();
    assert!(to_box > 0.25 + 0.465, "{to_box}");
    assert!(to_box < (dx * dx + dy * dy).sqrt());
}

#[test]
fn raise_g1_left_hand_to_the_bottle() {
    let i = ok("raise the G1's left hand to the bottle");
    let r = &i.response;
    assert_eq!(r.intent.action, IntentAction::Reach);
    assert_eq!(r.plan.kind, PlanKind::HumanoidReach);
    assert_eq!(r.plan.target_robot, "g1");
    assert_eq!(r.plan.hand, Some(Hand::Left));
    assert_eq!(waypoint_labels(r), ["water bottle"]);
    assert_eq!(r.plan.waypoints[0].offset, Some(REACH_OFFSET));
    let k = r.groundings[0].confidence;
    assert!(
        k > 0.5 && k <= 0.85,
        "nearest bottle, ambiguity resolved: {k}"
    );
    let right = ok("raise the right hand of the humanoid to the water bottle").response;
    assert_eq!(right.plan.hand, Some(Hand::Right));
    assert!(right.groundings[0].confidence >= 0.9);
}

#[test]
fn robots_named_by_id_catalogue_name_or_body() {
    for (cmd, robot, kind) in [
        (
            "move the kuka to the steel drum",
            "kr600",
            PlanKind::ArmTcpPath,
        ),
        ("move the kr600 to the crate", "kr600", PlanKind::ArmTcpPath),
        (
            "move the big arm to the large crate",
            "kr600",
            PlanKind::ArmTcpPath,
        ),
        ("move the ur to the hammer", "ur3", PlanKind::ArmTcpPath),
        ("move the UR3 to the hammer", "ur3", PlanKind::ArmTcpPath),
        ("move the robot to the hammer", "ur3", PlanKind::ArmTcpPath),
        ("go to the black box", "ur3", PlanKind::ArmTcpPath),
        ("drive to the cone", "scout", PlanKind::BaseRoute),
        ("move the scout to the cone", "scout", PlanKind::BaseRoute),
        (
            "the mobile base should drive to the drum",
            "scout",
            PlanKind::BaseRoute,
        ),
        (
            "move the humanoid's hand to the water bottle",
            "g1",
            PlanKind::HumanoidReach,
        ),
        (
            "scout, drive to the traffic cone",
            "scout",
            PlanKind::BaseRoute,
        ),
    ] {
        let r = ok(cmd).response;
        assert_eq!(
            (r.plan.target_robot.as_str(), r.plan.kind),
            (robot, kind),
            "{cmd}"
        );
    }
}

#[test]
fn colour_size_alias_and_synonyms_pick_the_right_object() {
    for (cmd, label) in [
        ("move the gripper to the blue bottle", "water bottle"),
        ("move the gripper to the white bottle", "bottle of milk"),
        ("move the gripper to the small box", "black box"),
        ("drive the scout to the large box", "cardboard box"),
        ("move the gripper to the orange block", "orange cube"),
        ("move the gripper to the red sphere", "red ball"),
        ("move the gripper to the yellow tool", "screwdriver"),
        ("move the gripper to the red hand tool", "hammer"),
        ("move the gripper to the mug", "blue cup"),
        ("drive the scout to the grey barrel", "steel drum"),
    ] {
        let i = ok(cmd);
        assert_eq!(i.references[0].label, label, "{cmd}");
        assert!(
            i.references[0].confidence >= 0.6,
            "{cmd}: {}",
            i.references[0].confidence
        );
    }
}

#[test]
fn confidence_follows_match_quality() {
    let k = |cmd: &str| ok(cmd).references[0].confidence;
    let label = k("move the gripper to the orange cube");
    let alias = k("move the gripper to the milk");
    let colour_noun = k("move the gripper to the blue bottle");
    assert!((label - 0.95).abs() < 1e-9);
    assert!((alias - 0.85).abs() < 1e-9);
    assert!(colour_noun < alias && colour_noun > 0.5);
}

#[test]
fn ambiguity_lowers_confidence_below_tau() {
    for cmd in [
        "move the gripper to the cube",
        "move the gripper to the box",
        "move the gripper to the tool",
    ] {
        let i = ok(cmd);
        assert!(
            i.references[0].confidence <= 0.5,
            "{cmd}: {}",
            i.references[0].confidence
        );
        assert!(!i.references[0].alternatives.is_empty(), "{cmd}");
        assert!(i.response.diagnostics.text.contains("ambiguous"), "{cmd}");
    }
    // The same word, disambiguated by the robot's context, stays above τ but below alias κ.
    let scout = ok("drive the scout to the box").references[0].confidence;
    assert!(scout > 0.5 && scout < 0.85);
    // Source table restricts the candidates: the only cube on table b.
    let i = ok("put the cube from table b on table a");
    assert_eq!(i.references[0].label, "green cube");
    assert!(i.references[0].confidence >= 0.85);
}

#[test]
fn sequences_accept_every_separator() {
    for cmd in [
        "move the gripper to the orange cube, then to the black box",
        "move the gripper to the orange cube and then to the black box",
        "move the gripper to the orange cube; after that to the black box",
        "Move the gripper to the orange cube. Then to the black box!",
        "MOVE THE GRIPPER TO THE ORANGE CUBE THEN THE BLACK BOX",
        "please move the gripper to the orange cube and the black box",
        "first move the gripper to the orange cube, afterwards to the black box",
    ] {
        let r = ok(cmd).response;
        assert_eq!(waypoint_labels(&r), ["orange cube", "black box"], "{cmd}");
    }
    let r = ok("drive the scout to the box, then to the cone").response;
    assert_eq!(r.plan.waypoints.len(), 2);
}

#[test]
fn contact_verbs_set_contact_allowed() {
    for cmd in [
        "touch the red ball",
        "push the orange cube",
        "hit the hammer with the gripper",
        "knock over the bottle of milk",
    ] {
        let r = ok(cmd).response;
        assert!(r.plan.contact_allowed, "{cmd}");
        assert!(r.diagnostics.text.contains("contact"), "{cmd}");
    }
    assert!(
        !ok("move the gripper to the red ball")
            .response
            .plan
            .contact_allowed
    );
}

#[test]
fn tables_as_targets() {
    let scene = default_scene();
    let r = ok("move the gripper to table b").response;
    let p = metric(&r, 0);
    let b = scene.surfaces.iter().find(|s| s.id == "table_b").unwrap();
    assert!(b.contains_xy(p[0], p[1]) && p[2] > b.height);
    let d = ok("drive the scout to table a").response;
    let g = metric(&d, 0);
    let a = scene.surfaces.iter().find(|s| s.id == "table_a").unwrap();
    assert!(!a.contains_xy(g[0], g[1]));
}

#[test]
fn benchmark_commands_work_on_the_default_scene() {
    let list = benchmark_commands();
    for cat in [
        ObjectCategory::SimpleGeometric,
        ObjectCategory::Everyday,
        ObjectCategory::Unconventional,
        ObjectCategory::Large,
    ] {
        assert_eq!(
            list.iter().filter(|(c, _, _)| *c == cat).count(),
            20,
            "{cat:?}"
        );
    }
    let scene = default_scene();
    for (cat, cmd, label) in list {
        let i = ok_on(&scene, cmd);
        let first = &i.references[0];
        assert_eq!(first.label, label, "{cmd}");
        assert!(first.confidence >= 0.5, "{cmd}: κ {}", first.confidence);
        let obj = scene.objects.iter().find(|o| o.label == label).unwrap();
        assert_eq!(obj.category, Some(cat), "{cmd}: category of {label}");
        if let Some(g) = i.response.groundings.first() {
            assert_eq!(g.label, label, "{cmd}");
        }
    }
}

#[test]
fn the_object_with_one_candidate_is_confident() {
    let mut scene = default_scene();
    // Only the orange cube stays on a table; the floor objects remain.
    scene
        .objects
        .retain(|o| o.label == "orange cube" || o.world_from_object.translation.vector.z < 0.5);
    let i = ok_on(&scene, "move the object from one table to the other");
    assert_eq!(i.references[0].label, "orange cube");
    assert!((i.references[0].confidence - 0.9).abs() < 1e-9);
    assert_eq!(i.response.plan.waypoints.len(), 5);
}

#[test]
fn an_object_carried_twice_is_picked_where_it_was_put() {
    let r = ok("move the orange cube to table b, then to table a").response;
    assert_eq!(r.plan.waypoints.len(), 10);
    let first_place = metric(&r, 4);
    let regrasp = metric(&r, 6);
    assert_eq!((regrasp[0], regrasp[1]), (first_place[0], first_place[1]));
    assert!((regrasp[2] - first_place[2]).abs() < 1e-9);
    assert!(matches!(
        r.plan.waypoints[5].target,
        WaypointTarget::Metric(_)
    ));
    assert_eq!(r.groundings.len(), 1);
}

#[test]
fn one_command_moves_one_robot() {
    for cmd in [
        "move the gripper to the orange cube, then drive the scout to the box",
        "move the gripper to the hammer with the scout",
        "move the ur3 and the kuka to the hammer",
    ] {
        let why = reason(cmd);
        assert!(
            why.contains("one robot") || why.contains("one command per robot"),
            "{cmd}: {why}"
        );
    }
}
