//! Grasp candidates on the pick-and-place scene: real geometry of the catalogue tools.

use nalgebra::{Point3, Vector3};
use orcestra_grasp::{Grasp, GraspOptions, GraspStyle, grasp_candidates};
use orcestra_plan::{
    LabelledObject, ObjectShape, PlacedRobot, RejectionReason, Scene, pick_place_scene,
};
use orcestra_robot_model::{LoadedTool, ModelRegistry};
use std::sync::Arc;

fn setup(robot_id: &str) -> (Scene, PlacedRobot, Arc<LoadedTool>) {
    let scene = pick_place_scene();
    let robot = scene.robot(robot_id).expect("robot in the scene").clone();
    let tool = ModelRegistry::shared()
        .tool_of(&robot)
        .expect("the tool fits")
        .expect("a tool is mounted");
    (scene, robot, tool)
}

fn grasps(robot_id: &str, label: &str) -> Result<Vec<Grasp>, RejectionReason> {
    let (scene, robot, tool) = setup(robot_id);
    grasp_candidates(&scene, &robot, &tool, label, 0, &GraspOptions::default())
}

fn object<'a>(scene: &'a Scene, label: &str) -> &'a LabelledObject {
    scene.objects.iter().find(|o| o.label == label).unwrap()
}

fn assert_close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
}

fn axis(g: &Grasp, i: usize) -> Vector3<f64> {
    g.world_from_tcp.rotation * Vector3::ith(i, 1.0)
}

#[test]
fn the_orange_cube_is_grasped_top_down_across_its_5_cm() {
    let all = grasps("ur3", "orange cube").unwrap();
    // Square cube: both horizontal axes, each with two wrist yaws.
    assert_eq!(all.len(), 4);
    for g in &all {
        assert_eq!(g.style, GraspStyle::TopDown);
        let t = g.world_from_tcp.translation.vector;
        // Centre height 0.775 = bottom 0.75 + 5 mm clearance + 20 mm pads below the TCP.
        assert!((t - Vector3::new(0.32, 0.18, 0.775)).norm() < 1e-9, "{t}");
        assert!((axis(g, 2) - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9);
        // The jaws close along a cube face normal (world x or y: the cube is unrotated).
        let y = axis(g, 1);
        assert!(y.z.abs() < 1e-9 && (y.x.abs() - 1.0).abs().min((y.y.abs() - 1.0).abs()) < 1e-9);
        assert_close(g.object_width_m, 0.05, "width");
        assert_close(g.approach_opening_m, 0.07, "opening");
        let pre = g.world_from_pre_grasp.translation.vector;
        assert!(
            (pre - t - Vector3::new(0.0, 0.0, 0.10)).norm() < 1e-9,
            "pre-grasp 10 cm above"
        );
        let lift = g.world_from_lift.translation.vector;
        assert!((lift - t - Vector3::new(0.0, 0.0, 0.10)).norm() < 1e-9);
        // The cube's centre is the TCP.
        assert!(g.tcp_from_object.translation.vector.norm() < 1e-9);
    }
    // The natural wrist first: the cube lies at +x (and a little −y) of the base at
    // (0, 0.25), so the first TCP x axis points along world +x.
    assert!(
        (axis(&all[0], 0) - Vector3::x()).norm() < 1e-9,
        "{}",
        axis(&all[0], 0)
    );
}

#[test]
fn the_hammer_is_grasped_along_its_handle_across_4_cm_at_its_grasp_point() {
    let (scene, robot, tool) = setup("ur3");
    let all =
        grasp_candidates(&scene, &robot, &tool, "hammer", 0, &GraspOptions::default()).unwrap();
    assert_eq!(all.len(), 2);
    let hammer = object(&scene, "hammer");
    let handle = hammer.world_from_object.rotation * Vector3::x();
    let at = hammer.world_from_object * Point3::new(-0.08, 0.0, 0.0);
    for g in &all {
        assert_eq!(g.style, GraspStyle::AlongHandle);
        assert_close(g.object_width_m, 0.04, "across the handle");
        assert_close(g.approach_opening_m, 0.06, "opening");
        // Jaws at right angles to the handle, the TCP over the grasp point.
        assert!(axis(g, 1).dot(&handle).abs() < 1e-9);
        let t = g.world_from_tcp.translation.vector;
        assert!((t.xy() - at.coords.xy()).norm() < 1e-9);
        // 3 cm tall: the TCP raised to bottom + 25 mm so the pads clear the table.
        assert_close(t.z, 0.75 + 0.005 + 0.02, "tcp height");
    }
}

#[test]
fn the_milk_bottle_fits_the_stroke_and_the_palm_clears_its_top() {
    let all = grasps("ur3", "milk").unwrap();
    assert!(all.len() >= 2);
    for g in &all {
        assert_eq!(g.object, "bottle of milk");
        assert_eq!(g.style, GraspStyle::TopDown);
        assert_close(g.object_width_m, 0.07, "diameter");
        // 70 + 2·10 mm exceeds the 85 mm stroke: approach fully open.
        assert_close(g.approach_opening_m, 0.085, "opening");
        // 20 cm tall: the palm (40 mm above the TCP) stays 5 mm over its top at 0.95.
        assert_close(
            g.world_from_tcp.translation.z,
            0.95 + 0.005 - 0.04,
            "tcp height",
        );
    }
    // Wrist preference: the first candidate's x axis points away from the base.
    let away = (Vector3::new(0.05, -0.12, 0.0) - Vector3::new(0.0, 0.25, 0.0)).normalize();
    assert!(axis(&all[0], 0).dot(&away) > 0.999);
    assert!(axis(&all[1], 0).dot(&away) <= axis(&all[0], 0).dot(&away));
}

#[test]
fn the_black_box_is_too_wide_for_the_85_mm_stroke() {
    match grasps("ur3", "black box") {
        Err(RejectionReason::ObjectTooWide {
            label,
            width_m,
            stroke_m,
        }) => {
            assert_eq!(label, "black box");
            assert_close(width_m, 0.10, "narrowest width");
            assert_close(stroke_m, 0.085, "stroke");
        }
        other => panic!("expected ObjectTooWide, got {other:?}"),
    }
}

#[test]
fn the_blue_crate_is_taken_by_the_vacuum_plate_at_its_top_face() {
    let all = grasps("kr600", "blue crate").unwrap();
    assert_eq!(all.len(), 4);
    for g in &all {
        assert_eq!(g.style, GraspStyle::VacuumTop);
        let t = g.world_from_tcp.translation.vector;
        // Top face at 0.65 + 0.15 = 0.80, pressed 2 mm in.
        assert!((t - Vector3::new(4.1, -1.3, 0.798)).norm() < 1e-9, "{t}");
        assert!((axis(g, 2) + Vector3::z()).norm() < 1e-9);
        assert_eq!(g.approach_opening_m, 0.0);
        assert_close(
            g.tcp_from_object.translation.vector.norm(),
            0.148,
            "crate centre below the seal",
        );
    }
    // The crate lies at +x of the KR 600's base (3, 0, 0) and −y: the first x axis points
    // away from the base more than any other.
    let away = Vector3::new(1.1, -1.3, 0.0).normalize();
    let best = axis(&all[0], 0).dot(&away);
    assert!(all.iter().all(|g| axis(g, 0).dot(&away) <= best + 1e-12));
}

#[test]
fn the_vacuum_plate_refuses_a_ball_and_a_small_top_face() {
    match grasps("kr600", "red ball") {
        Err(RejectionReason::NoGrasp { label, detail }) => {
            assert_eq!(label, "red ball");
            assert!(detail.contains("ball"), "{detail}");
        }
        other => panic!("expected NoGrasp, got {other:?}"),
    }
    match grasps("kr600", "orange cube") {
        Err(RejectionReason::NoGrasp { detail, .. }) => {
            assert!(
                detail.contains("50 mm") && detail.contains("120 mm"),
                "{detail}"
            )
        }
        other => panic!("expected NoGrasp, got {other:?}"),
    }
}

#[test]
fn too_heavy_unknown_fixed_and_flat_objects_are_refused_by_name() {
    let (mut scene, robot, tool) = setup("ur3");
    let options = GraspOptions::default();
    scene.objects[0].mass = Some(5.0);
    let label = scene.objects[0].label.clone();
    match grasp_candidates(&scene, &robot, &tool, &label, 0, &options) {
        Err(RejectionReason::ObjectTooHeavy {
            mass_kg,
            capacity_kg,
            ..
        }) => {
            assert_close(mass_kg, 5.0, "mass");
            assert_close(capacity_kg, 2.1, "UR3 payload minus the gripper");
        }
        other => panic!("expected ObjectTooHeavy, got {other:?}"),
    }
    assert_eq!(
        grasp_candidates(&scene, &robot, &tool, "purple unicorn", 3, &options),
        Err(RejectionReason::UnknownObject {
            index: 3,
            label: "purple unicorn".to_owned()
        })
    );
    scene.objects[0].mass = None;
    assert!(matches!(
        grasp_candidates(&scene, &robot, &tool, &label, 0, &options),
        Err(RejectionReason::NoGrasp { detail, .. }) if detail.contains("fixed")
    ));
    // A 1 cm plate: the pads, kept 5 mm off the table, would hold 5 mm of it.
    scene.objects[0].mass = Some(0.1);
    scene.objects[0].shape = ObjectShape::Box {
        half_extents: [0.02, 0.02, 0.005],
    };
    scene.objects[0].world_from_object.translation.z = 0.755;
    assert!(matches!(
        grasp_candidates(&scene, &robot, &tool, &label, 0, &options),
        Err(RejectionReason::NoGrasp { detail, .. }) if detail.contains("too flat")
    ));
}

#[test]
fn an_oblong_box_is_grasped_across_its_narrow_side_only() {
    let (mut scene, robot, tool) = setup("ur3");
    // 8 × 4 × 5 cm, turned 30°.
    scene.objects[0].shape = ObjectShape::Box {
        half_extents: [0.04, 0.02, 0.025],
    };
    scene.objects[0].world_from_object =
        orcestra_plan::planar_pose(0.32, 0.18, 0.775, 30f64.to_radians());
    let all = grasp_candidates(
        &scene,
        &robot,
        &tool,
        "orange cube",
        0,
        &GraspOptions::default(),
    )
    .unwrap();
    assert_eq!(all.len(), 2);
    let narrow = scene.objects[0].world_from_object.rotation * Vector3::y();
    for g in &all {
        assert_eq!(g.style, GraspStyle::AcrossNarrowSide);
        assert_close(g.object_width_m, 0.04, "narrow side");
        assert!((axis(g, 1).dot(&narrow).abs() - 1.0).abs() < 1e-9);
    }
    // The two are the jaws' symmetric yaws: x axes opposite.
    assert!((axis(&all[0], 0) + axis(&all[1], 0)).norm() < 1e-9);
}

#[test]
fn the_tool_of_a_robot_comes_from_the_registry_or_is_refused() {
    let scene = pick_place_scene();
    let ur3 = scene.robot("ur3").unwrap();
    let tool = orcestra_grasp::robot_tool(ur3).unwrap();
    assert_eq!(tool.model, orcestra_plan::ToolModel::ParallelGripper85);
    match orcestra_grasp::robot_tool(scene.robot("scout").unwrap()) {
        Err(RejectionReason::NoGripper { robot_id, detail }) => {
            assert_eq!(robot_id, "scout");
            assert!(detail.contains("no tool"), "{detail}");
        }
        other => panic!("expected NoGripper, got {other:?}"),
    }
    // A gripper on the mobile base does not fit: refused with the registry's reason.
    let mut scout = scene.robot("scout").unwrap().clone();
    scout.tool = Some(orcestra_plan::ToolModel::ParallelGripper85);
    assert!(matches!(
        orcestra_grasp::robot_tool(&scout),
        Err(RejectionReason::NoGripper { .. })
    ));
}

#[test]
fn a_thin_upright_plate_is_held_across_its_wide_side_not_its_thin_one() {
    let (mut scene, robot, tool) = setup("ur3");
    // 3 mm × 60 mm × 8 cm: too thin across x, 60 mm across y fits.
    scene.objects[0].shape = ObjectShape::Box {
        half_extents: [0.0015, 0.03, 0.04],
    };
    scene.objects[0].world_from_object.translation.z = 0.79;
    let all = grasp_candidates(
        &scene,
        &robot,
        &tool,
        "orange cube",
        0,
        &GraspOptions::default(),
    )
    .unwrap();
    assert!(all.iter().all(|g| (g.object_width_m - 0.06).abs() < 1e-9));
    scene.objects[0].shape = ObjectShape::Box {
        half_extents: [0.0015, 0.0015, 0.04],
    };
    assert!(matches!(
        grasp_candidates(&scene, &robot, &tool, "orange cube", 0, &GraspOptions::default()),
        Err(RejectionReason::NoGrasp { detail, .. }) if detail.contains("too thin")
    ));
}

#[test]
fn a_neighbour_in_the_way_of_the_open_jaws_rules_out_that_axis() {
    let (mut scene, robot, tool) = setup("ur3");
    let options = GraspOptions::default();
    // The green cube 2 cm beside the orange one along x: the open pads (35 mm + 12 mm
    // thick from the centre) would reach into it when closing along x.
    let green = scene
        .objects
        .iter()
        .position(|o| o.label == "green cube")
        .unwrap();
    scene.objects[green].world_from_object.translation.vector = Vector3::new(0.39, 0.18, 0.775);
    let all = grasp_candidates(&scene, &robot, &tool, "orange cube", 0, &options).unwrap();
    assert_eq!(all.len(), 2);
    for g in &all {
        assert!(
            axis(g, 1).x.abs() < 1e-9,
            "jaws close along y: {}",
            axis(g, 1)
        );
    }
    // Boxed in on both axes: no grasp, and the reason names what is in the way.
    let mut blocker = scene.objects[green].clone();
    blocker.label = "blocker".to_owned();
    blocker.aliases.clear();
    blocker.world_from_object.translation.vector = Vector3::new(0.32, 0.25, 0.775);
    scene.objects.push(blocker);
    match grasp_candidates(&scene, &robot, &tool, "orange cube", 0, &options) {
        Err(RejectionReason::NoGrasp { detail, .. }) => {
            assert!(detail.contains("would hit"), "{detail}")
        }
        other => panic!("expected NoGrasp, got {other:?}"),
    }
}
