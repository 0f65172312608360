//! Closed-form IK of ortho-parallel arms with a spherical wrist (OPW: Brandstötter, Angerer,
//! Hofbaur 2014), the geometry of most industrial 6-axis arms (KUKA, ABB, Fanuc). Angles
//! here are OPW angles (zero = upper arm and forearm vertical), the frame is the OPW base
//! and the tip is the flange frame `c4` beyond the wrist centre along the last axis.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::closed_form::{Branches, clamp_unit, wrap};

/// OPW lengths, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OpwParams {
    pub a1: f64,
    pub a2: f64,
    pub b: f64,
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub c4: f64,
}

fn rz(t: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), t)
}

fn ry(t: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), t)
}

impl OpwParams {
    /// `base_from_flange` at OPW angles `theta`.
    pub(crate) fn fk(&self, theta: &[f64; 6]) -> Isometry3<f64> {
        let psi3 = self.a2.atan2(self.c3);
        let k = self.a2.hypot(self.c3);
        let [t1, t2, t3, t4, t5, t6] = *theta;
        let cx1 = self.c2 * t2.sin() + k * (t2 + t3 + psi3).sin() + self.a1;
        let cy1 = self.b;
        let cz1 = self.c2 * t2.cos() + k * (t2 + t3 + psi3).cos();
        let (s1, c1) = t1.sin_cos();
        let centre = Vector3::new(cx1 * c1 - cy1 * s1, cx1 * s1 + cy1 * c1, cz1 + self.c1);
        let r = rz(t1) * ry(t2 + t3) * rz(t4) * ry(t5) * rz(t6);
        let p = centre + r * Vector3::z() * self.c4;
        Isometry3::from_parts(
            Translation3::from(p),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }

    /// All branches for `base_from_flange`. `hint` supplies θ4 at the wrist singularity
    /// (sin θ5 = 0). `Err(distance)`: how far (m) the wrist centre misses the arm's reach.
    pub(crate) fn solve(
        &self,
        base_from_flange: &Isometry3<f64>,
        hint: &[f64; 6],
    ) -> Result<Branches, f64> {
        const EPS: f64 = 1e-9;
        let r = base_from_flange.rotation.to_rotation_matrix();
        let c = base_from_flange.translation.vector - r * Vector3::z() * self.c4;
        let planar2 = c.x * c.x + c.y * c.y - self.b * self.b;
        if planar2 < 0.0 {
            return Err((-planar2).sqrt());
        }
        let nx1 = planar2.sqrt() - self.a1;
        let tmp1 = c.y.atan2(c.x);
        let tmp2 = self.b.atan2(nx1 + self.a1);
        let theta1 = [tmp1 - tmp2, tmp1 + tmp2 - PI];
        let tmp3 = c.z - self.c1;
        let tmp4 = nx1 + 2.0 * self.a1;
        let kappa2 = self.a2 * self.a2 + self.c3 * self.c3;
        let k = kappa2.sqrt();
        let psi3 = self.a2.atan2(self.c3);
        let c2 = self.c2;
        // Arm plane in front of the shoulder (x' = nx1) and behind it (x' = -tmp4).
        let planes = [(nx1, theta1[0]), (-tmp4, theta1[1])];
        let mut out = Branches::default();
        let mut miss = f64::INFINITY;
        for (ip, &(xp, t1)) in planes.iter().enumerate() {
            let s2 = xp * xp + tmp3 * tmp3;
            let s = s2.sqrt();
            let cos_elbow = (s2 - c2 * c2 - kappa2) / (2.0 * c2 * k);
            if cos_elbow.abs() > 1.0 + EPS || s < 1e-12 {
                let d = if s > c2 + k {
                    s - (c2 + k)
                } else {
                    (c2 - k).abs() - s
                };
                miss = miss.min(d.max(0.0));
                continue;
            }
            let cos_shoulder = clamp_unit((s2 + c2 * c2 - kappa2) / (2.0 * s * c2));
            let elbow = clamp_unit(cos_elbow).acos();
            let shoulder = cos_shoulder.acos();
            let direction = xp.atan2(tmp3);
            let r0e = r.matrix();
            for (ie, sign) in [1.0, -1.0].into_iter().enumerate() {
                let t2 = direction - sign * shoulder;
                let t3 = sign * elbow - psi3;
                let r0c: Matrix3<f64> = (rz(t1) * ry(t2 + t3)).into_inner();
                let rce = r0c.transpose() * r0e;
                let s5 = rce[(0, 2)].hypot(rce[(1, 2)]);
                let t5 = s5.atan2(rce[(2, 2)]);
                let t4 = if s5 > 1e-12 {
                    rce[(1, 2)].atan2(rce[(0, 2)])
                } else {
                    hint[3]
                };
                let rest = (rz(t4) * ry(t5)).into_inner().transpose() * rce;
                let t6 = rest[(1, 0)].atan2(rest[(0, 0)]);
                let b = ip * 4 + ie * 2;
                out.theta[b] = [wrap(t1), wrap(t2), wrap(t3), wrap(t4), wrap(t5), wrap(t6)];
                out.theta[b + 1] = [
                    wrap(t1),
                    wrap(t2),
                    wrap(t3),
                    wrap(t4 + PI),
                    wrap(-t5),
                    wrap(t6 + PI),
                ];
                out.valid[b] = true;
                out.valid[b + 1] = true;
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
