//! Pinhole camera: pixel → world ray `R_u(t) = o + t·d(u)` and world point → pixel.
//!
//! The camera's optical frame (REP-103) has z forward along the viewing direction, x right
//! and y down in the image. With intrinsics `fx, fy, cx, cy`, pixel `(u, v)` looks along
//! `((u − cx)/fx, (v − cy)/fy, 1)` in that frame; `world_from_camera` takes it to the world.

use nalgebra::{Point3, Unit, Vector3};
use orcestra_plan::{Camera, ImageSize};
use serde::{Deserialize, Serialize};

use crate::GroundingError;

/// Nearest depth in front of the camera that [`project`] accepts, m.
const MIN_DEPTH: f64 = 1e-9;

/// A half-line in the world frame: `R(t) = origin_world + t · direction_world`, `t ≥ 0`,
/// with a unit direction so `t` is the distance in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldRay {
    /// Start of the ray (the camera's optical centre for pixel rays), world frame, m.
    pub origin_world: Point3<f64>,
    /// Unit direction, world frame.
    pub direction_world: Unit<Vector3<f64>>,
}

impl WorldRay {
    /// A ray from `origin_world` along `direction_world` (normalized here). Rejects
    /// non-finite numbers and a zero direction.
    pub fn new(
        origin_world: Point3<f64>,
        direction_world: Vector3<f64>,
    ) -> Result<WorldRay, GroundingError> {
        if !origin_world.coords.iter().all(|c| c.is_finite()) {
            return Err(GroundingError::InvalidRay {
                reason: format!("origin {origin_world} is not finite"),
            });
        }
        if !direction_world.iter().all(|c| c.is_finite()) {
            return Err(GroundingError::InvalidRay {
                reason: format!("direction {direction_world} is not finite"),
            });
        }
        let direction_world =
            Unit::try_new(direction_world, 1e-12).ok_or_else(|| GroundingError::InvalidRay {
                reason: "direction is zero".to_owned(),
            })?;
        Ok(WorldRay {
            origin_world,
            direction_world,
        })
    }

    /// The point at distance `t` along the ray, world frame.
    pub fn at(&self, t: f64) -> Point3<f64> {
        self.origin_world + self.direction_world.into_inner() * t
    }
}

/// Checks that `camera` can map pixels to rays: finite, positive focal lengths, a finite
/// principal point, a non-empty image.
pub fn check_camera(camera: &Camera) -> Result<(), GroundingError> {
    let k = &camera.intrinsics;
    if !(k.fx.is_finite() && k.fx > 0.0 && k.fy.is_finite() && k.fy > 0.0) {
        return Err(GroundingError::InvalidCamera {
            reason: format!(
                "focal lengths fx = {}, fy = {} must be finite and positive",
                k.fx, k.fy
            ),
        });
    }
    if !(k.cx.is_finite() && k.cy.is_finite()) {
        return Err(GroundingError::InvalidCamera {
            reason: format!("principal point ({}, {}) is not finite", k.cx, k.cy),
        });
    }
    if camera.image_size.width == 0 || camera.image_size.height == 0 {
        return Err(GroundingError::InvalidCamera {
            reason: format!(
                "image size {}×{} is empty",
                camera.image_size.width, camera.image_size.height
            ),
        });
    }
    Ok(())
}

/// The world ray through `pixel` (continuous pixel coordinates, see [`crate::image`]).
///
/// The pixel need not lie inside the image (the ray is defined anyway); it must be finite.
pub fn pixel_ray(camera: &Camera, pixel: [f64; 2]) -> Result<WorldRay, GroundingError> {
    check_camera(camera)?;
    let [u, v] = pixel;
    if !(u.is_finite() && v.is_finite()) {
        return Err(GroundingError::NonFinite {
            what: if u.is_finite() { "v" } else { "u" },
            value: if u.is_finite() { v } else { u },
        });
    }
    let k = &camera.intrinsics;
    let direction_camera = Vector3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
    let direction_world = camera.world_from_camera.rotation * direction_camera;
    let origin_world = Point3::from(camera.world_from_camera.translation.vector);
    WorldRay::new(origin_world, direction_world)
}

/// The pixel where the world point `point_world` appears, or `None` when it lies behind (or
/// on) the camera's image plane or the camera is invalid. The pixel may lie outside the
/// image; see [`in_image`].
pub fn project(camera: &Camera, point_world: &Point3<f64>) -> Option<[f64; 2]> {
    check_camera(camera).ok()?;
    let p_camera = camera
        .world_from_camera
        .inverse_transform_point(point_world);
    if !(p_camera.z.is_finite() && p_camera.z > MIN_DEPTH) {
        return None;
    }
    let k = &camera.intrinsics;
    let pixel = [
        k.fx * p_camera.x / p_camera.z + k.cx,
        k.fy * p_camera.y / p_camera.z + k.cy,
    ];
    (pixel[0].is_finite() && pixel[1].is_finite()).then_some(pixel)
}

/// Whether `pixel` lies inside an image of `size` (edges included).
pub fn in_image(size: ImageSize, pixel: [f64; 2]) -> bool {
    (0.0..=f64::from(size.width)).contains(&pixel[0])
        && (0.0..=f64::from(size.height)).contains(&pixel[1])
}
