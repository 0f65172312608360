//! Image-space references → pixel coordinates.
//!
//! A grounding's [`ImageRef`] is a point or a bounding box, in Qwen3-VL's normalized 0–1000
//! convention or in pixels ([`ImageCoordinates`]). The conventions and their one set of
//! checks live in [`orcestra_plan::image`]; this module applies them and reduces a box to one
//! preferred point by a [`PointPolicy`].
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

pub use orcestra_plan::image::{NORMALIZED_MAX, OUT_OF_RANGE_SLACK, pixel_to_normalized};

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
/// Checks every number with [`orcestra_plan::image::check_image_ref`] (finite; a box with
/// area; within the image up to [`OUT_OF_RANGE_SLACK`]; not wholly outside it), clamps into
/// the image, then reduces a box by `policy`.
pub fn image_ref_pixel(
    image_ref: &ImageRef,
    coordinates: ImageCoordinates,
    image_size: ImageSize,
    policy: PointPolicy,
) -> Result<[f64; 2], GroundingError> {
    match orcestra_plan::image::image_ref_to_pixels(image_ref, coordinates, image_size)
        .map_err(grounding_error)?
    {
        ImageRef::Point(p) => Ok(p),
        ImageRef::Bbox(b) => Ok(bbox_point(b, policy)),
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

/// The preferred point of a checked, ordered box `[x1, y1, x2, y2]` (any convention).
fn bbox_point(bbox: [f64; 4], policy: PointPolicy) -> [f64; 2] {
    let [x1, y1, x2, y2] = bbox;
    let x = 0.5 * (x1 + x2);
    match policy {
        PointPolicy::Centre => [x, 0.5 * (y1 + y2)],
        PointPolicy::Grasp => [x, y1 + GRASP_DEPTH_FRACTION * (y2 - y1)],
    }
}

/// The plan crate's reference problem as this crate's error.
fn grounding_error(e: orcestra_plan::image::ImageRefError) -> GroundingError {
    use orcestra_plan::image::ImageRefError as E;
    match e {
        E::NonFinite { what, value } => GroundingError::NonFinite { what, value },
        E::DegenerateBbox { bbox } => GroundingError::DegenerateBbox { bbox },
        E::OutsideImage { what, value, max } => GroundingError::OutsideImage { what, value, max },
        E::WhollyOutside { bbox, max_x, max_y } => {
            let [x1, y1, x2, y2] = bbox;
            let (what, value, max) = if x1 >= max_x {
                ("x1", x1, max_x)
            } else if y1 >= max_y {
                ("y1", y1, max_y)
            } else if x2 <= 0.0 {
                ("x2", x2, max_x)
            } else {
                ("y2", y2, max_y)
            };
            GroundingError::OutsideImage { what, value, max }
        }
        E::EmptyImage { width, height } => GroundingError::InvalidCamera {
            reason: format!("image size {width}×{height} is empty"),
        },
    }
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
