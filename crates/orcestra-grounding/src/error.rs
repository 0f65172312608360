//! Why a reference could not be grounded.

use nalgebra::Point3;

/// Every way grounding can fail, typed so validation can report it as a reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroundingError {
    /// A coordinate of the image reference is NaN or infinite.
    #[error("image reference has a non-finite {what}: {value}")]
    NonFinite {
        /// Which number (`x`, `y1`, ...).
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A bounding box with `x2 < x1` or `y2 < y1`.
    #[error("degenerate bounding box [{x1}, {y1}, {x2}, {y2}]: need x1 ≤ x2 and y1 ≤ y2", x1 = .bbox[0], y1 = .bbox[1], x2 = .bbox[2], y2 = .bbox[3])]
    DegenerateBbox {
        /// The box as given, `[x1, y1, x2, y2]`.
        bbox: [f64; 4],
    },
    /// A coordinate lies farther outside the image than the clamping slack allows.
    #[error("image coordinate {what} = {value} lies outside [0, {max}] beyond the clamping slack")]
    OutsideImage {
        /// Which number (`x`, `y1`, ...).
        what: &'static str,
        /// The value, in the reference's own convention.
        value: f64,
        /// The largest valid value in that convention (1000, or the image side in pixels).
        max: f64,
    },
    /// The camera cannot map pixels to rays (zero or non-finite focal length, empty image).
    #[error("invalid camera: {reason}")]
    InvalidCamera {
        /// What is wrong.
        reason: String,
    },
    /// A ray with a zero or non-finite direction or a non-finite origin.
    #[error("invalid ray: {reason}")]
    InvalidRay {
        /// What is wrong.
        reason: String,
    },
    /// The ray hits no collider and leaves the floor area (e.g. it points at the sky).
    #[error("ray through pixel ({u:.1}, {v:.1}) hits no collider and misses the floor area", u = .pixel[0], v = .pixel[1])]
    Missed {
        /// The pixel the ray went through.
        pixel: [f64; 2],
        /// Where the ray meets the floor plane, when it does (outside the floor's extent).
        floor_plane_point: Option<Point3<f64>>,
    },
    /// A scene object or surface has a shape parry cannot build (non-positive or non-finite
    /// size).
    #[error("{what} `{name}` has an invalid shape: {reason}")]
    InvalidShape {
        /// `object`, `surface` or `robot link`.
        what: &'static str,
        /// Its label, id or link name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A placed robot's geometry could not be posed (bad joint vector, broken built-in
    /// description).
    #[error("robot `{id}`: {reason}")]
    Robot {
        /// The placed robot's id.
        id: String,
        /// What went wrong.
        reason: String,
    },
}
