//! Closed-form IK of the UR geometry (UR3/5/10 and e-series): standard DH, joints 2–4
//! parallel, offset wrist. Eight branches: shoulder left/right × wrist up/down × elbow
//! up/down. Angles here are DH angles, the frame is the DH base (the UR controller's `base`)
//! and the tip is DH frame 6; `closed_form` maps to the URDF's `base_link` and `tool0`.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::closed_form::{Branches, clamp_unit, wrap};

/// UR DH lengths, m (a2, a3 negative as in the UR convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct UrParams {
    pub d1: f64,
    pub a2: f64,
    pub a3: f64,
    pub d4: f64,
    pub d5: f64,
    pub d6: f64,
}

/// The UR3 (CB3).
pub(crate) const UR3: UrParams = UrParams {
    d1: 0.1519,
    a2: -0.24365,
    a3: -0.21325,
    d4: 0.11235,
    d5: 0.08535,
    d6: 0.0819,
};

/// Standard DH link transform `Rz(θ) Tz(d) Tx(a) Rx(α)`.
fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> Isometry3<f64> {
    let (s, c) = theta.sin_cos();
    Isometry3::from_parts(
        Translation3::new(a * c, a * s, d),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha),
    )
}

impl UrParams {
    fn link(&self, i: usize, theta: f64) -> Isometry3<f64> {
        match i {
            0 => dh(theta, self.d1, 0.0, FRAC_PI_2),
            1 => dh(theta, 0.0, self.a2, 0.0),
            2 => dh(theta, 0.0, self.a3, 0.0),
            3 => dh(theta, self.d4, 0.0, FRAC_PI_2),
            4 => dh(theta, self.d5, 0.0, -FRAC_PI_2),
            _ => dh(theta, self.d6, 0.0, 0.0),
        }
    }

    /// `dh_base_from_dh6` at DH angles `theta`.
    pub(crate) fn fk(&self, theta: &[f64; 6]) -> Isometry3<f64> {
        (0..6).fold(Isometry3::identity(), |t, i| t * self.link(i, theta[i]))
    }

    /// All branches for `base_from_tip` (DH base to DH frame 6). `hint` supplies θ6 at the
    /// wrist singularity (sin θ5 = 0), where only θ4 + θ6 is determined. `Err(distance)` when
    /// no branch exists: how far (m) the wrist misses what the geometry allows.
    pub(crate) fn solve(
        &self,
        base_from_tip: &Isometry3<f64>,
        hint: &[f64; 6],
    ) -> Result<Branches, f64> {
        const EPS: f64 = 1e-9;
        let r = base_from_tip.rotation.to_rotation_matrix();
        // Columns of the target rotation: X = (xx, xy, ·), Y = (yx, yy, ·), Z.
        let (xx, xy) = (r[(0, 0)], r[(1, 0)]);
        let (yx, yy) = (r[(0, 1)], r[(1, 1)]);
        let zc = Vector3::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]);
        let p = base_from_tip.translation.vector;
        let p05 = p - zc * self.d6;
        let rxy = p05.x.hypot(p05.y);
        let d4 = self.d4;
        if rxy < d4.abs() * (1.0 - EPS) {
            return Err(d4.abs() - rxy);
        }
        let psi = p05.y.atan2(p05.x);
        let shoulder = clamp_unit(d4 / rxy).asin();
        let mut out = Branches::default();
        let mut miss = f64::INFINITY;
        let (l2, l3) = (self.a2.abs(), self.a3.abs());
        for (i1, t1) in [psi + shoulder, psi + PI - shoulder]
            .into_iter()
            .enumerate()
        {
            let (s1, c1) = t1.sin_cos();
            let c5 = (p.x * s1 - p.y * c1 - d4) / self.d6;
            if c5.abs() > 1.0 + EPS {
                miss = miss.min((c5.abs() - 1.0) * self.d6.abs());
                continue;
            }
            let t5a = clamp_unit(c5).acos();
            let t1_inv = self.link(0, t1).inverse();
            for (i5, t5) in [t5a, -t5a].into_iter().enumerate() {
                let s5 = t5.sin();
                let t6 = if s5.abs() > 1e-12 {
                    let xs = xx * s1 - xy * c1;
                    let ys = yx * s1 - yy * c1;
                    (-ys / s5).atan2(xs / s5)
                } else {
                    hint[5]
                };
                let t46 = self.link(4, t5) * self.link(5, t6);
                let t14 = t1_inv * base_from_tip * t46.inverse();
                let (px, py) = (t14.translation.x, t14.translation.y);
                let rho2 = px * px + py * py;
                let c3 = (rho2 - self.a2 * self.a2 - self.a3 * self.a3) / (2.0 * self.a2 * self.a3);
                if c3.abs() > 1.0 + EPS {
                    let rho = rho2.sqrt();
                    let d = if rho > l2 + l3 {
                        rho - (l2 + l3)
                    } else {
                        (l2 - l3).abs() - rho
                    };
                    miss = miss.min(d.max(0.0));
                    continue;
                }
                let t3a = clamp_unit(c3).acos();
                let x4 = t14.rotation * Vector3::x();
                for (i3, t3) in [t3a, -t3a].into_iter().enumerate() {
                    let (s3, c3) = t3.sin_cos();
                    let t2 = py.atan2(px) - (self.a3 * s3).atan2(self.a2 + self.a3 * c3);
                    let t4 = x4.y.atan2(x4.x) - t2 - t3;
                    let b = i1 * 4 + i5 * 2 + i3;
                    out.theta[b] = [wrap(t1), wrap(t2), wrap(t3), wrap(t4), wrap(t5), wrap(t6)];
                    out.valid[b] = true;
                }
            }
        }
        if out.valid.iter().any(|&v| v) {
            Ok(out)
        } else {
            Err(if miss.is_finite() {
                miss.max(1e-12)
            } else {
                1e-12
            })
        }
    }
}
