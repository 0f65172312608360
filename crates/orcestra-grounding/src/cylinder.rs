//! Closed-form ray cast against an upright (local z) capped cylinder.
//!
//! parry casts rays on cylinders through its generic support-map (GJK) routine: correct, but
//! iterative — about 0.2 µs typically and over 5 µs near the silhouette (p99, measured), which
//! alone would break the 5 µs ray-query budget. The quadratic below is exact and costs tens
//! of nanoseconds. parry's BVH still does the broad phase; only this leaf test is ours.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::Ray;

/// A solid cylinder along its local z axis, centred on its frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ZCylinder {
    pub(crate) radius: f64,
    pub(crate) half_height: f64,
}

impl ZCylinder {
    /// First `t ∈ [0, max_t]` where `ray` (world) meets the solid cylinder at `pose`, with the
    /// outward normal there (world). A ray starting inside hits at `t = 0`, normal `-dir`.
    pub(crate) fn cast(&self, pose: &Pose, ray: &Ray, max_t: f64) -> Option<(f64, Vector)> {
        let o = pose.inverse_transform_point(ray.origin);
        let d = pose.rotation.inverse() * ray.dir;
        let (r, h) = (self.radius, self.half_height);
        let r2 = r * r;
        if o.x * o.x + o.y * o.y <= r2 && o.z.abs() <= h {
            return Some((0.0, -ray.dir.normalize_or_zero()));
        }
        let mut best: Option<(f64, Vector)> = None;
        let mut consider = |t: f64, n: Vector| {
            if t >= 0.0 && t <= max_t && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, n));
            }
        };
        // Side: (ox + t dx)² + (oy + t dy)² = r², entering root only.
        let a = d.x * d.x + d.y * d.y;
        if a > 1e-18 {
            let b = o.x * d.x + o.y * d.y; // half of the linear coefficient
            let c = o.x * o.x + o.y * o.y - r2;
            let disc = b * b - a * c;
            if disc >= 0.0 {
                let t = (-b - disc.sqrt()) / a;
                let z = o.z + t * d.z;
                if z.abs() <= h {
                    let p = o + d * t;
                    consider(t, Vector::new(p.x / r, p.y / r, 0.0));
                }
            }
        }
        // Caps: the plane z = ±h faced by the ray, inside the disc.
        if d.z.abs() > 1e-18 {
            let cap = if o.z > 0.0 { h } else { -h };
            let t = (cap - o.z) / d.z;
            let p = o + d * t;
            if p.x * p.x + p.y * p.y <= r2 {
                consider(t, Vector::new(0.0, 0.0, cap.signum()));
            }
        }
        best.map(|(t, n)| (t, pose.rotation * n))
    }

    /// World AABB of the cylinder at `pose`.
    pub(crate) fn aabb(&self, pose: &Pose) -> Aabb {
        let axis = pose.rotation * Vector::Z;
        let extent =
            |a: f64| self.radius * (1.0 - a * a).max(0.0).sqrt() + self.half_height * a.abs();
        let half = Vector::new(extent(axis.x), extent(axis.y), extent(axis.z));
        Aabb::new(pose.translation - half, pose.translation + half)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Rotation;
    use parry3d_f64::query::RayCast;
    use parry3d_f64::shape::{Cylinder, Shape};

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }

    #[test]
    fn matches_parry_cylinder() {
        let cyl = ZCylinder {
            radius: 0.1,
            half_height: 0.2,
        };
        let parry_cyl = Cylinder::new(0.2, 0.1);
        let pose = Pose::from_parts(
            Vector::new(1.0, 0.2, 0.3),
            Rotation::from_xyzw(0.3, 0.2, 0.1, 0.9).normalize(),
        );
        // parry's cylinder axis is y: turn it onto our z.
        let parry_pose =
            pose * Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
        let mut s = 7u64;
        let mut hits = 0;
        for _ in 0..5000 {
            let ray = Ray::new(
                Vector::new(-1.0, lcg(&mut s), lcg(&mut s)),
                Vector::new(4.0, lcg(&mut s), lcg(&mut s)).normalize(),
            );
            let ours = cyl.cast(&pose, &ray, f64::MAX);
            let theirs = parry_cyl.cast_ray_and_get_normal(&parry_pose, &ray, f64::MAX, true);
            match (ours, theirs) {
                (Some((t, n)), Some(hit)) => {
                    hits += 1;
                    assert!(
                        (t - hit.time_of_impact).abs() < 1e-6,
                        "{t} vs {}",
                        hit.time_of_impact
                    );
                    if (n - hit.normal).length() >= 1e-3 {
                        // Normals may differ only on the rim between side and cap.
                        let p = pose.inverse_transform_point(ray.point_at(t));
                        let rim = ((p.x * p.x + p.y * p.y).sqrt() - 0.1).abs() < 1e-6
                            && (p.z.abs() - 0.2).abs() < 1e-6;
                        assert!(rim, "normals {n} vs {} at {p}", hit.normal);
                    }
                }
                (None, None) => {}
                // Grazing rays may differ within parry's tolerance.
                (a, b) => {
                    let t = a
                        .map(|a| a.0)
                        .or(b.map(|b| b.time_of_impact))
                        .unwrap_or(0.0);
                    let p = pose.inverse_transform_point(ray.point_at(t));
                    let edge = ((p.x * p.x + p.y * p.y).sqrt() - 0.1)
                        .abs()
                        .min((p.z.abs() - 0.2).abs());
                    assert!(edge < 1e-6, "disagreement away from an edge: {a:?} {b:?}");
                }
            }
        }
        assert!(hits > 200, "{hits}");
        let aabb = cyl.aabb(&pose);
        let parry_aabb = parry_cyl.compute_aabb(&parry_pose);
        assert!((aabb.mins - parry_aabb.mins).length() < 1e-9);
        assert!((aabb.maxs - parry_aabb.maxs).length() < 1e-9);
    }

    #[test]
    fn inside_and_behind() {
        let cyl = ZCylinder {
            radius: 0.1,
            half_height: 0.2,
        };
        let pose = Pose::IDENTITY;
        let inside = Ray::new(Vector::ZERO, Vector::X);
        assert_eq!(cyl.cast(&pose, &inside, 10.0).map(|h| h.0), Some(0.0));
        let away = Ray::new(Vector::new(1.0, 0.0, 0.0), Vector::X);
        assert!(cyl.cast(&pose, &away, 10.0).is_none());
        let down = Ray::new(Vector::new(0.0, 0.05, 1.0), Vector::new(0.0, 0.0, -1.0));
        let (t, n) = cyl.cast(&pose, &down, 10.0).expect("top cap");
        assert!((t - 0.8).abs() < 1e-12 && (n - Vector::Z).length() < 1e-12);
        assert!(cyl.cast(&pose, &down, 0.5).is_none(), "beyond max_t");
    }
}
