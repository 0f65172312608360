//! The one place where orcestra's world frame meets the renderer's frame.
//!
//! orcestra's world is right-handed with **z up** (REP-103, metres). The renderer, like
//! OpenXR reference spaces and the usual GPU camera conventions, is right-handed with
//! **y up**: a camera looks down its −z axis with +y up on screen.
//!
//! [`render_from_world`] maps world coordinates to render coordinates:
//! `(x_r, y_r, z_r) = (x_w, z_w, −y_w)` — a rotation of −90° about x, so no handedness flip.
//! Every vertex, instance transform, light direction and picking ray stays in the **world**
//! frame; only the view matrix carries the conversion (`view_from_world =
//! view_from_render · render_from_world`). An OpenXR front end composes its per-eye
//! `view_from_stage` (y-up) with `stage_from_world = render_from_world` (plus the anchor
//! that places the world in the room) and hands the result to the renderer; nothing else
//! in orcestra converts between the two conventions.

use nalgebra::{Isometry3, Matrix4, Point3, Translation3, UnitQuaternion, Vector3};

/// Rotation that maps world (z-up) coordinates into render (y-up) coordinates.
pub fn render_from_world() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
    )
}

/// [`render_from_world`] as a homogeneous `f32` matrix.
pub fn render_from_world_matrix() -> Matrix4<f32> {
    render_from_world().to_homogeneous().cast::<f32>()
}

/// A world point in render coordinates.
pub fn world_to_render_point(p: &Point3<f64>) -> Point3<f64> {
    render_from_world() * p
}

/// A world direction in render coordinates.
pub fn world_to_render_vector(v: &Vector3<f64>) -> Vector3<f64> {
    render_from_world() * v
}

/// A render-frame point back in world coordinates.
pub fn render_to_world_point(p: &Point3<f64>) -> Point3<f64> {
    render_from_world().inverse() * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_up_is_render_up_and_handedness_is_kept() {
        let up = world_to_render_vector(&Vector3::z());
        assert!((up - Vector3::y()).norm() < 1e-12);
        let x = world_to_render_vector(&Vector3::x());
        assert!((x - Vector3::x()).norm() < 1e-12);
        let y = world_to_render_vector(&Vector3::y());
        assert!((y + Vector3::z()).norm() < 1e-12);
        let m = render_from_world_matrix();
        assert!((m.fixed_view::<3, 3>(0, 0).determinant() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn round_trip() {
        let p = Point3::new(1.0, -2.0, 3.5);
        let back = render_to_world_point(&world_to_render_point(&p));
        assert!((back - p).norm() < 1e-12);
    }
}
