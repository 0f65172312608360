//! Grounding end to end on the default scene: camera rays, colliders, floor fallback,
//! misses, labelled objects and the label-vs-ray rule.

mod common;

use common::{default_scene, look_at, within_object_box};
use nalgebra::{Point3, Vector3};
use orcestra_grounding::{
    ColliderTag, GroundingError, Hit, PointPolicy, SceneColliders, TargetRule, ground_grounding,
    ground_label, ground_pixel, in_image, pixel_ray, pixel_to_normalized, project,
};
use orcestra_plan::{Grounding, ImageCoordinates, ImageRef, Scene};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn colliders(scene: &Scene) -> SceneColliders {
    SceneColliders::from_scene(scene).expect("default scene builds colliders")
}

fn grounding(label: &str, image_ref: ImageRef) -> Grounding {
    Grounding {
        id: "g1".to_owned(),
        label: label.to_owned(),
        confidence: 0.9,
        image_ref,
        coordinates: ImageCoordinates::Normalized1000,
    }
}

/// The true normalized bbox of an object seen by `camera`: its projected bounding-box corners.
fn true_bbox_normalized(camera: &orcestra_plan::Camera, corners: &[Point3<f64>]) -> [f64; 4] {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for c in corners {
        let p = project(camera, c).expect("corner in front of the camera");
        let n = pixel_to_normalized(p, camera.image_size);
        b = [
            b[0].min(n[0]),
            b[1].min(n[1]),
            b[2].max(n[0]),
            b[3].max(n[1]),
        ];
    }
    b
}

#[test]
fn projection_and_ray_round_trip() {
    let scene = default_scene();
    let camera = scene.camera.clone().expect("default scene has a camera");
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for _ in 0..1000 {
        let pixel = [rng.random_range(0.0..1280.0), rng.random_range(0.0..960.0)];
        let ray = pixel_ray(&camera, pixel).expect("valid pixel");
        assert!((ray.direction_world.norm() - 1.0).abs() < 1e-12);
        let t = rng.random_range(0.1..20.0);
        let back = project(&camera, &ray.at(t)).expect("in front of the camera");
        assert!(
            (back[0] - pixel[0]).abs() < 1e-7 && (back[1] - pixel[1]).abs() < 1e-7,
            "{pixel:?} → {back:?}"
        );
    }
    // World point → pixel → ray passes through the point.
    for _ in 0..1000 {
        let p = Point3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.0..1.5),
        );
        let Some(pixel) = project(&camera, &p) else {
            continue;
        };
        let ray = pixel_ray(&camera, pixel).expect("valid pixel");
        let to_p = p - ray.origin_world;
        let along = to_p.dot(&ray.direction_world);
        assert!(along > 0.0);
        assert!((to_p - ray.direction_world.into_inner() * along).norm() < 1e-9);
    }
}

#[test]
fn project_is_none_behind_the_camera() {
    let camera = look_at(Point3::new(0.0, 0.0, 1.0), Point3::new(1.0, 0.0, 1.0));
    assert!(project(&camera, &Point3::new(2.0, 0.1, 1.0)).is_some());
    assert_eq!(project(&camera, &Point3::new(-2.0, 0.0, 1.0)), None);
    assert_eq!(
        project(&camera, &Point3::new(0.0, 0.5, 1.0)),
        None,
        "on the image plane"
    );
}

#[test]
fn ray_at_each_default_object_centre_hits_it_within_its_box() {
    let scene = default_scene();
    let colliders = colliders(&scene);
    assert_eq!(scene.objects.len(), 14);
    for object in &scene.objects {
        // A steep view from slightly in front, far enough to see the whole object.
        let centre = Point3::from(object.world_from_object.translation.vector);
        let size = object.shape.half_extents().into_iter().fold(0.0, f64::max);
        let eye = centre + Vector3::new(0.1, -0.1, 1.0) * (1.0 + 4.0 * size);
        let camera = look_at(eye, centre);
        let pixel = project(&camera, &centre).expect("centre in front");
        assert!(in_image(camera.image_size, pixel));
        let grounded = ground_pixel(&colliders, &camera, pixel).expect("hits something");
        assert_eq!(
            grounded.hit,
            Hit::Collider(ColliderTag::Object {
                label: object.label.clone()
            }),
            "{}",
            object.label
        );
        assert!(
            within_object_box(object, &grounded.world, 1e-3),
            "{}: hit {} outside its box",
            object.label,
            grounded.world
        );
        assert!(grounded.ray_t.is_some_and(|t| t > 0.0));
    }
}

#[test]
fn default_camera_sees_the_table_objects_and_reports_occlusion() {
    let scene = default_scene();
    let camera = scene.camera.clone().expect("camera");
    let colliders = colliders(&scene);
    for object in &scene.objects {
        let centre = Point3::from(object.world_from_object.translation.vector);
        let Some(pixel) = project(&camera, &centre).filter(|p| in_image(camera.image_size, *p))
        else {
            continue; // out of view: the crate, the drum, the cardboard box
        };
        let grounded = ground_pixel(&colliders, &camera, pixel).expect("hits something");
        // Either the ray hits the object itself, or something in front of it (occlusion):
        // then the hit lies nearer the camera than the object's centre.
        match &grounded.hit {
            Hit::Collider(ColliderTag::Object { label }) if label == &object.label => {}
            other => {
                let to_centre = (centre - camera.world_from_camera.translation.vector)
                    .coords
                    .norm();
                let t = grounded.ray_t.expect("a ray hit");
                assert!(
                    t < to_centre,
                    "{}: hit {other:?} behind the object",
                    object.label
                );
            }
        }
    }
}

#[test]
fn empty_floor_falls_back_to_the_floor_plane() {
    let scene = default_scene();
    let colliders = colliders(&scene);
    let target = Point3::new(1.5, -2.5, 0.0);
    let camera = look_at(Point3::new(1.5, -1.5, 1.5), target);
    let pixel = project(&camera, &target).expect("in front");
    let grounded = ground_pixel(&colliders, &camera, pixel).expect("floor");
    assert_eq!(grounded.hit, Hit::Floor);
    assert!(
        (grounded.world - target).norm() < 1e-9,
        "{}",
        grounded.world
    );
    assert_eq!(grounded.normal_world, Some(Vector3::z()));
}

#[test]
fn floor_outside_its_extent_and_the_sky_are_missed() {
    let scene = default_scene();
    let colliders = colliders(&scene);
    let sky = look_at(Point3::new(0.0, -3.0, 1.5), Point3::new(0.0, -4.0, 5.0));
    match ground_pixel(&colliders, &sky, [640.0, 480.0]) {
        Err(GroundingError::Missed {
            floor_plane_point: None,
            ..
        }) => {}
        other => panic!("expected a miss, got {other:?}"),
    }
    // Pointing at the floor plane 20 m away, beyond the 6 m half extent.
    let far = look_at(Point3::new(0.0, -5.0, 1.5), Point3::new(0.0, -20.0, 0.0));
    match ground_pixel(&colliders, &far, [640.0, 480.0]) {
        Err(GroundingError::Missed {
            floor_plane_point: Some(p),
            ..
        }) => assert!(p.y < -6.0),
        other => panic!("expected a miss, got {other:?}"),
    }
}

#[test]
fn robot_geometry_is_hit_at_the_ur3_base() {
    let scene = default_scene();
    let colliders = colliders(&scene);
    let ur3 = scene.robot("ur3").expect("ur3 placed");
    // The base cylinder spans 0..0.086 m above the base frame; aim at its middle from the
    // side opposite the table objects.
    let base = ur3.world_from_base * Point3::new(0.0, 0.0, 0.04);
    let camera = look_at(base + Vector3::new(-0.8, 0.3, 0.4), base);
    let pixel = project(&camera, &base).expect("in front");
    let grounded = ground_pixel(&colliders, &camera, pixel).expect("hits the base");
    match &grounded.hit {
        Hit::Collider(ColliderTag::Robot { id, link }) => {
            assert_eq!(id, "ur3");
            assert!(link.contains("base"), "link {link}");
        }
        other => panic!("expected the UR3, got {other:?}"),
    }
    // On the base cylinder (radius 0.064 m, 0.086 m tall).
    let local = ur3.world_from_base.inverse_transform_point(&grounded.world);
    assert!(
        local.xy().coords.norm() <= 0.064 + 1e-3 && (-1e-3..=0.087).contains(&local.z),
        "{local}"
    );
    // The robots without a joint vector in the scene (G1 at home, the Scout) are hit too.
    for (id, up) in [("g1", 0.25), ("scout", 0.15), ("kr600", 0.3)] {
        let robot = scene.robot(id).expect("placed");
        let aim = robot.world_from_base * Point3::new(0.0, 0.0, up);
        let camera = look_at(aim + Vector3::new(1.2, -1.2, 0.6), aim);
        let pixel = project(&camera, &aim).expect("in front");
        let grounded = ground_pixel(&colliders, &camera, pixel).expect("hits");
        assert!(
            matches!(&grounded.hit, Hit::Collider(ColliderTag::Robot { id: r, .. }) if r == id),
            "{id}: {:?}",
            grounded.hit
        );
    }
    // Every placed robot contributes geometry.
    for id in ["ur3", "kr600", "scout", "g1"] {
        assert!(
            colliders
                .colliders()
                .any(|c| matches!(&c.tag, ColliderTag::Robot { id: r, .. } if r == id)),
            "{id} has no colliders"
        );
    }
}

#[test]
fn tables_are_solid_blocks_from_the_floor() {
    let scene = default_scene();
    let colliders = colliders(&scene);
    let table = colliders
        .colliders()
        .find(|c| {
            c.tag
                == ColliderTag::Surface {
                    id: "table_a".into(),
                }
        })
        .expect("table_a collider");
    assert!((table.aabb_max_world.z - 0.75).abs() < 1e-9);
    assert!(table.aabb_min_world.z.abs() < 1e-9);
    // A horizontal ray under the table top still hits the table block.
    let camera = look_at(Point3::new(2.0, 0.0, 0.3), Point3::new(0.0, 0.0, 0.3));
    let grounded = ground_pixel(&colliders, &camera, [640.0, 480.0]).expect("hit");
    assert_eq!(
        grounded.hit,
        Hit::Collider(ColliderTag::Surface {
            id: "table_a".into()
        })
    );
    assert!((grounded.world.x - 0.55).abs() < 1e-9);
}

#[test]
fn labels_and_aliases_ground_to_stored_grasp_points() {
    let scene = default_scene();
    let milk = ground_label(&scene, "  Bottle Of MILK ").expect("label, any case");
    assert_eq!(
        milk.hit,
        Hit::KnownObject {
            label: "bottle of milk".into()
        }
    );
    let stored = scene
        .objects
        .iter()
        .find(|o| o.label == "bottle of milk")
        .unwrap();
    assert!((milk.world - stored.world_grasp_point()).norm() < 1e-12);
    assert_eq!(milk.ray_t, None);
    let by_alias = ground_label(&scene, "milk").expect("alias");
    assert_eq!(by_alias.world, milk.world);
    // Hammer: stored grasp point in its (yawed) frame.
    let hammer = scene
        .objects
        .iter()
        .find(|o| o.label == "hammer")
        .expect("hammer");
    assert_eq!(
        ground_label(&scene, "HAMMER").map(|p| p.world),
        Some(hammer.world_grasp_point())
    );
    // `cube` is the alias of two objects; `box` of four: not guessed.
    assert_eq!(ground_label(&scene, "cube"), None);
    assert_eq!(ground_label(&scene, "box"), None);
    assert_eq!(ground_label(&scene, "unicorn"), None);
}

#[test]
fn label_and_ray_precedence() {
    let scene = default_scene();
    let camera = scene.camera.clone().expect("camera");
    let colliders = colliders(&scene);
    let object = |label: &str| {
        scene
            .objects
            .iter()
            .find(|o| o.label == label)
            .expect("object")
    };
    let cube_bbox =
        true_bbox_normalized(&camera, &common::bbox_corners_world(object("orange cube")));

    // 1. Label names the object the ray hits: the ray hit point on it.
    let on = ground_grounding(
        &scene,
        &colliders,
        &camera,
        &grounding("orange cube", ImageRef::Bbox(cube_bbox)),
        PointPolicy::Centre,
    )
    .expect("grounded");
    assert_eq!(on.rule, TargetRule::RayOnNamedObject);
    assert_eq!(on.world, on.ray.as_ref().expect("ray").world);
    assert!(within_object_box(object("orange cube"), &on.world, 1e-3));
    assert_eq!(
        on.hit,
        Hit::Collider(ColliderTag::Object {
            label: "orange cube".into()
        })
    );
    // An ambiguous alias still counts when the ray hits one of its objects.
    let alias = ground_grounding(
        &scene,
        &colliders,
        &camera,
        &grounding("cube", ImageRef::Bbox(cube_bbox)),
        PointPolicy::Centre,
    )
    .expect("grounded");
    assert_eq!(alias.rule, TargetRule::RayOnNamedObject);
    assert_eq!(alias.known_object, None);

    // 2. Label names another object: its stored grasp point, and the ray hit is reported.
    let elsewhere = ground_grounding(
        &scene,
        &colliders,
        &camera,
        &grounding("hammer", ImageRef::Bbox(cube_bbox)),
        PointPolicy::Centre,
    )
    .expect("grounded");
    assert_eq!(elsewhere.rule, TargetRule::KnownObjectRayElsewhere);
    assert_eq!(elsewhere.world, object("hammer").world_grasp_point());
    assert_eq!(
        elsewhere.ray.as_ref().map(|p| &p.hit),
        Some(&Hit::Collider(ColliderTag::Object {
            label: "orange cube".into()
        }))
    );
    assert_eq!(
        elsewhere.hit,
        Hit::KnownObject {
            label: "hammer".into()
        }
    );

    // 3. The ray misses, the label is known: the stored grasp point.
    let sky = look_at(Point3::new(0.0, -3.0, 1.5), Point3::new(0.0, -4.0, 5.0));
    let missed = ground_grounding(
        &scene,
        &colliders,
        &sky,
        &grounding("hammer", ImageRef::Point([500.0, 500.0])),
        PointPolicy::Centre,
    )
    .expect("grounded by label");
    assert_eq!(missed.rule, TargetRule::KnownObjectRayMissed);
    assert_eq!(missed.ray, None);

    // 4. Unknown label: the ray alone; unknown label and a miss: an error.
    let unknown = ground_grounding(
        &scene,
        &colliders,
        &camera,
        &grounding("unicorn", ImageRef::Bbox(cube_bbox)),
        PointPolicy::Centre,
    )
    .expect("ray only");
    assert_eq!(unknown.rule, TargetRule::RayOnly);
    assert_eq!(unknown.world, on.world);
    let lost = ground_grounding(
        &scene,
        &colliders,
        &sky,
        &grounding("unicorn", ImageRef::Point([500.0, 500.0])),
        PointPolicy::Centre,
    );
    assert!(
        matches!(lost, Err(GroundingError::Missed { .. })),
        "{lost:?}"
    );
}

#[test]
fn grasp_policy_lands_nearer_the_top_than_centre() {
    let scene = default_scene();
    let camera = scene.camera.clone().expect("camera");
    let colliders = colliders(&scene);
    for label in ["bottle of milk", "black box", "yellow box", "blue cup"] {
        let object = scene
            .objects
            .iter()
            .find(|o| o.label == label)
            .expect("object");
        let bbox = true_bbox_normalized(&camera, &common::bbox_corners_world(object));
        let ground = |policy| {
            ground_grounding(
                &scene,
                &colliders,
                &camera,
                &grounding(label, ImageRef::Bbox(bbox)),
                policy,
            )
            .expect("grounded")
        };
        let centre = ground(PointPolicy::Centre);
        let grasp = ground(PointPolicy::Grasp);
        assert_eq!(grasp.rule, TargetRule::RayOnNamedObject, "{label}");
        let top = object.world_grasp_point();
        assert!(
            (grasp.world - top).norm() <= (centre.world - top).norm() + 1e-9,
            "{label}: grasp {} centre {} top {top}",
            grasp.world,
            centre.world
        );
    }
}

#[test]
fn malformed_references_are_typed_errors_even_with_a_known_label() {
    let scene = default_scene();
    let camera = scene.camera.clone().expect("camera");
    let colliders = colliders(&scene);
    let cases = [
        ImageRef::Point([f64::NAN, 10.0]),
        ImageRef::Bbox([0.0, 0.0, f64::INFINITY, 10.0]),
        ImageRef::Bbox([600.0, 100.0, 500.0, 200.0]),
        ImageRef::Point([2000.0, 10.0]),
    ];
    for image_ref in cases {
        let r = ground_grounding(
            &scene,
            &colliders,
            &camera,
            &grounding("hammer", image_ref.clone()),
            PointPolicy::Grasp,
        );
        assert!(
            matches!(
                r,
                Err(GroundingError::NonFinite { .. }
                    | GroundingError::DegenerateBbox { .. }
                    | GroundingError::OutsideImage { .. })
            ),
            "{image_ref:?} → {r:?}"
        );
    }
}

#[test]
fn hostile_numbers_never_panic() {
    let scene = default_scene();
    let camera = scene.camera.clone().expect("camera");
    let colliders = colliders(&scene);
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        f64::MIN,
        -0.0,
        1e-300,
        1000.0,
        1050.0,
        1050.0001,
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let pick = |rng: &mut ChaCha8Rng| {
        if rng.random_bool(0.3) {
            specials[rng.random_range(0..specials.len())]
        } else {
            rng.random_range(-200.0..1200.0)
        }
    };
    for _ in 0..2000 {
        let image_ref = if rng.random_bool(0.5) {
            ImageRef::Point([pick(&mut rng), pick(&mut rng)])
        } else {
            ImageRef::Bbox([
                pick(&mut rng),
                pick(&mut rng),
                pick(&mut rng),
                pick(&mut rng),
            ])
        };
        let mut g = grounding("cube", image_ref);
        if rng.random_bool(0.5) {
            g.coordinates = ImageCoordinates::Pixels;
        }
        let _ = ground_grounding(&scene, &colliders, &camera, &g, PointPolicy::Grasp);
        let _ = ground_pixel(&colliders, &camera, [pick(&mut rng), pick(&mut rng)]);
    }
}

#[test]
fn grasp_policy_retries_the_box_centre_for_thin_lying_objects() {
    // A hammer-like flat bar lying diagonally on a table, seen from an angle: the box's
    // upper-quarter point falls on the table beside it, the box centre on the bar.
    let mut scene = Scene::empty("thin", [3.0, 3.0]);
    scene.surfaces.push(orcestra_plan::SupportSurface {
        id: "table".into(),
        centre: [0.0, 0.0],
        height: 0.75,
        half_extents: [0.6, 0.4],
        yaw: 0.0,
        thickness: 0.04,
    });
    let mut bar = default_scene()
        .objects
        .into_iter()
        .find(|o| o.label == "hammer")
        .expect("hammer");
    bar.world_from_object = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 0.765),
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
    );
    scene.objects.push(bar.clone());
    let camera = look_at(Point3::new(1.0, 0.0, 1.5), Point3::new(0.0, 0.0, 0.765));
    let colliders = colliders(&scene);
    let bbox = true_bbox_normalized(&camera, &common::bbox_corners_world(&bar));
    let g = grounding("hammer", ImageRef::Bbox(bbox));

    // The grasp pixel alone lands on the table.
    let grasp_px = orcestra_grounding::image_ref_pixel(
        &g.image_ref,
        g.coordinates,
        camera.image_size,
        PointPolicy::Grasp,
    )
    .expect("pixel");
    let alone = ground_pixel(&colliders, &camera, grasp_px).expect("hit");
    assert_eq!(
        alone.hit,
        Hit::Collider(ColliderTag::Surface { id: "table".into() })
    );

    let target =
        ground_grounding(&scene, &colliders, &camera, &g, PointPolicy::Grasp).expect("grounded");
    assert_eq!(target.rule, TargetRule::RayOnNamedObject);
    assert_eq!(target.policy_used, PointPolicy::Centre);
    assert!(within_object_box(&bar, &target.world, 1e-3));

    // Without a label to check against, there is no retry: the table point stands.
    let anonymous = ground_grounding(
        &scene,
        &colliders,
        &camera,
        &grounding("thing", ImageRef::Bbox(bbox)),
        PointPolicy::Grasp,
    )
    .expect("grounded");
    assert_eq!(anonymous.rule, TargetRule::RayOnly);
    assert_eq!(anonymous.policy_used, PointPolicy::Grasp);
    assert_eq!(
        anonymous.hit,
        Hit::Collider(ColliderTag::Surface { id: "table".into() })
    );
}
