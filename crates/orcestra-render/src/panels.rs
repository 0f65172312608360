//! World-space panel quads: flat rectangles in the world showing a texture (the operator's
//! egui panels in the headset), and the ray → panel-coordinate mapping a controller uses.
//!
//! A panel's plane is its local x–y plane, normal +z local, centre at the local origin.
//! Texture coordinates: `(u, v) = (0, 0)` at the **top-left** corner (local `(−w/2, +h/2)`),
//! `u` grows towards local +x, `v` towards local −y, `(1, 1)` at the bottom-right corner —
//! the usual image convention, so an egui texture shows upright when the panel's +y is up.
//! The renderer draws with exactly [`PanelQuad::uv_at_local`], and [`PanelQuad::uv_of_ray`]
//! inverts it, so pointing and drawing always agree.

use nalgebra::{Isometry3, Point3, Vector3};

/// Which texture a panel shows (see [`crate::Renderer::set_panel_texture`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PanelId(pub u32);

/// A textured rectangle in the world (z up, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelQuad {
    /// The texture it shows; a panel whose texture is not set is not drawn.
    pub id: PanelId,
    /// World from panel: the panel lies in its local x–y plane, centred at the origin.
    pub world_from_panel: Isometry3<f64>,
    /// Extent along local x, m.
    pub width_m: f64,
    /// Extent along local y, m.
    pub height_m: f64,
}

impl PanelQuad {
    /// Whether it can be drawn or hit: finite pose, positive finite size.
    pub fn is_valid(&self) -> bool {
        let p = &self.world_from_panel;
        let finite = p.translation.vector.iter().all(|v| v.is_finite())
            && p.rotation.coords.iter().all(|v| v.is_finite());
        finite
            && self.width_m.is_finite()
            && self.height_m.is_finite()
            && self.width_m > 0.0
            && self.height_m > 0.0
    }

    /// Texture coordinates of a point of the panel plane given in panel coordinates
    /// (`z` ignored); outside `0..=1` when the point is off the panel.
    pub fn uv_at_local(&self, local: &Point3<f64>) -> [f64; 2] {
        [local.x / self.width_m + 0.5, 0.5 - local.y / self.height_m]
    }

    /// The world point at texture coordinates `uv`.
    pub fn world_at_uv(&self, uv: [f64; 2]) -> Point3<f64> {
        let local = Point3::new(
            (uv[0] - 0.5) * self.width_m,
            (0.5 - uv[1]) * self.height_m,
            0.0,
        );
        self.world_from_panel * local
    }

    /// The corners in world coordinates with their texture coordinates: top-left,
    /// top-right, bottom-right, bottom-left.
    pub fn corners_world(&self) -> [(Point3<f64>, [f64; 2]); 4] {
        [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].map(|uv| (self.world_at_uv(uv), uv))
    }

    /// Where a ray meets the panel: the distance along the ray (in units of `direction`'s
    /// length, so metres for a unit direction) and the texture coordinates of the hit,
    /// both sides of the panel counting. `None` when the ray is parallel to the plane, the
    /// plane is behind the origin, the hit is outside the rectangle, or an input is not
    /// finite. Edges count as hits (within 1e-9, clamped).
    pub fn uv_of_ray(
        &self,
        origin_world: &Point3<f64>,
        direction_world: &Vector3<f64>,
    ) -> Option<(f64, [f64; 2])> {
        if !self.is_valid()
            || !origin_world.iter().all(|v| v.is_finite())
            || !direction_world.iter().all(|v| v.is_finite())
        {
            return None;
        }
        let panel_from_world = self.world_from_panel.inverse();
        let o = panel_from_world * origin_world;
        let d = panel_from_world * direction_world;
        if d.z.abs() <= 1e-12 * d.norm().max(1e-300) {
            return None;
        }
        let t = -o.z / d.z;
        if !t.is_finite() || t < 0.0 {
            return None;
        }
        let hit = o + d * t;
        let uv = self.uv_at_local(&hit);
        // Edges count (with rounding slack), reported clamped into 0..=1.
        const SLACK: f64 = 1e-9;
        let inside = |c: f64| (-SLACK..=1.0 + SLACK).contains(&c);
        (inside(uv[0]) && inside(uv[1])).then(|| (t, uv.map(|c| c.clamp(0.0, 1.0))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    /// A 0.8 × 0.5 m panel standing upright 2 m in front (+x) of the origin, facing −x
    /// (towards the origin), its +y up (world +z).
    fn upright() -> PanelQuad {
        // Local x → world −y, local y → world +z, local z (normal) → world −x.
        let rotation =
            UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), Vector3::z(), -Vector3::x()]);
        PanelQuad {
            id: PanelId(1),
            world_from_panel: Isometry3::from_parts(Translation3::new(2.0, 0.0, 1.0), rotation),
            width_m: 0.8,
            height_m: 0.5,
        }
    }

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
    }

    #[test]
    fn centre_is_half_half() {
        let p = upright();
        let (t, uv) = p
            .uv_of_ray(&Point3::new(0.0, 0.0, 1.0), &Vector3::x())
            .expect("hit");
        assert!((t - 2.0).abs() < 1e-9);
        assert!(close(uv, [0.5, 0.5]), "{uv:?}");
    }

    #[test]
    fn corners_follow_the_convention() {
        let p = upright();
        // Seen from the origin looking +x, world +y is to the left: the top-left corner
        // (local −x/2, +y/2) is at world y = +0.4, z = 1.25.
        let tl = p.world_at_uv([0.0, 0.0]);
        assert!((tl - Point3::new(2.0, 0.4, 1.25)).norm() < 1e-9, "{tl:?}");
        for (corner, uv) in p.corners_world() {
            let o = Point3::new(0.0, 0.0, 1.0);
            let (_, hit) = p.uv_of_ray(&o, &(corner - o)).expect("corner hit");
            assert!(close(hit, uv), "{hit:?} vs {uv:?}");
        }
        let (_, uv) = p
            .uv_of_ray(&Point3::new(0.0, 0.2, 1.0), &Vector3::x())
            .expect("hit");
        assert!(close(uv, [0.25, 0.5]), "{uv:?}");
    }

    #[test]
    fn miss_parallel_and_behind() {
        let p = upright();
        // Beside the rectangle.
        assert!(
            p.uv_of_ray(&Point3::new(0.0, 0.5, 1.0), &Vector3::x())
                .is_none()
        );
        // Parallel to the plane.
        assert!(
            p.uv_of_ray(&Point3::new(0.0, 0.0, 1.0), &Vector3::y())
                .is_none()
        );
        // Panel behind the origin.
        assert!(
            p.uv_of_ray(&Point3::new(3.0, 0.0, 1.0), &Vector3::x())
                .is_none()
        );
        // From behind the panel, pointing at it: a hit, same coordinates.
        let (t, uv) = p
            .uv_of_ray(&Point3::new(3.0, 0.2, 1.0), &-Vector3::x())
            .expect("back side hit");
        assert!((t - 1.0).abs() < 1e-9 && close(uv, [0.25, 0.5]));
        // Non-finite input.
        assert!(
            p.uv_of_ray(&Point3::new(f64::NAN, 0.0, 1.0), &Vector3::x())
                .is_none()
        );
        let mut degenerate = p;
        degenerate.width_m = 0.0;
        assert!(
            degenerate
                .uv_of_ray(&Point3::new(0.0, 0.0, 1.0), &Vector3::x())
                .is_none()
        );
    }
}
