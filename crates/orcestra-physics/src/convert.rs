//! The one boundary between orcestra's math (`nalgebra`, f64) and rapier's (glam via
//! `glamx`, f64 flavour). Every other module speaks nalgebra and calls these functions;
//! nothing else in the crate touches glam types directly except to pass them on to rapier.

use nalgebra::{Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DMat3, DQuat, DVec3};
use rapier3d_f64::math::Pose;

/// nalgebra vector → rapier vector.
pub fn vec_to_rapier(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

/// rapier vector → nalgebra vector.
pub fn vec_from_rapier(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra rotation → rapier rotation.
pub fn rot_to_rapier(q: &UnitQuaternion<f64>) -> DQuat {
    let q = q.quaternion();
    DQuat::from_xyzw(q.i, q.j, q.k, q.w)
}

/// rapier rotation → nalgebra rotation (renormalised).
pub fn rot_from_rapier(q: DQuat) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// `a_from_b` as an nalgebra isometry → the same transform as a rapier pose.
pub fn iso_to_pose(iso: &Isometry3<f64>) -> Pose {
    Pose::from_parts(
        vec_to_rapier(&iso.translation.vector),
        rot_to_rapier(&iso.rotation),
    )
}

/// A rapier pose → the same transform as an nalgebra isometry.
pub fn pose_to_iso(pose: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(vec_from_rapier(pose.translation)),
        rot_from_rapier(pose.rotation),
    )
}

/// nalgebra 3×3 matrix → rapier matrix (column-major on both sides).
pub fn mat_to_rapier(m: &Matrix3<f64>) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
        DVec3::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
        DVec3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_is_exact_enough() {
        let iso = Isometry3::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.3, -0.2, 1.1));
        let back = pose_to_iso(&iso_to_pose(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-12);
        // Same action on a point.
        let p = Vector3::new(0.1, 0.2, 0.3);
        let a = iso * nalgebra::Point3::from(p);
        let b = vec_from_rapier(iso_to_pose(&iso).transform_point(vec_to_rapier(&p)));
        assert!((a.coords - b).norm() < 1e-14);
    }

    #[test]
    fn matrix_keeps_layout() {
        let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        let r = mat_to_rapier(&m);
        let v = r * DVec3::new(1.0, 0.0, 0.0);
        assert_eq!((v.x, v.y, v.z), (1.0, 4.0, 7.0));
    }
}
