//! Helpers shared by the grounding tests.
#![allow(dead_code, unused_imports)]

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use orcestra_plan::{Camera, ImageSize, LabelledObject, PinholeIntrinsics};
pub use orcestra_test_support::default_scene;

/// A 1280×960 camera at `eye_world` looking at `target_world` (optical frame: z forward,
/// x right, y down; world z up).
pub fn look_at(eye_world: Point3<f64>, target_world: Point3<f64>) -> Camera {
    let z = (target_world - eye_world).normalize();
    let mut x = z.cross(&Vector3::z());
    if x.norm() < 1e-6 {
        x = z.cross(&Vector3::x());
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Camera {
        intrinsics: PinholeIntrinsics {
            fx: 900.0,
            fy: 900.0,
            cx: 640.0,
            cy: 480.0,
        },
        image_size: ImageSize {
            width: 1280,
            height: 960,
        },
        world_from_camera: Isometry3::from_parts(
            Translation3::from(eye_world.coords),
            UnitQuaternion::from_rotation_matrix(&rotation),
        ),
    }
}

/// The 8 corners of an object's bounding box, world frame.
pub fn bbox_corners_world(object: &LabelledObject) -> Vec<Point3<f64>> {
    let h = object.shape.half_extents();
    let mut corners = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                corners
                    .push(object.world_from_object * Point3::new(sx * h[0], sy * h[1], sz * h[2]));
            }
        }
    }
    corners
}

/// Whether `p_world` lies within the object's (oriented) bounding box enlarged by `margin`.
pub fn within_object_box(object: &LabelledObject, p_world: &Point3<f64>, margin: f64) -> bool {
    let p = object.world_from_object.inverse_transform_point(p_world);
    let h = object.shape.half_extents();
    (0..3).all(|i| p[i].abs() <= h[i] + margin)
}
