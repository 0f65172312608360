//! Image and camera maths, in one place: the coordinate conventions of image references,
//! their one set of checks, and the pinhole model (world ↔ pixel).
//!
//! **Pixels** are continuous: `(0, 0)` is the top-left corner of the top-left pixel,
//! `(width, height)` the bottom-right corner of the last one (pixel centres sit at `+0.5`).
//! **Normalized** (Qwen3-VL) coordinates map linearly, `u = x / 1000 · width`, so 0 and
//! 1000 are the image edges and need no rescaling when a client resizes the image.
//!
//! **Checks** ([`check_image_ref`]): every number finite; a box with its corners in order
//! (`x1 ≤ x2`, `y1 ≤ y2`; a zero-size box is a point); every coordinate within the image up to [`OUT_OF_RANGE_SLACK`] of its side
//! (Qwen3-VL answers slightly past 1000 at the edges; those are clamped onto the edge); and
//! a reference wholly outside the image — a box with no part inside, however close — is
//! refused, never clamped onto the edge.
//!
//! **Pinhole** (REP-103 optical frame: z forward, x right, y down in the image): pixel
//! `(u, v)` looks along `((u − cx)/fx, (v − cy)/fy, 1)`; `world_from_camera` takes it to the
//! world.

use nalgebra::{Point3, Vector3};

use crate::{Camera, ImageCoordinates, ImageRef, ImageSize};

/// Largest normalized coordinate (Qwen3-VL: 0..1000 of the image side).
pub const NORMALIZED_MAX: f64 = 1000.0;

/// How far outside the image a coordinate may lie and still be clamped onto its edge, as a
/// fraction of the image side (5 %: 50 units in 0–1000, 64 px of a 1280 px side). A value
/// further out means the model answered in another convention or garbled the number.
pub const OUT_OF_RANGE_SLACK: f64 = 0.05;

/// Nearest depth in front of the camera a projected point may have, m.
pub const MIN_DEPTH_M: f64 = 1e-9;

/// What is wrong with an image reference.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImageRefError {
    /// A coordinate is NaN or infinite.
    #[error("{what} = {value} is not finite")]
    NonFinite {
        /// Which coordinate (`x`, `y`, `x1`, ...).
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A box with its corners out of order.
    #[error(
        "the box {bbox:?} has no area: its corners are out of order (x1 ≤ x2 and y1 ≤ y2 are needed)"
    )]
    DegenerateBbox {
        /// The box as given.
        bbox: [f64; 4],
    },
    /// A coordinate beyond the image's side plus the slack.
    #[error("{what} = {value} lies outside the image (0..{max} with 5 % slack)")]
    OutsideImage {
        /// Which coordinate.
        what: &'static str,
        /// The value.
        value: f64,
        /// The side in the reference's convention (1000, or pixels).
        max: f64,
    },
    /// A box with no part inside the image.
    #[error("the box {bbox:?} lies wholly outside the image (0..{max_x} × 0..{max_y})")]
    WhollyOutside {
        /// The box as given.
        bbox: [f64; 4],
        /// Width in the reference's convention.
        max_x: f64,
        /// Height in the reference's convention.
        max_y: f64,
    },
    /// The image has no pixels.
    #[error("the image size {width}×{height} is empty")]
    EmptyImage {
        /// Width, px.
        width: u32,
        /// Height, px.
        height: u32,
    },
}

/// What is wrong with a pinhole camera.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A focal length that is not finite and positive.
    #[error("focal lengths fx = {fx}, fy = {fy} must be finite and positive")]
    FocalLength {
        /// fx, px.
        fx: f64,
        /// fy, px.
        fy: f64,
    },
    /// A principal point that is not finite.
    #[error("the principal point ({cx}, {cy}) is not finite")]
    PrincipalPoint {
        /// cx, px.
        cx: f64,
        /// cy, px.
        cy: f64,
    },
    /// An empty image.
    #[error("the image size {width}×{height} is empty")]
    EmptyImage {
        /// Width, px.
        width: u32,
        /// Height, px.
        height: u32,
    },
}

/// The image sides `(x, y)` in `coordinates`: 1000 × 1000, or the pixel size; `None` for
/// pixels of an unknown image.
pub fn sides(coordinates: ImageCoordinates, image_size: Option<ImageSize>) -> Option<[f64; 2]> {
    match coordinates {
        ImageCoordinates::Normalized1000 => Some([NORMALIZED_MAX; 2]),
        ImageCoordinates::Pixels => image_size.map(|s| [f64::from(s.width), f64::from(s.height)]),
    }
}

/// Checks an image reference (see the module notes): the one set of rules validation,
/// grounding and the gateway apply. `image_size`: the image the reference
/// is about, when known; pixel references of an unknown image are only checked for finite,
/// non-negative numbers and box order.
pub fn check_image_ref(
    image_ref: &ImageRef,
    coordinates: ImageCoordinates,
    image_size: Option<ImageSize>,
) -> Result<(), ImageRefError> {
    if let Some(size) = image_size
        && (size.width == 0 || size.height == 0)
    {
        return Err(ImageRefError::EmptyImage {
            width: size.width,
            height: size.height,
        });
    }
    let side = sides(coordinates, image_size);
    let named: Vec<(&'static str, f64, usize)> = match *image_ref {
        ImageRef::Point([x, y]) => vec![("x", x, 0), ("y", y, 1)],
        ImageRef::Bbox([x1, y1, x2, y2]) => {
            vec![("x1", x1, 0), ("y1", y1, 1), ("x2", x2, 0), ("y2", y2, 1)]
        }
    };
    for &(what, value, _) in &named {
        if !value.is_finite() {
            return Err(ImageRefError::NonFinite { what, value });
        }
    }
    for &(what, value, axis) in &named {
        let (low, high, max) = match side {
            Some(s) => (
                -OUT_OF_RANGE_SLACK * s[axis],
                s[axis] * (1.0 + OUT_OF_RANGE_SLACK),
                s[axis],
            ),
            None => (0.0, f64::INFINITY, f64::INFINITY),
        };
        if value < low || value > high {
            return Err(ImageRefError::OutsideImage { what, value, max });
        }
    }
    if let ImageRef::Bbox(bbox) = *image_ref {
        let [x1, y1, x2, y2] = bbox;
        if !(x2 >= x1 && y2 >= y1) {
            return Err(ImageRefError::DegenerateBbox { bbox });
        }
        // No part inside: the overlap with the image is empty, or only an edge of a box
        // with size (a zero-size box on the edge is a point there).
        let outside = |lo: f64, hi: f64, max: f64| {
            let overlap = hi.min(max) - lo.max(0.0);
            overlap < 0.0 || (overlap == 0.0 && hi > lo)
        };
        if let Some([max_x, max_y]) = side
            && (outside(x1, x2, max_x) || outside(y1, y2, max_y))
        {
            return Err(ImageRefError::WhollyOutside { bbox, max_x, max_y });
        }
    }
    Ok(())
}

/// The reference in pixels of an image of `image_size`, checked ([`check_image_ref`]) and
/// clamped into the image.
pub fn image_ref_to_pixels(
    image_ref: &ImageRef,
    coordinates: ImageCoordinates,
    image_size: ImageSize,
) -> Result<ImageRef, ImageRefError> {
    check_image_ref(image_ref, coordinates, Some(image_size))?;
    let [side_x, side_y] = sides(coordinates, Some(image_size)).unwrap_or([1.0; 2]);
    let (w, h) = (f64::from(image_size.width), f64::from(image_size.height));
    let px = |v: f64, side: f64, px_side: f64| v.clamp(0.0, side) / side * px_side;
    Ok(match *image_ref {
        ImageRef::Point([x, y]) => ImageRef::Point([px(x, side_x, w), px(y, side_y, h)]),
        ImageRef::Bbox([x1, y1, x2, y2]) => ImageRef::Bbox([
            px(x1, side_x, w),
            px(y1, side_y, h),
            px(x2, side_x, w),
            px(y2, side_y, h),
        ]),
    })
}

/// Pixels → Qwen3-VL normalized `[x, y]` (not clamped: a pixel outside the image gives a
/// value outside 0–1000).
pub fn pixel_to_normalized(pixel: [f64; 2], image_size: ImageSize) -> [f64; 2] {
    [
        pixel[0] / f64::from(image_size.width) * NORMALIZED_MAX,
        pixel[1] / f64::from(image_size.height) * NORMALIZED_MAX,
    ]
}

/// Qwen3-VL normalized `[x, y]` → pixels (linear, not clamped or checked).
pub fn normalized_to_pixel(normalized: [f64; 2], image_size: ImageSize) -> [f64; 2] {
    [
        normalized[0] / NORMALIZED_MAX * f64::from(image_size.width),
        normalized[1] / NORMALIZED_MAX * f64::from(image_size.height),
    ]
}

/// Whether `pixel` lies inside an image of `size` (edges included).
pub fn in_image(size: ImageSize, pixel: [f64; 2]) -> bool {
    (0.0..=f64::from(size.width)).contains(&pixel[0])
        && (0.0..=f64::from(size.height)).contains(&pixel[1])
}

/// Checks that a camera can map pixels to rays and back: finite, positive focal lengths, a
/// finite principal point, a non-empty image.
pub fn check_camera(camera: &Camera) -> Result<(), CameraError> {
    let k = &camera.intrinsics;
    if !(k.fx.is_finite() && k.fx > 0.0 && k.fy.is_finite() && k.fy > 0.0) {
        return Err(CameraError::FocalLength { fx: k.fx, fy: k.fy });
    }
    if !(k.cx.is_finite() && k.cy.is_finite()) {
        return Err(CameraError::PrincipalPoint { cx: k.cx, cy: k.cy });
    }
    let size = camera.image_size;
    if size.width == 0 || size.height == 0 {
        return Err(CameraError::EmptyImage {
            width: size.width,
            height: size.height,
        });
    }
    Ok(())
}

/// Direction of the ray through `pixel`, in the world frame (not normalized; `z = 1` in the
/// optical frame). The pixel need not lie inside the image.
pub fn world_ray_direction(camera: &Camera, pixel: [f64; 2]) -> Vector3<f64> {
    let k = &camera.intrinsics;
    let camera_dir = Vector3::new((pixel[0] - k.cx) / k.fx, (pixel[1] - k.cy) / k.fy, 1.0);
    camera.world_from_camera.rotation * camera_dir
}

/// The pixel where `point_world` appears (possibly outside the image), or `None` when it
/// lies behind or on the image plane, or the camera or point is unusable.
pub fn project_to_pixel(camera: &Camera, point_world: &Point3<f64>) -> Option<[f64; 2]> {
    check_camera(camera).ok()?;
    let p = camera
        .world_from_camera
        .inverse_transform_point(point_world);
    if !(p.z.is_finite() && p.z > MIN_DEPTH_M) {
        return None;
    }
    let k = &camera.intrinsics;
    let pixel = [k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy];
    (pixel[0].is_finite() && pixel[1].is_finite()).then_some(pixel)
}

/// [`project_to_pixel`] in Qwen3-VL normalized coordinates (not clamped).
pub fn project_to_normalized(camera: &Camera, point_world: &Point3<f64>) -> Option<[f64; 2]> {
    project_to_pixel(camera, point_world).map(|p| pixel_to_normalized(p, camera.image_size))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    const SIZE: ImageSize = ImageSize {
        width: 1280,
        height: 960,
    };

    fn camera() -> Camera {
        Camera {
            intrinsics: crate::PinholeIntrinsics {
                fx: 900.0,
                fy: 900.0,
                cx: 640.0,
                cy: 480.0,
            },
            image_size: SIZE,
            world_from_camera: Isometry3::translation(0.1, -0.2, 0.3),
        }
    }

    #[test]
    fn conventions_round_trip() {
        let n = pixel_to_normalized([321.0, 77.0], SIZE);
        let p = normalized_to_pixel(n, SIZE);
        assert!((p[0] - 321.0).abs() < 1e-9 && (p[1] - 77.0).abs() < 1e-9);
        assert_eq!(normalized_to_pixel([1000.0, 1000.0], SIZE), [1280.0, 960.0]);
    }

    #[test]
    fn projection_inverts_the_ray() {
        let c = camera();
        let world = Point3::new(0.4, 0.1, 2.5);
        let pixel = project_to_pixel(&c, &world).expect("in front");
        let d = world_ray_direction(&c, pixel);
        let origin = Point3::from(c.world_from_camera.translation.vector);
        let along = (world - origin).normalize();
        assert!((d.normalize() - along).norm() < 1e-12, "{d} vs {along}");
        assert_eq!(project_to_pixel(&c, &Point3::new(0.0, 0.0, -1.0)), None);
    }

    #[test]
    fn edge_answers_clamp_and_far_or_wholly_outside_ones_are_refused() {
        let n = ImageCoordinates::Normalized1000;
        let clamped = image_ref_to_pixels(&ImageRef::Point([1004.0, -3.0]), n, SIZE);
        assert_eq!(clamped, Ok(ImageRef::Point([1280.0, 0.0])));
        assert!(matches!(
            check_image_ref(&ImageRef::Point([1500.0, 10.0]), n, None),
            Err(ImageRefError::OutsideImage { what: "x", .. })
        ));
        assert!(matches!(
            check_image_ref(&ImageRef::Bbox([1005.0, 10.0, 1040.0, 50.0]), n, None),
            Err(ImageRefError::WhollyOutside { .. })
        ));
        let px = ImageCoordinates::Pixels;
        assert!(matches!(
            check_image_ref(
                &ImageRef::Bbox([1290.0, 10.0, 1320.0, 50.0]),
                px,
                Some(SIZE)
            ),
            Err(ImageRefError::WhollyOutside { .. })
        ));
        assert!(matches!(
            check_image_ref(&ImageRef::Bbox([10.0, 50.0, 12.0, 10.0]), n, None),
            Err(ImageRefError::DegenerateBbox { .. })
        ));
        assert_eq!(
            check_image_ref(&ImageRef::Bbox([990.0, 10.0, 1020.0, 50.0]), n, None),
            Ok(())
        );
    }
}
