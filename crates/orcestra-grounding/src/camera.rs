//! Pinhole camera: pixel → world ray `R_u(t) = o + t·d(u)` and world point → pixel.
//!
//! The camera's optical frame (REP-103) has z forward along the viewing direction, x right
//! and y down in the image. With intrinsics `fx, fy, cx, cy`, pixel `(u, v)` looks along
//! `((u − cx)/fx, (v − cy)/fy, 1)` in that frame; `world_from_camera` takes it to the world.

use nalgebra::{Point3, Unit, Vector3};
use orcestra_plan::Camera;
use serde::{Deserialize, Serialize};

use crate::GroundingError;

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

/// Checks that `camera` can map pixels to rays ([`orcestra_plan::image::check_camera`]).
pub fn check_camera(camera: &Camera) -> Result<(), GroundingError> {
    orcestra_plan::image::check_camera(camera).map_err(|e| GroundingError::InvalidCamera {
        reason: e.to_string(),
    })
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
    let direction_world = orcestra_plan::image::world_ray_direction(camera, [u, v]);
    let origin_world = Point3::from(camera.world_from_camera.translation.vector);
    WorldRay::new(origin_world, direction_world)
}

/// The pixel where the world point `point_world` appears, or `None` when it lies behind (or
/// on) the camera's image plane or the camera is invalid. The pixel may lie outside the
/// image; see [`in_image`].
pub fn project(camera: &Camera, point_world: &Point3<f64>) -> Option<[f64; 2]> {
    orcestra_plan::image::project_to_pixel(camera, point_world)
}

pub use orcestra_plan::image::in_image;
