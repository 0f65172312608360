//! Image-space references → pixel coordinates.
//!
//! A grounding's [`ImageRef`] is a point or a bounding box, in Qwen3-VL's normalized 0–1000
//! convention or in pixels ([`ImageCoordinates`]). This module checks it (finite numbers,
//! `x1 ≤ x2`, `y1 ≤ y2`, inside the image up to a small slack), clamps it into the image, and
//! reduces a box to one preferred point by a [`PointPolicy`].
//!
//! Pixel convention: continuous coordinates, `(0, 0)` is the top-left corner of the top-left
//! pixel, `(width, height)` the bottom-right corner of the last one (pixel centres sit at
//! `+0.5`). Normalized `x` maps linearly, `u = x / 1000 · width`, so 0 and 1000 are the image
//! edges. Pixel references are in the camera's `image_size`: a client that resizes the image
//! before sending it must scale pixel answers back (normalized answers need no scaling, which
//! is why Qwen3-VL's convention is preferred).

use orcestra_plan::{ImageCoordinates, ImageRef, ImageSize};
use serde::{Deserialize, Serialize};

use crate::GroundingError;

/// Largest normalized coordinate (Qwen3-VL: 0..1000 of the image side).
pub const NORMALIZED_MAX: f64 = 1000.0;

/// How far outside the image a coordinate may lie and still be clamped onto its edge, as a
/// fraction of the image side (5 %: 50 units in 0–1000). Qwen3-VL's answers slightly exceed
/// 1000 at the edges; a value far outside (e.g. 1500) means the model answered in another
/// convention or garbled the number, and grounding it on the edge would silently pick a wrong
/// target, so it is an [`GroundingError::OutsideImage`] error instead.
pub const OUT_OF_RANGE_SLACK: f64 = 0.05;

/// Where [`PointPolicy::Grasp`] puts the point inside a box: this fraction of the box height
/// down from its top edge, horizontally centred.
pub const GRASP_DEPTH_FRACTION: f64 = 0.25;

/// How a bounding box is reduced to one preferred point. Point references are used as given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointPolicy {
    /// The centre of the box. Lands on the object's visual centre, which for an oblique view
    /// is usually a side face at mid-height.
    #[default]
    Centre,
    /// Horizontally centred, [`GRASP_DEPTH_FRACTION`] of the height down from the top edge.
    ///
    /// Why: orcestra's grasps and approaches come from above (the default grasp point of a
    /// labelled object is the top centre). In the operator's view, which looks down at the
    /// table at an angle, the object's top projects into the upper part of its box, so a point
    /// a quarter down from the top edge lands on (or next to) the top face and the ray hits the
    /// object near its top — where the gripper will go — instead of mid-way down a side face.
    /// A quarter rather than the very top edge keeps the point inside the silhouette of rounded
    /// objects (balls, bottle shoulders), where the box's top corners are empty background.
    Grasp,
}

/// The pixel an image reference stands for, under `policy` for boxes.
///
/// Checks every number (finite; `x1 ≤ x2`, `y1 ≤ y2` on the values as given; within the image
/// up to [`OUT_OF_RANGE_SLACK`]), clamps into the image, then reduces a box by `policy`.
pub fn image_ref_pixel(
    image_ref: &ImageRef,
    coordinates: ImageCoordinates,
    image_size: ImageSize,
    policy: PointPolicy,
) -> Result<[f64; 2], GroundingError> {
    check_image_size(image_size)?;
    match *image_ref {
        ImageRef::Point([x, y]) => {
            check_finite("x", x)?;
            check_finite("y", y)?;
            Ok([
                to_pixel("x", x, coordinates, image_size.width)?,
                to_pixel("y", y, coordinates, image_size.height)?,
            ])
        }
        ImageRef::Bbox(bbox) => {
            let [x1, y1, x2, y2] = bbox;
            for (what, value) in [("x1", x1), ("y1", y1), ("x2", x2), ("y2", y2)] {
                check_finite(what, value)?;
            }
            if x2 < x1 || y2 < y1 {
                return Err(GroundingError::DegenerateBbox { bbox });
            }
            let px = [
                to_pixel("x1", x1, coordinates, image_size.width)?,
                to_pixel("y1", y1, coordinates, image_size.height)?,
                to_pixel("x2", x2, coordinates, image_size.width)?,
                to_pixel("y2", y2, coordinates, image_size.height)?,
            ];
            Ok(bbox_point(px, policy))
        }
    }
}

/// Qwen3-VL normalized `[x, y]` (0–1000, clamped; see [`OUT_OF_RANGE_SLACK`]) → pixels.
pub fn normalized_to_pixel(
    xy_normalized: [f64; 2],
    image_size: ImageSize,
) -> Result<[f64; 2], GroundingError> {
    image_ref_pixel(
        &ImageRef::Point(xy_normalized),
        ImageCoordinates::Normalized1000,
        image_size,
        PointPolicy::Centre,
    )
}

/// Pixels → Qwen3-VL normalized `[x, y]` (not clamped: a pixel outside the image gives a
/// value outside 0–1000). Used to synthesise references in tests and benchmarks.
pub fn pixel_to_normalized(pixel: [f64; 2], image_size: ImageSize) -> [f64; 2] {
    [
        pixel[0] / f64::from(image_size.width) * NORMALIZED_MAX,
        pixel[1] / f64::from(image_size.height) * NORMALIZED_MAX,
    ]
}

/// The preferred point of a checked, ordered box `[x1, y1, x2, y2]` (any convention).
fn bbox_point(bbox: [f64; 4], policy: PointPolicy) -> [f64; 2] {
    let [x1, y1, x2, y2] = bbox;
    let x = 0.5 * (x1 + x2);
    match policy {
        PointPolicy::Centre => [x, 0.5 * (y1 + y2)],
        PointPolicy::Grasp => [x, y1 + GRASP_DEPTH_FRACTION * (y2 - y1)],
    }
}

fn check_image_size(size: ImageSize) -> Result<(), GroundingError> {
    if size.width == 0 || size.height == 0 {
        return Err(GroundingError::InvalidCamera {
            reason: format!("image size {}×{} is empty", size.width, size.height),
        });
    }
    Ok(())
}

fn check_finite(what: &'static str, value: f64) -> Result<(), GroundingError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(GroundingError::NonFinite { what, value })
    }
}

/// One coordinate in `coordinates` → pixels along a side of `side_px` pixels, clamped.
fn to_pixel(
    what: &'static str,
    value: f64,
    coordinates: ImageCoordinates,
    side_px: u32,
) -> Result<f64, GroundingError> {
    let side_px = f64::from(side_px);
    let max = match coordinates {
        ImageCoordinates::Normalized1000 => NORMALIZED_MAX,
        ImageCoordinates::Pixels => side_px,
    };
    let slack = OUT_OF_RANGE_SLACK * max;
    if value < -slack || value > max + slack {
        return Err(GroundingError::OutsideImage { what, value, max });
    }
    let clamped = value.clamp(0.0, max);
    Ok(match coordinates {
        ImageCoordinates::Normalized1000 => clamped / NORMALIZED_MAX * side_px,
        ImageCoordinates::Pixels => clamped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIZE: ImageSize = ImageSize {
        width: 1280,
        height: 960,
    };

    #[test]
    fn normalized_maps_edges_to_image_edges() {
        assert_eq!(normalized_to_pixel([0.0, 0.0], SIZE), Ok([0.0, 0.0]));
        assert_eq!(
            normalized_to_pixel([1000.0, 1000.0], SIZE),
            Ok([1280.0, 960.0])
        );
        assert_eq!(
            normalized_to_pixel([500.0, 250.0], SIZE),
            Ok([640.0, 240.0])
        );
    }

    #[test]
    fn pixel_to_normalized_inverts_normalized_to_pixel() {
        let n = pixel_to_normalized([321.0, 77.0], SIZE);
        let p = normalized_to_pixel(n, SIZE).expect("in range");
        assert!((p[0] - 321.0).abs() < 1e-9 && (p[1] - 77.0).abs() < 1e-9);
    }
}
