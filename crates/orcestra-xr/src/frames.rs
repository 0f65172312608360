//! OpenXR poses (y-up reference spaces) to orcestra's world (z-up). The axis conversion
//! itself is `orcestra_render::frames::render_from_world` (the one owner); this module only
//! composes it with the anchor that places the world in the room.

use nalgebra::{Isometry3, Matrix4, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use openxr as xr;
use orcestra_render::frames::render_from_world;

/// An OpenXR pose as an isometry (same frame, y-up).
pub fn isometry_of_pose(pose: &xr::Posef) -> Isometry3<f64> {
    let (p, o) = (pose.position, pose.orientation);
    let q = Quaternion::new(o.w as f64, o.x as f64, o.y as f64, o.z as f64);
    Isometry3::from_parts(
        Translation3::new(p.x as f64, p.y as f64, p.z as f64),
        UnitQuaternion::try_new(q, 1e-9).unwrap_or_else(UnitQuaternion::identity),
    )
}

/// Where the world stands in the reference space: `world_from_stage` for an operator whose
/// stage origin (the floor under the headset's start) is at `standing_world` (z ignored:
/// the stage floor is the world floor at `floor_z`), facing `facing_yaw` (rad, about world
/// z; 0 looks along world +x).
pub fn world_from_stage(
    standing_world: Point3<f64>,
    floor_z: f64,
    facing_yaw: f64,
) -> Isometry3<f64> {
    // With the identity anchor, stage −z (forward) is world +y (render_from_world maps world
    // +y to render −z), i.e. yaw π/2; turn by the difference.
    let yaw = facing_yaw - std::f64::consts::FRAC_PI_2;
    Isometry3::from_parts(
        Translation3::new(standing_world.x, standing_world.y, floor_z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    ) * render_from_world().inverse()
}

/// The renderer's `view_from_world` for an eye at `stage_from_eye`.
pub fn view_from_world(
    stage_from_eye: &Isometry3<f64>,
    world_from_stage: &Isometry3<f64>,
) -> Matrix4<f32> {
    // view_from_world = view_from_stage · stage_from_world, where view = eye (−z forward, y up).
    let eye_from_world = stage_from_eye.inverse() * world_from_stage.inverse();
    eye_from_world.to_homogeneous().cast::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_up_is_world_up_and_forward_follows_the_yaw() {
        let a = world_from_stage(Point3::new(1.0, 2.0, 0.0), 0.0, 0.0);
        let up = a * Vector3::y();
        assert!((up - Vector3::z()).norm() < 1e-12, "{up}");
        let forward = a * -Vector3::z();
        assert!((forward - Vector3::x()).norm() < 1e-12, "{forward}");
        let head = a * Point3::new(0.0, 1.6, 0.0);
        assert!((head - Point3::new(1.0, 2.0, 1.6)).norm() < 1e-12, "{head}");
    }

    #[test]
    fn the_eye_view_matches_a_look_at_from_the_same_place() {
        let anchor = world_from_stage(Point3::new(0.0, 0.0, 0.0), 0.0, 0.0);
        let eye = Isometry3::translation(0.0, 1.5, 0.0);
        let v = view_from_world(&eye, &anchor);
        // A point 2 m ahead of the eye in the world (+x) is on the view's −z axis.
        let p = v * nalgebra::Vector4::new(2.0, 0.0, 1.5, 1.0);
        assert!(
            (p.x.abs() + p.y.abs()) < 1e-6 && (p.z + 2.0).abs() < 1e-6,
            "{p}"
        );
    }
}
