//! Cartesian values in the vendors' conventions, computed the way their tools compute them
//! (the same branches as robodk's `Pose_2_UR` and `Pose_2_KUKA`, so singular cases agree).

use nalgebra::Isometry3;

/// A UR pose `[x, y, z, rx, ry, rz]`: metres and a rotation vector (axis·angle).
pub fn ur_pose(pose: &Isometry3<f64>) -> [f64; 6] {
    let m = pose.rotation.to_rotation_matrix();
    let r = m.matrix();
    let t = pose.translation.vector;
    let angle = ((r[(0, 0)] + r[(1, 1)] + r[(2, 2)] - 1.0) * 0.5)
        .clamp(-1.0, 1.0)
        .acos();
    let mut v = [
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ];
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    const TOLERANCE: f64 = 1e-8;
    if angle < TOLERANCE {
        v = [0.0; 3];
    } else if angle.sin().abs() < TOLERANCE || norm(&v) < TOLERANCE {
        // Near π: the axis from the largest diagonal element.
        let d = [r[(0, 0)], r[(1, 1)], r[(2, 2)]];
        let i = (0..3).fold(0, |best, k| if d[k] > d[best] { k } else { best });
        let mx = d[i];
        v = match i {
            0 => [r[(0, 0)] + 1.0, r[(1, 0)], r[(2, 0)]],
            1 => [r[(0, 1)], r[(1, 1)] + 1.0, r[(2, 1)]],
            _ => [r[(0, 2)], r[(1, 2)], r[(2, 2)] + 1.0],
        };
        let s = angle / (2.0 * (1.0 + mx)).max(0.0).sqrt();
        v = v.map(|c| c * s);
    } else {
        let n = norm(&v);
        v = v.map(|c| c / n * angle);
    }
    [t.x, t.y, t.z, v[0], v[1], v[2]]
}

/// A KUKA frame `{X, Y, Z, A, B, C}`: millimetres and Z-Y′-X″ Euler angles in degrees; at
/// B = ±90° the angle is put in A and C = 0.
pub fn kuka_frame(pose: &Isometry3<f64>) -> [f64; 6] {
    let m = pose.rotation.to_rotation_matrix();
    let h = m.matrix();
    let t = pose.translation.vector * 1000.0;
    let (a, b, c);
    if h[(2, 0)] > 1.0 - 1e-10 {
        b = -std::f64::consts::FRAC_PI_2;
        c = 0.0;
        a = (-h[(1, 2)]).atan2(h[(1, 1)]);
    } else if h[(2, 0)] < -1.0 + 1e-10 {
        b = std::f64::consts::FRAC_PI_2;
        c = 0.0;
        a = h[(1, 2)].atan2(h[(1, 1)]);
    } else {
        b = (-h[(2, 0)]).atan2((h[(0, 0)] * h[(0, 0)] + h[(1, 0)] * h[(1, 0)]).sqrt());
        a = h[(1, 0)].atan2(h[(0, 0)]);
        c = h[(2, 1)].atan2(h[(2, 2)]);
    }
    [
        t.x,
        t.y,
        t.z,
        a.to_degrees(),
        b.to_degrees(),
        c.to_degrees(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion, Vector3};

    #[test]
    fn a_half_turn_gets_the_axis_robodk_gives() {
        // Tool down and yawed (the UR3's q0 in its controller base): a half turn about
        // (1, 1, 0)/√2, p[..., 2.221441, 2.221441, 0] in the notes.
        let axis = nalgebra::Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0));
        let pose = Isometry3::from_parts(
            Translation3::new(-0.2986, -0.11235, 0.31365),
            UnitQuaternion::from_axis_angle(&axis, std::f64::consts::PI),
        );
        let p = ur_pose(&pose);
        let expected = [-0.2986, -0.11235, 0.31365, 2.221441, 2.221441, 0.0];
        for (a, b) in p.iter().zip(expected) {
            assert!((a - b).abs() < 1e-6, "{p:?}");
        }
    }

    #[test]
    fn tool_down_is_b_90_with_c_0() {
        let flange_down = Isometry3::from_parts(
            Translation3::new(1.525, 0.0, 2.0),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2),
        );
        let f = kuka_frame(&flange_down);
        assert!((f[0] - 1525.0).abs() < 1e-9 && (f[2] - 2000.0).abs() < 1e-9);
        assert!(
            (f[4] - 90.0).abs() < 1e-9 && f[5].abs() < 1e-12 && f[3].abs() < 1e-9,
            "{f:?}"
        );
    }
}
