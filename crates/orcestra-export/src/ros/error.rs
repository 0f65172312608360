//! The one error type of the ROS 2 writers.

use std::path::PathBuf;

/// Why a ROS 2 message, goal or bag cannot be written. The writers refuse rather than clamp.
#[derive(Debug, thiserror::Error)]
pub enum RosError {
    /// A joint value of a trajectory point is NaN or infinite.
    #[error("point {point}: {field} of joint {joint} is {value}, not a finite number")]
    NonFinitePoint {
        /// Index of the point (0-based).
        point: usize,
        /// `positions`, `velocities` or `accelerations`.
        field: &'static str,
        /// Name of the joint.
        joint: String,
        /// The offending value.
        value: f64,
    },
    /// A `time_from_start` is NaN, infinite, negative or beyond `int32` seconds.
    #[error("point {point}: time_from_start {seconds} s cannot be written (finite, 0..2^31 s)")]
    BadTime {
        /// Index of the point (0-based).
        point: usize,
        /// The offending time, s.
        seconds: f64,
    },
    /// `time_from_start` does not strictly increase (after rounding to nanoseconds).
    #[error("point {point}: time_from_start {seconds} s is not after the previous point's")]
    TimesNotIncreasing {
        /// Index of the point (0-based).
        point: usize,
        /// Its time, s.
        seconds: f64,
    },
    /// A point's array has neither the joint count nor (velocities, accelerations) zero length.
    #[error("point {point}: {field} has {len} values for {joints} joints")]
    LengthMismatch {
        /// Index of the point (0-based).
        point: usize,
        /// `positions`, `velocities` or `accelerations`.
        field: &'static str,
        /// Its length.
        len: usize,
        /// Number of joint names.
        joints: usize,
    },
    /// A waypoint mark names a point that does not exist.
    #[error("mark {mark:?} names point {point}, but the trajectory has {points} points")]
    MarkOutOfRange {
        /// The mark's text.
        mark: String,
        /// The point index it names.
        point: usize,
        /// Number of points.
        points: usize,
    },
    /// A name (joint, topic, type, folder) that is not legal where it goes.
    #[error("{what} {name:?} is not a legal name here")]
    BadName {
        /// What kind of name.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A Nav2 pose coordinate is NaN or infinite.
    #[error("pose {pose}: {field} is {value}, not a finite number")]
    NonFinitePose {
        /// Index of the pose (0-based).
        pose: usize,
        /// `x`, `y` or `yaw`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A NavigateThroughPoses goal without poses.
    #[error("a NavigateThroughPoses goal needs at least one pose")]
    NoPoses,
    /// A SpeedLimit percentage outside (0, 100].
    #[error("speed limit {percentage} % is outside (0, 100]")]
    SpeedLimitOutOfRange {
        /// The offending percentage.
        percentage: f64,
    },
    /// A `--ros-distro` value that is not humble, jazzy or rolling.
    #[error("unknown ROS 2 distribution {0:?} (humble, jazzy or rolling)")]
    UnknownDistro(String),
    /// An arm_sdk stream needs a trajectory over the G1's 29 joints with at least one point.
    #[error(
        "the G1 arm_sdk stream needs 29 joints and at least one point, got {joints} joints and {points} points"
    )]
    NotG1Trajectory {
        /// Number of joint names.
        joints: usize,
        /// Number of points.
        points: usize,
    },
    /// A stream parameter (period, ramp time) out of range.
    #[error("{name} = {value} s is out of range")]
    BadStreamParameter {
        /// `period_s` or `ramp_s`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A resampled arm_sdk value is not finite (or does not fit a float32).
    #[error("sample {sample}: {field} of motor {motor} is {value}, not a finite float32")]
    NonFiniteSample {
        /// Index of the 20 ms sample (0-based).
        sample: usize,
        /// `q` or `dq`.
        field: &'static str,
        /// Motor index (= URDF joint index).
        motor: usize,
        /// The offending value.
        value: f64,
    },
    /// More samples, messages or sequence elements than the format can hold.
    #[error("{what}: {count} is too many")]
    TooMany {
        /// What overflowed.
        what: &'static str,
        /// How many there were.
        count: usize,
    },
    /// The bag target exists and is not a folder.
    #[error("{0} exists and is not a folder")]
    NotAFolder(PathBuf),
    /// A file system operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The path it failed on.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The mcap writer failed.
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
}
