//! The operator workflow on the desktop state, without a window: placement (refused and
//! accepted), teaching with a refused waypoint, the language path with an edit, confirm and
//! execution on the twin, TCP jog, episodes saved, loaded and replayed after repositioning.
//! Everything goes through the pipeline session the state holds.

use std::path::Path;
use std::time::{Duration, Instant};

use nalgebra::Point3;
use orcestra_operator::AppState;
use orcestra_operator::PlanStage;
use orcestra_plan::{RobotModel, Scene};

fn state() -> AppState {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../orcestra-render/tests/reference/reference_scene.json");
    let scene: Scene = orcestra_plan::io::load(&path).unwrap();
    AppState::new(scene, None).unwrap()
}

fn run_to_end(s: &mut AppState) {
    let start = Instant::now();
    while s.executing() {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "execution did not finish"
        );
        s.poll_execution();
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(s.errors().is_empty(), "errors: {:?}", s.errors());
}

#[test]
fn bases_and_humanoids_stand_on_their_wheels_and_feet_as_the_twin_places_them() {
    let mut s = state();
    // The scene places the Scout by its footprint (z = 0): the state shows it on its wheels.
    let scout = s
        .scene
        .robot("scout")
        .unwrap()
        .world_from_base
        .translation
        .z;
    assert!(scout > 0.1, "Scout base {scout} m above the floor");
    // A G1 ghost on the floor stands on its feet, pelvis about 0.79 m up; a UR3 ghost on a
    // table stands on its base.
    s.begin_placement(RobotModel::G1);
    s.update_placement(-1.0, -1.0, 0.0);
    let z = s.placement.as_ref().unwrap().position[2];
    assert!((0.6..1.0).contains(&z), "G1 pelvis at {z} m");
    s.begin_placement(RobotModel::Ur3);
    s.update_placement(0.45, -0.25, 0.0);
    let z = s.placement.as_ref().unwrap().position[2];
    assert!((z - 0.75).abs() < 1e-9, "UR3 base on the table top: {z}");
}

#[test]
fn placement_is_refused_on_another_robot_and_lands_on_tables() {
    let mut s = state();
    s.begin_placement(RobotModel::Ur3);
    s.update_placement(0.0, 0.25, 0.0);
    assert!(
        s.placement.as_ref().unwrap().problem.is_some(),
        "on top of the existing UR3"
    );
    assert!(s.confirm_placement().is_err());
    s.update_placement(0.45, -0.25, 0.3);
    let p = s.placement.clone().unwrap();
    assert_eq!(p.surface.as_deref(), Some("table_a"));
    assert!(
        (p.position[2] - 0.75).abs() < 1e-9,
        "stands on the table top"
    );
    let id = s.confirm_placement().unwrap();
    assert_eq!(id, "ur3_2");
    assert!(s.scene.robot("ur3_2").is_some());
    let (_, radius) = s.reach_shell("ur3_2").unwrap();
    assert!(radius > 0.4 && radius < 0.8, "{radius}");
}

#[test]
fn taught_plan_refuses_unreachable_waypoints_then_executes() {
    let mut s = state();
    s.select("ur3").unwrap();
    let tool = s.tool_pose("ur3").unwrap().translation.vector;
    for d in [[-0.03, -0.06, -0.06], [-0.05, 0.08, -0.1]] {
        s.add_waypoint(Point3::new(tool.x + d[0], tool.y + d[1], tool.z + d[2]))
            .unwrap();
    }
    s.add_waypoint(Point3::new(3.0, 3.0, 1.0)).unwrap();
    assert!(s.waypoints[2].refused.is_some(), "far waypoint refused");
    assert!(s.waypoints[..2].iter().all(|w| w.refused.is_none()));
    s.preview().unwrap();
    assert!(
        matches!(s.stage, PlanStage::Validated(_)),
        "{:?}",
        s.reasons
    );
    let overlays = s.overlays();
    assert!(!overlays.ghosts.is_empty() && !overlays.polylines.is_empty());
    assert!(
        overlays
            .waypoints
            .iter()
            .any(|w| matches!(w.state, orcestra_render::WaypointState::Rejected { .. }))
    );
    s.confirm().unwrap();
    // While the twin executes, the scene is not edited under it and nothing is recorded yet.
    assert!(s.executing());
    assert!(s.begin_move("kr600").is_err());
    assert!(s.select("scout").is_err());
    assert!(s.confirm_placement().is_err());
    assert!(
        s.last_episode.is_none(),
        "recorded only once executed to the end"
    );
    run_to_end(&mut s);
    assert_eq!(s.executions_done, 1);
    assert!(s.last_episode.is_some());
    let after = s.tool_pose("ur3").unwrap().translation.vector;
    let target = Point3::new(tool.x - 0.05, tool.y + 0.08, tool.z - 0.1);
    assert!(
        (Point3::from(after) - target).norm() < 0.01,
        "the twin ended at the last waypoint: {after:?}"
    );
}

#[test]
fn language_plan_is_edited_confirmed_saved_and_replayed_after_moving() {
    let mut s = state();
    s.run_command("move the gripper to the orange cube, then to the black box")
        .unwrap();
    assert!(!s.groundings.is_empty(), "groundings shown");
    assert!(
        matches!(s.stage, PlanStage::Validated(_)),
        "{:?}",
        s.reasons
    );
    let first = s.waypoints[0].world;
    let moved = [first.x, first.y, first.z + 0.02];
    s.edit_waypoint(0, moved).unwrap();
    assert!((s.waypoints[0].world.z - moved[2]).abs() < 1e-12);
    assert!(matches!(
        s.stage,
        PlanStage::Validated(_) | PlanStage::Rejected(_)
    ));
    if !matches!(s.stage, PlanStage::Validated(_)) {
        panic!("the edited plan should still validate: {:?}", s.reasons);
    }
    s.confirm().unwrap();
    run_to_end(&mut s);
    let episode = s
        .last_episode
        .clone()
        .expect("an episode of the executed plan");
    let dir = std::env::temp_dir().join(format!("orcestra-desktop-wf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("episode.json");
    s.save_episode(&file).unwrap();
    s.load_episode(&file).unwrap();
    assert_eq!(
        s.loaded_episode.as_ref().unwrap().waypoints,
        episode.waypoints
    );
    // Reposition the UR3 by 5 cm and replay: the waypoints move with its base.
    let base = s
        .scene
        .robot(&episode.robot_id)
        .unwrap()
        .world_from_base
        .translation
        .vector;
    s.begin_move(&episode.robot_id).unwrap();
    s.update_placement(base.x + 0.05, base.y, 0.0);
    s.confirm_placement().unwrap();
    s.replay_episode().unwrap();
    let shifted = s.waypoints[0].world - Point3::from(moved);
    assert!(
        (shifted.x - 0.05).abs() < 1e-6 && shifted.y.abs() < 1e-6,
        "{shifted:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_gateway_answer_for_the_sent_view_grounds_in_that_view_and_boxes_its_groundings() {
    let mut s = state();
    s.gateway_url = Some("http://127.0.0.1:9".into());
    let command = "move the gripper to the orange cube, then to the black box";
    s.request_command(command).unwrap();
    assert_eq!(s.pending_command.as_deref(), Some(command));
    assert!(s.request_command("again").is_err(), "one request at a time");
    // What the front end sends: the scene with the view's camera. A gateway without a VLM
    // answers with the embedded interpreter, from that camera.
    let view = orcestra_render::ViewCamera::look_at(
        Point3::new(1.3, -1.0, 1.6),
        Point3::new(0.3, 0.3, 0.8),
    );
    let camera = view.to_scene_camera((800, 600)).unwrap();
    let mut sent = s.scene.clone();
    sent.camera = Some(camera.clone());
    let response = orcestra_interpreter::interpret(command, &sent).unwrap();
    s.accept_response(command, &response, Some(camera.clone()))
        .unwrap();
    assert!(s.pending_command.is_none());
    assert_eq!(
        s.scene.camera.as_ref(),
        Some(&camera),
        "grounds in the sent view"
    );
    let PlanStage::Validated(_) = &s.stage else {
        panic!("{:?}", s.reasons)
    };
    assert_eq!(s.image_boxes.len(), 2, "one box per grounding");
    // The orange cube's box contains where the cube projects in the view.
    let cube = s
        .scene
        .objects
        .iter()
        .find(|o| o.label == "orange cube")
        .unwrap();
    let ([x, y], _) = view.project(&cube.world_grasp_point(), (800, 600)).unwrap();
    let (fx, fy) = ((x / 800.0) as f32, (y / 600.0) as f32);
    assert!(
        s.image_boxes
            .iter()
            .any(|b| b.min[0] <= fx && fx <= b.max[0] && b.min[1] <= fy && fy <= b.max[1]),
        "({fx}, {fy}) in {:?}",
        s.image_boxes
    );
    assert!(!s.overlays().image_boxes.is_empty());
    // A failed request proposes nothing and says why.
    s.request_command(command).unwrap();
    s.command_failed("connection refused");
    assert!(s.pending_command.is_none());
    assert!(s.errors().iter().any(|e| e.contains("connection refused")));
}

#[test]
fn a_joint_jog_into_the_table_is_refused_and_a_free_one_moves_the_arm() {
    let mut s = state();
    // UR3 on table_a: a small shoulder pan is free.
    s.set_joint("ur3", 0, 0.3).unwrap();
    assert!((s.scene.robot("ur3").unwrap().joint_positions[0] - 0.3).abs() < 1e-12);
    // Shoulder lift and elbow folded down drive the forearm through the table top.
    s.set_joint("ur3", 2, 0.0).unwrap();
    let before = s.scene.robot("ur3").unwrap().joint_positions.clone();
    let err = s.set_joint("ur3", 1, 1.4).unwrap_err();
    assert!(err.contains("would hit"), "{err}");
    assert_eq!(
        s.scene.robot("ur3").unwrap().joint_positions,
        before,
        "a refused jog leaves the arm where it was"
    );
    assert!(s.set_joint("ur3", 1, f64::NAN).is_err());
    // Robots that stand on the floor can still jog: standing is not a collision.
    s.set_joint("g1", 0, 0.05)
        .unwrap_or_else(|e| panic!("G1 jog: {e}"));
    s.set_joint("scout", 0, 0.5)
        .unwrap_or_else(|e| panic!("Scout wheel jog: {e}"));
    assert!(s.set_joint("ur3", 17, 0.0).is_err());
}

#[test]
fn tcp_jog_moves_the_tool() {
    let mut s = state();
    s.select("ur3").unwrap();
    let before = s.tool_pose("ur3").unwrap().translation.vector;
    s.jog_tcp([0.0, 0.0, 0.03], [0.0; 3]).unwrap();
    run_to_end(&mut s);
    let after = s.tool_pose("ur3").unwrap().translation.vector;
    assert!(
        (after.z - before.z - 0.03).abs() < 0.005,
        "{before:?} → {after:?}"
    );
    assert!(
        s.jog_tcp([5.0, 0.0, 0.0], [0.0; 3]).is_err(),
        "a jog out of reach is refused"
    );
}

#[test]
fn a_validated_preview_renders_to_png() {
    let mut s = state();
    s.run_command("move the gripper to the orange cube, then to the black box")
        .unwrap();
    let PlanStage::Validated(v) = &s.stage else {
        panic!("{:?}", s.reasons)
    };
    let out = std::env::temp_dir().join(format!("orcestra-preview-{}.png", std::process::id()));
    let overlays = orcestra_operator::preview_overlays(v.preview(), &s.scene);
    let stats =
        orcestra_operator::render_overlays_png(&s.scene, None, &overlays, None, (320, 240), &out)
            .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        stats.frame.translucent > 0,
        "ghost poses are drawn: {stats:?}"
    );
    let image = orcestra_render::RgbaImage::load_png(&out).unwrap();
    assert!(image.distinct_colours() > 30);
    let _ = std::fs::remove_file(&out);
}

#[test]
fn scout_route_points_go_on_the_floor_and_preview_a_route() {
    let mut s = state();
    s.select("scout").unwrap();
    s.add_waypoint(Point3::new(-1.5, -2.0, 0.7)).unwrap();
    s.add_waypoint(Point3::new(-1.2, -1.5, 0.3)).unwrap();
    assert!(
        s.waypoints
            .iter()
            .all(|w| w.world.z == s.scene.floor.height && w.refused.is_none())
    );
    s.preview().unwrap();
    let PlanStage::Validated(v) = &s.stage else {
        panic!("{:?}", s.reasons)
    };
    assert!(matches!(
        v.preview(),
        orcestra_pipeline::Preview::Base { .. }
    ));
    let overlays = s.overlays();
    assert!(
        overlays
            .polylines
            .iter()
            .any(|p| p.kind == orcestra_render::PathKind::Route)
    );
    assert!(
        !overlays.ghosts.is_empty(),
        "base ghosts along the predicted path"
    );
    s.confirm().unwrap();
    run_to_end(&mut s);
    let p = s
        .scene
        .robot("scout")
        .unwrap()
        .world_from_base
        .translation
        .vector;
    assert!(
        (p.x + 1.2).hypot(p.y + 1.5) < 0.3,
        "the Scout drove to the last point: {p:?}"
    );
}
