//! Image references: Qwen3-VL 0–1000 and pixels, clamping, bbox policies, typed errors;
//! cameras and scenes that cannot be grounded against.

mod common;

use nalgebra::{Point3, Vector3};
use orcestra_grounding::{
    GRASP_DEPTH_FRACTION, GroundingError, PointPolicy, SceneColliders, WorldRay, check_camera,
    image_ref_pixel, pixel_ray, project,
};
use orcestra_plan::{ImageCoordinates, ImageRef, ImageSize, ObjectShape, RobotModel, Scene};

const SIZE: ImageSize = ImageSize {
    width: 1280,
    height: 960,
};

fn px(
    image_ref: ImageRef,
    coordinates: ImageCoordinates,
    policy: PointPolicy,
) -> Result<[f64; 2], GroundingError> {
    image_ref_pixel(&image_ref, coordinates, SIZE, policy)
}

#[test]
fn normalized_coordinates_clamp_into_the_image() {
    let n = ImageCoordinates::Normalized1000;
    assert_eq!(
        px(ImageRef::Point([1005.0, 500.0]), n, PointPolicy::Centre),
        Ok([1280.0, 480.0])
    );
    assert_eq!(
        px(ImageRef::Point([-3.0, 1000.4]), n, PointPolicy::Centre),
        Ok([0.0, 960.0])
    );
    // A box partly past the edge is clamped corner by corner.
    assert_eq!(
        px(
            ImageRef::Bbox([900.0, 0.0, 1005.0, 100.0]),
            n,
            PointPolicy::Centre
        ),
        Ok([0.95 * 1280.0, 48.0])
    );
    // Far outside is a different convention or a garbled number, not an edge.
    assert!(matches!(
        px(ImageRef::Point([1500.0, 500.0]), n, PointPolicy::Centre),
        Err(GroundingError::OutsideImage {
            what: "x",
            max: 1000.0,
            ..
        })
    ));
    assert!(matches!(
        px(ImageRef::Point([10.0, -80.0]), n, PointPolicy::Centre),
        Err(GroundingError::OutsideImage { what: "y", .. })
    ));
}

#[test]
fn pixel_coordinates_pass_through_and_clamp() {
    let p = ImageCoordinates::Pixels;
    assert_eq!(
        px(ImageRef::Point([100.5, 200.25]), p, PointPolicy::Centre),
        Ok([100.5, 200.25])
    );
    assert_eq!(
        px(ImageRef::Point([1290.0, -5.0]), p, PointPolicy::Centre),
        Ok([1280.0, 0.0])
    );
    assert!(matches!(
        px(ImageRef::Point([5000.0, 5.0]), p, PointPolicy::Centre),
        Err(GroundingError::OutsideImage { .. })
    ));
}

#[test]
fn bbox_policies_pick_centre_or_upper_quarter() {
    let n = ImageCoordinates::Normalized1000;
    let bbox = ImageRef::Bbox([100.0, 200.0, 300.0, 600.0]);
    // Centre: (200, 400) normalized.
    assert_eq!(px(bbox.clone(), n, PointPolicy::Centre), Ok([256.0, 384.0]));
    // Grasp: horizontally centred, a quarter of the height down from the top: (200, 300).
    assert_eq!(GRASP_DEPTH_FRACTION, 0.25);
    assert_eq!(px(bbox, n, PointPolicy::Grasp), Ok([256.0, 288.0]));
    // A point reference ignores the policy.
    let point = ImageRef::Point([250.0, 250.0]);
    assert_eq!(
        px(point.clone(), n, PointPolicy::Grasp),
        px(point, n, PointPolicy::Centre)
    );
    // A zero-size box is a point.
    assert_eq!(
        px(
            ImageRef::Bbox([500.0, 500.0, 500.0, 500.0]),
            n,
            PointPolicy::Grasp
        ),
        Ok([640.0, 480.0])
    );
}

#[test]
fn nan_inf_and_degenerate_boxes_are_typed_errors() {
    let n = ImageCoordinates::Normalized1000;
    for policy in [PointPolicy::Centre, PointPolicy::Grasp] {
        assert!(matches!(
            px(ImageRef::Point([f64::NAN, 1.0]), n, policy),
            Err(GroundingError::NonFinite { what: "x", .. })
        ));
        assert!(matches!(
            px(ImageRef::Point([1.0, f64::NEG_INFINITY]), n, policy),
            Err(GroundingError::NonFinite { what: "y", .. })
        ));
        assert!(matches!(
            px(ImageRef::Bbox([1.0, 2.0, 3.0, f64::INFINITY]), n, policy),
            Err(GroundingError::NonFinite { what: "y2", .. })
        ));
        assert_eq!(
            px(ImageRef::Bbox([300.0, 200.0, 100.0, 600.0]), n, policy),
            Err(GroundingError::DegenerateBbox {
                bbox: [300.0, 200.0, 100.0, 600.0]
            })
        );
        assert_eq!(
            px(ImageRef::Bbox([100.0, 600.0, 300.0, 200.0]), n, policy),
            Err(GroundingError::DegenerateBbox {
                bbox: [100.0, 600.0, 300.0, 200.0]
            })
        );
        // Inverted beyond the edge: checked before clamping, so not silently a point.
        assert!(matches!(
            px(ImageRef::Bbox([1010.0, 0.0, 1005.0, 10.0]), n, policy),
            Err(GroundingError::DegenerateBbox { .. })
        ));
    }
    let empty = ImageSize {
        width: 0,
        height: 960,
    };
    assert!(matches!(
        image_ref_pixel(&ImageRef::Point([1.0, 1.0]), n, empty, PointPolicy::Centre),
        Err(GroundingError::InvalidCamera { .. })
    ));
}

#[test]
fn invalid_cameras_and_rays_are_typed_errors() {
    let mut camera = common::look_at(Point3::new(0.0, 0.0, 1.0), Point3::new(1.0, 0.0, 1.0));
    assert!(check_camera(&camera).is_ok());
    assert!(matches!(
        pixel_ray(&camera, [f64::NAN, 3.0]),
        Err(GroundingError::NonFinite { .. })
    ));
    camera.intrinsics.fx = 0.0;
    assert!(matches!(
        pixel_ray(&camera, [1.0, 1.0]),
        Err(GroundingError::InvalidCamera { .. })
    ));
    assert_eq!(project(&camera, &Point3::new(2.0, 0.0, 1.0)), None);
    camera.intrinsics.fx = 900.0;
    camera.intrinsics.cy = f64::NAN;
    assert!(check_camera(&camera).is_err());
    assert!(matches!(
        WorldRay::new(Point3::origin(), Vector3::zeros()),
        Err(GroundingError::InvalidRay { .. })
    ));
    assert!(matches!(
        WorldRay::new(Point3::new(f64::NAN, 0.0, 0.0), Vector3::x()),
        Err(GroundingError::InvalidRay { .. })
    ));
}

#[test]
fn invalid_scene_geometry_is_a_typed_error() {
    let mut scene = common::default_scene();
    scene.objects[0].shape = ObjectShape::Sphere { radius: -0.1 };
    assert!(matches!(
        SceneColliders::from_scene(&scene),
        Err(GroundingError::InvalidShape { what: "object", .. })
    ));
    let mut scene = common::default_scene();
    scene.surfaces[0].half_extents[1] = f64::NAN;
    assert!(matches!(
        SceneColliders::from_scene(&scene),
        Err(GroundingError::InvalidShape {
            what: "surface",
            ..
        })
    ));
    let mut scene = common::default_scene();
    scene.robots[0].joint_positions = vec![0.0; 3];
    assert!(matches!(
        SceneColliders::from_scene(&scene),
        Err(GroundingError::Robot { ref id, .. }) if id == "ur3"
    ));
    let mut scene = common::default_scene();
    scene.robots[0].joint_positions[2] = f64::INFINITY;
    assert!(matches!(
        SceneColliders::from_scene(&scene),
        Err(GroundingError::Robot { .. })
    ));
}

#[test]
fn unloadable_custom_urdf_is_skipped_and_meshes_are_boxes() {
    let mut scene = common::default_scene();
    let before = SceneColliders::from_scene(&scene).expect("builds").len();
    let mut custom = scene.robots[0].clone();
    custom.id = "custom".into();
    custom.model = RobotModel::Custom {
        urdf: "/nonexistent/robot.urdf".into(),
        embodiment: orcestra_plan::Embodiment::Manipulator,
        tip_link: None,
    };
    scene.robots.push(custom);
    scene.objects[0].shape = ObjectShape::Mesh {
        path: "cube.stl".into(),
        half_extents: [0.025, 0.025, 0.025],
    };
    let colliders = SceneColliders::from_scene(&scene).expect("builds without the custom robot");
    assert_eq!(colliders.len(), before);
}

#[test]
fn empty_scene_grounds_on_the_floor_only() {
    let scene = Scene::empty("empty", [2.0, 2.0]);
    let colliders = SceneColliders::from_scene(&scene).expect("builds");
    assert!(colliders.is_empty());
    let camera = common::look_at(Point3::new(0.0, -1.0, 1.0), Point3::new(0.0, 0.0, 0.0));
    let g = orcestra_grounding::ground_pixel(&colliders, &camera, [640.0, 480.0]).expect("floor");
    assert_eq!(g.hit, orcestra_grounding::Hit::Floor);
    assert!(g.world.coords.norm() < 1e-9);
}
