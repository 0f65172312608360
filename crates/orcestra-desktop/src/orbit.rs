//! The desktop camera: orbit around a target, pan, zoom; z up.

use nalgebra::{Point3, Vector3};
use orcestra_render::ViewCamera;

/// An orbit camera around `target` (world, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    /// Point orbited, world, m.
    pub target: Point3<f64>,
    /// Azimuth of the eye around world z, rad (0: eye on +x).
    pub yaw: f64,
    /// Elevation of the eye above the horizontal, rad.
    pub pitch: f64,
    /// Eye distance from the target, m.
    pub distance: f64,
    /// Vertical field of view, rad.
    pub fov_y: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Point3::new(0.2, 0.2, 0.8),
            yaw: -0.9,
            pitch: 0.55,
            distance: 2.6,
            fov_y: 50f64.to_radians(),
        }
    }
}

/// Largest pitch above or below the horizon, rad (looking straight down leaves no "up").
pub const MAX_PITCH: f64 = 1.45;

impl OrbitCamera {
    /// A camera looking from `eye` at `target`.
    pub fn looking(eye: Point3<f64>, target: Point3<f64>) -> Self {
        let d = eye - target;
        let distance = d.norm().max(0.05);
        OrbitCamera {
            target,
            yaw: d.y.atan2(d.x),
            // Kept off the poles, as orbiting keeps it: straight down has no "up".
            pitch: (d.z / distance)
                .clamp(-1.0, 1.0)
                .asin()
                .clamp(-MAX_PITCH, MAX_PITCH),
            distance,
            ..OrbitCamera::default()
        }
    }

    /// Eye position, world.
    pub fn eye(&self) -> Point3<f64> {
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        self.target + self.distance * Vector3::new(cp * cy, cp * sy, sp)
    }

    /// The render camera.
    pub fn view(&self) -> ViewCamera {
        ViewCamera {
            fov_y: self.fov_y,
            ..ViewCamera::look_at(self.eye(), self.target)
        }
    }

    /// Orbits by a mouse drag of `(dx, dy)` pixels.
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Pans the target by a drag of `(dx, dy)` pixels in a viewport `height` pixels high.
    pub fn pan(&mut self, dx: f64, dy: f64, height: f64) {
        let eye = self.eye();
        let forward = (self.target - eye).normalize();
        let right = forward
            .cross(&Vector3::z())
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::x);
        let up = right.cross(&forward);
        let per_pixel = 2.0 * self.distance * (0.5 * self.fov_y).tan() / height.max(1.0);
        self.target += (-dx * right + dy * up) * per_pixel;
    }

    /// Zooms by `steps` wheel notches (positive: closer).
    pub fn zoom(&mut self, steps: f64) {
        self.distance = (self.distance * 0.88f64.powf(steps)).clamp(0.1, 60.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looking_round_trips_and_controls_move_the_view() {
        let eye = Point3::new(2.0, -1.0, 1.5);
        let target = Point3::new(0.0, 0.5, 0.5);
        let mut cam = OrbitCamera::looking(eye, target);
        assert!((cam.eye() - eye).norm() < 1e-9);
        let d = cam.distance;
        cam.zoom(2.0);
        assert!(cam.distance < d);
        cam.pan(10.0, 0.0, 500.0);
        assert!((cam.target - target).norm() > 0.0);
        cam.orbit(0.0, 1000.0);
        assert!(cam.pitch <= 1.45);
    }
}
