//! The one place where nalgebra (orcestra's math) meets glam (parry 0.31's math, through
//! glamx). Everything public in this crate is nalgebra; parry types never leak out.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Rotation, Vector};

/// nalgebra isometry → parry pose.
pub(crate) fn pose_from_isometry(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.into_inner().coords; // [i, j, k, w]
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.x, q.y, q.z, q.w).normalize(),
    )
}

/// nalgebra point → parry vector.
pub(crate) fn vector_from_point(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// nalgebra vector → parry vector.
pub(crate) fn vector_from_vector3(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// parry vector → nalgebra point.
pub(crate) fn point_from_vector(v: Vector) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

/// parry vector → nalgebra vector.
pub(crate) fn vector3_from_vector(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// parry AABB → `(mins, maxs)` as nalgebra points.
pub(crate) fn aabb_corners(aabb: &Aabb) -> (Point3<f64>, Point3<f64>) {
    (point_from_vector(aabb.mins), point_from_vector(aabb.maxs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn pose_conversion_maps_points_like_nalgebra() {
        let iso = Isometry3::from_parts(
            Translation3::new(0.3, -1.2, 2.0),
            UnitQuaternion::from_euler_angles(0.4, -0.7, 2.1),
        );
        let pose = pose_from_isometry(&iso);
        let p = Point3::new(0.1, 0.2, -0.3);
        let ours = iso * p;
        let theirs = point_from_vector(pose * vector_from_point(&p));
        assert!((ours - theirs).norm() < 1e-12, "{ours} vs {theirs}");
    }
}
