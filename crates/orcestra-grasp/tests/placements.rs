//! Placements on the pick-and-place scene: on surfaces, at points, by spatial relation.

use nalgebra::{Point3, Vector2, Vector3};
use orcestra_grasp::footprint::{object_footprint, shape_footprint, surface_footprint};
use orcestra_grasp::{
    Grasp, GraspOptions, PlaceTarget, Placement, grasp_candidates, placement_candidates,
    placement_point,
};
use orcestra_plan::{
    PlacedRobot, RejectionReason, RelationTarget, Scene, SpatialRelation, pick_place_scene,
};
use orcestra_robot_model::ModelRegistry;

fn first_grasp(scene: &Scene, robot_id: &str, label: &str) -> (PlacedRobot, Grasp) {
    let robot = scene.robot(robot_id).unwrap().clone();
    let tool = ModelRegistry::shared().tool_of(&robot).unwrap().unwrap();
    let grasps =
        grasp_candidates(scene, &robot, &tool, label, 0, &GraspOptions::default()).unwrap();
    (robot, grasps[0].clone())
}

fn place(
    scene: &Scene,
    robot: &PlacedRobot,
    grasp: &Grasp,
    target: PlaceTarget,
) -> Result<Vec<Placement>, RejectionReason> {
    placement_candidates(scene, robot, grasp, &target, 0, &GraspOptions::default())
}

fn object_shape(scene: &Scene, label: &str) -> orcestra_plan::ObjectShape {
    scene
        .objects
        .iter()
        .find(|o| o.label == label)
        .unwrap()
        .shape
        .clone()
}

/// The placement keeps the object in the TCP frame and the TCP top-down.
fn assert_consistent(grasp: &Grasp, p: &Placement) {
    let tcp_from_object = p.world_from_tcp.inverse() * p.world_from_object;
    assert!(
        (tcp_from_object.translation.vector - grasp.tcp_from_object.translation.vector).norm()
            < 1e-9
    );
    assert!((p.world_from_tcp.rotation * Vector3::z() + Vector3::z()).norm() < 1e-9);
    let up = p.world_from_pre_place.translation.vector - p.world_from_tcp.translation.vector;
    assert!((up - Vector3::new(0.0, 0.0, 0.10)).norm() < 1e-9);
    let back = p.world_from_retreat.translation.vector - p.world_from_tcp.translation.vector;
    assert!((back - Vector3::new(0.0, 0.0, 0.10)).norm() < 1e-9);
}

#[test]
fn the_cube_goes_on_table_b_inside_its_top_and_clear_of_the_objects_there() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    let placements = place(&scene, &robot, &grasp, PlaceTarget::Surface("table_b")).unwrap();
    assert_eq!(placements.len(), 12);
    let table = scene.surfaces.iter().find(|s| s.id == "table_b").unwrap();
    let shape = object_shape(&scene, "orange cube");
    let base = Vector2::new(0.0, 0.25);
    let mut last_rank = 0.0;
    for p in &placements {
        assert_eq!(p.support, "surface:table_b");
        assert_consistent(&grasp, p);
        // Its bottom 3 mm above the table top.
        assert!((p.world_from_object.translation.z - (0.75 + 0.003 + 0.025)).abs() < 1e-9);
        let footprint = shape_footprint(&shape, &p.world_from_object);
        assert!(surface_footprint(table).holds(&footprint, 0.01));
        for other in ["green cube", "yellow box", "screwdriver"] {
            let o = scene.objects.iter().find(|o| o.label == other).unwrap();
            let gap = object_footprint(o).distance_to(&footprint);
            assert!(gap >= 0.01, "{gap} m from {other}");
        }
        // Ranked by closeness to 0.55 × the UR3's 0.5 m reach from its base.
        let t = p.world_from_object.translation.vector;
        let rank = ((t.xy() - base).norm() - 0.275).abs();
        assert!(rank + 1e-12 >= last_rank);
        last_rank = rank;
    }
    assert!(
        last_rank < 0.03,
        "the 12 best spots lie near the preferred reach"
    );
    let point = placement_point(
        &scene,
        &robot,
        &grasp,
        &PlaceTarget::Surface("table_b"),
        0,
        &GraspOptions::default(),
    )
    .unwrap();
    let t = placements[0].world_from_object.translation.vector;
    assert!((Vector3::from(point) - Vector3::new(t.x, t.y, 0.75)).norm() < 1e-9);
}

#[test]
fn points_in_the_air_inside_a_box_or_on_a_ball_are_refused_by_name() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    match place(&scene, &robot, &grasp, PlaceTarget::Point([0.1, 0.1, 0.9])) {
        Err(RejectionReason::PlacementUnsupported { label, detail, .. }) => {
            assert_eq!(label, "orange cube");
            assert!(
                detail.contains("in the air") && detail.contains("15 cm above table_a"),
                "{detail}"
            );
        }
        other => panic!("expected PlacementUnsupported, got {other:?}"),
    }
    // Inside the black box (top at 0.83).
    assert_eq!(
        place(
            &scene,
            &robot,
            &grasp,
            PlaceTarget::Point([0.25, -0.02, 0.76])
        ),
        Err(RejectionReason::PlacementBlocked {
            label: "orange cube".to_owned(),
            blocked_by: "black box".to_owned()
        })
    );
    match place(
        &scene,
        &robot,
        &grasp,
        PlaceTarget::Point([0.38, 0.32, 0.81]),
    ) {
        Err(RejectionReason::PlacementUnsupported { detail, .. }) => {
            assert!(detail.contains("ball"), "{detail}")
        }
        other => panic!("expected a ball to be no support, got {other:?}"),
    }
    // Over table_a's edge at x = 0.55 (the cube reaches 2.5 cm, the margin is 1 cm).
    match place(
        &scene,
        &robot,
        &grasp,
        PlaceTarget::Point([0.53, -0.2, 0.75]),
    ) {
        Err(RejectionReason::PlacementUnsupported { detail, .. }) => {
            assert!(detail.contains("overhangs the edge of table_a"), "{detail}")
        }
        other => panic!("expected an overhang, got {other:?}"),
    }
    // 5.5 cm from the green cube's centre: a 5 mm gap, less than the 10 mm kept.
    assert_eq!(
        place(
            &scene,
            &robot,
            &grasp,
            PlaceTarget::Point([0.15, 0.495, 0.75])
        ),
        Err(RejectionReason::PlacementBlocked {
            label: "orange cube".to_owned(),
            blocked_by: "green cube".to_owned()
        })
    );
    // A free point: four yaws, the grasp's first.
    let ok = place(
        &scene,
        &robot,
        &grasp,
        PlaceTarget::Point([0.3, -0.2, 0.76]),
    )
    .unwrap();
    assert_eq!(ok.len(), 4);
    assert_eq!(ok[0].support, "surface:table_a");
    assert!(
        (ok[0]
            .world_from_tcp
            .rotation
            .angle_to(&grasp.world_from_tcp.rotation))
        .abs()
            < 1e-9
    );
}

#[test]
fn on_the_black_box_puts_the_cube_bottom_on_its_top() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    let on = RelationTarget {
        relation: SpatialRelation::On,
        reference: "black box".to_owned(),
        distance_m: None,
    };
    let placements = place(&scene, &robot, &grasp, PlaceTarget::Relation(&on)).unwrap();
    assert!(!placements.is_empty());
    let p = &placements[0];
    assert_eq!(p.support, "object:black box");
    assert_consistent(&grasp, p);
    // Box top 0.79 + 0.04 = 0.83; the cube's centre 3 mm + 2.5 cm above it.
    let t = p.world_from_object.translation.vector;
    assert!((t - Vector3::new(0.25, -0.02, 0.83 + 0.003 + 0.025)).norm() < 1e-9);
    let point = placement_point(
        &scene,
        &robot,
        &grasp,
        &PlaceTarget::Relation(&on),
        0,
        &GraspOptions::default(),
    )
    .unwrap();
    assert!((Vector3::from(point) - Vector3::new(0.25, -0.02, 0.83)).norm() < 1e-9);
}

#[test]
fn left_of_the_blue_cup_is_the_cameras_left_and_else_the_robots_plus_y() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    let cup = Vector3::new(-0.25, 0.3, 0.8);
    // At the default 5 cm the camera's left runs the cube over table_a's edge (x = −0.35).
    let left_default = RelationTarget {
        relation: SpatialRelation::LeftOf,
        reference: "cup".to_owned(),
        distance_m: None,
    };
    assert!(matches!(
        place(&scene, &robot, &grasp, PlaceTarget::Relation(&left_default)),
        Err(RejectionReason::PlacementUnsupported { detail, .. }) if detail.contains("overhangs")
    ));
    let left = RelationTarget {
        distance_m: Some(0.02),
        ..left_default.clone()
    };
    let placements = place(&scene, &robot, &grasp, PlaceTarget::Relation(&left)).unwrap();
    let camera = scene.camera.clone().unwrap();
    let camera_from_world = camera.world_from_camera.inverse();
    let pixel_u = |p: &Vector3<f64>| {
        let c = camera_from_world * Point3::from(*p);
        camera.intrinsics.fx * c.x / c.z + camera.intrinsics.cx
    };
    let cup_u = pixel_u(&cup);
    for p in &placements {
        let t = p.world_from_object.translation.vector;
        let camera_x = camera.world_from_camera.rotation * Vector3::x();
        assert!((t - cup).dot(&camera_x) < -0.09, "on the camera's left");
        assert!(pixel_u(&t) < cup_u - 20.0, "left in the image too");
        assert_eq!(p.support, "surface:table_a");
        // The clear gap to the cup is the 2 cm asked for (within the footprint's corner).
        let shape = object_shape(&scene, "orange cube");
        let cup_fp = object_footprint(
            scene
                .objects
                .iter()
                .find(|o| o.label == "blue cup")
                .unwrap(),
        );
        let gap = cup_fp.distance_to(&shape_footprint(&shape, &p.world_from_object));
        assert!((0.02 - 1e-9..0.04).contains(&gap), "gap {gap}");
    }

    // No camera: the robot's base frame, whose −y is right: left is +y.
    let mut no_camera = scene.clone();
    no_camera.camera = None;
    let left_robot = RelationTarget {
        distance_m: Some(0.06),
        ..left_default
    };
    let placements = place(
        &no_camera,
        &robot,
        &grasp,
        PlaceTarget::Relation(&left_robot),
    )
    .unwrap();
    let t = placements[0].world_from_object.translation.vector;
    // Cup radius 4 cm + 6 cm + the cube's 2.5 cm, straight along +y, onto table_b.
    assert!(
        (t.xy() - Vector2::new(-0.25, 0.3 + 0.125)).norm() < 1e-9,
        "{t}"
    );
    assert_eq!(placements[0].support, "surface:table_b");
}

#[test]
fn the_crate_goes_on_stand_b_and_unknown_references_are_named() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "kr600", "blue crate");
    let placements = place(&scene, &robot, &grasp, PlaceTarget::Surface("stand_b")).unwrap();
    assert!(!placements.is_empty());
    let stand = scene.surfaces.iter().find(|s| s.id == "stand_b").unwrap();
    let shape = object_shape(&scene, "blue crate");
    for p in &placements {
        assert_eq!(p.support, "surface:stand_b");
        assert_consistent(&grasp, p);
        assert!((p.world_from_object.translation.z - (0.5 + 0.003 + 0.15)).abs() < 1e-9);
        assert!(
            surface_footprint(stand).holds(&shape_footprint(&shape, &p.world_from_object), 0.01)
        );
    }
    // Straight onto the stand's centre as a point, at the grasp's yaw.
    let centre = place(&scene, &robot, &grasp, PlaceTarget::Point([1.9, -1.3, 0.5])).unwrap();
    let t = centre[0].world_from_tcp.translation.vector;
    assert!(
        (t - Vector3::new(1.9, -1.3, 0.5 + 0.003 + 0.3 - 0.002)).norm() < 1e-9,
        "{t}"
    );
    assert!(matches!(
        place(&scene, &robot, &grasp, PlaceTarget::Surface("stand_c")),
        Err(RejectionReason::PlacementUnsupported { detail, .. }) if detail.contains("no surface `stand_c`")
    ));
    let behind = RelationTarget {
        relation: SpatialRelation::Behind,
        reference: "purple unicorn".to_owned(),
        distance_m: None,
    };
    assert_eq!(
        placement_candidates(
            &scene,
            &robot,
            &grasp,
            &PlaceTarget::Relation(&behind),
            2,
            &GraspOptions::default()
        ),
        Err(RejectionReason::UnknownObject {
            index: 2,
            label: "purple unicorn".to_owned()
        })
    );
}

#[test]
fn relations_in_the_robot_frame_go_right_behind_in_front_and_next_to() {
    let mut scene = pick_place_scene();
    scene.camera = None;
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    let box_centre = Vector2::new(0.25, -0.02);
    // (relation, expected centre): the box's half side + 5 cm + the cube's 2.5 cm.
    let cases = [
        (SpatialRelation::RightOf, Vector2::new(0.25, -0.02 - 0.125)),
        (SpatialRelation::Behind, Vector2::new(0.25 + 0.135, -0.02)),
        (
            SpatialRelation::InFrontOf,
            Vector2::new(0.25 - 0.135, -0.02),
        ),
    ];
    for (relation, expected) in cases {
        let target = RelationTarget {
            relation,
            reference: "black box".to_owned(),
            distance_m: None,
        };
        let placements = place(&scene, &robot, &grasp, PlaceTarget::Relation(&target)).unwrap();
        let t = placements[0].world_from_object.translation.vector;
        assert!((t.xy() - expected).norm() < 1e-9, "{relation:?}: {t}");
        assert_eq!(placements[0].support, "surface:table_a");
    }
    // Next to: from the box towards the UR3's base at (0, 0.25).
    let next_to = RelationTarget {
        relation: SpatialRelation::NextTo,
        reference: "black box".to_owned(),
        distance_m: None,
    };
    let placements = place(&scene, &robot, &grasp, PlaceTarget::Relation(&next_to)).unwrap();
    let t = placements[0].world_from_object.translation.vector.xy();
    let towards = (Vector2::new(0.0, 0.25) - box_centre).normalize();
    let offset = t - box_centre;
    assert!((offset.normalize() - towards).norm() < 1e-9);
    let black_box = scene
        .objects
        .iter()
        .find(|o| o.label == "black box")
        .unwrap();
    let shape = object_shape(&scene, "orange cube");
    let gap = object_footprint(black_box)
        .distance_to(&shape_footprint(&shape, &placements[0].world_from_object));
    assert!(gap >= 0.05 - 1e-9, "at least the default 5 cm clear: {gap}");
}

#[test]
fn the_open_jaws_at_the_release_turn_the_placement_away_from_a_neighbour() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    let jaws = |p: &Placement| p.world_from_tcp.rotation * Vector3::y();
    // The first grasp's jaws close along world y.
    assert!((grasp.world_from_tcp.rotation * Vector3::y()).x.abs() < 1e-9);
    // 1.5 cm from the green cube along y: the cube clears the 1 cm gap, but the jaws opening
    // along y would reach into the green cube; turned a quarter they open along x.
    let placements = place(
        &scene,
        &robot,
        &grasp,
        PlaceTarget::Point([0.15, 0.485, 0.75]),
    )
    .unwrap();
    assert_eq!(placements.len(), 2);
    for p in &placements {
        assert!(jaws(p).y.abs() < 1e-9, "jaws along x: {}", jaws(p));
    }
}

#[test]
fn on_a_surface_id_is_anywhere_free_on_that_surface() {
    let scene = pick_place_scene();
    let (robot, grasp) = first_grasp(&scene, "ur3", "orange cube");
    let on_table = RelationTarget {
        relation: SpatialRelation::On,
        reference: "table_b".to_owned(),
        distance_m: None,
    };
    let by_relation = place(&scene, &robot, &grasp, PlaceTarget::Relation(&on_table)).unwrap();
    let by_surface = place(&scene, &robot, &grasp, PlaceTarget::Surface("table_b")).unwrap();
    assert_eq!(by_relation, by_surface);
    // Left of a surface means nothing: the reference must be an object.
    let left_of_table = RelationTarget {
        relation: SpatialRelation::LeftOf,
        ..on_table
    };
    assert!(matches!(
        place(&scene, &robot, &grasp, PlaceTarget::Relation(&left_of_table)),
        Err(RejectionReason::UnknownObject { label, .. }) if label == "table_b"
    ));
}
