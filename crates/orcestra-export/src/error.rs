//! Why an export was refused.

use thiserror::Error;

/// Why an episode could not be exported. Every refusal names what the controller would
/// refuse: the joint, the sample, the value and the limit.
#[derive(Debug, Error)]
pub enum ExportError {
    /// The format does not fit the robot (KRL for a UR3, URScript for a humanoid, ...).
    #[error("format `{format}` does not fit `{model}` (formats for it: {fits})")]
    FormatDoesNotFit {
        /// The format asked for.
        format: &'static str,
        /// The robot model.
        model: String,
        /// The formats that fit it.
        fits: String,
    },
    /// An option that does not apply or is out of range.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// The validated preview is not the episode's robot or kind.
    #[error("the validated plan does not belong to the episode: {0}")]
    PlanMismatch(String),
    /// A sample outside the robot's position limits.
    #[error(
        "sample {sample} (t = {time_s:.3} s): joint `{joint}` at {value:.6} is outside its limits [{lower:.6}, {upper:.6}]"
    )]
    JointLimit {
        /// Sample index in the exported motion.
        sample: usize,
        /// Time of the sample, s.
        time_s: f64,
        /// Joint name.
        joint: String,
        /// Its value, rad or m.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A sample faster than the playback rate allows (ρ·v_max), or a controller step
    /// larger than the joint may move in one period.
    #[error(
        "sample {sample} (t = {time_s:.3} s): joint `{joint}` moves at {speed:.6} rad/s, above the {limit:.6} rad/s the controller takes"
    )]
    SpeedLimit {
        /// Sample index in the exported motion.
        sample: usize,
        /// Time of the sample, s.
        time_s: f64,
        /// Joint name.
        joint: String,
        /// Its speed, rad/s.
        speed: f64,
        /// The limit, rad/s.
        limit: f64,
    },
    /// The last sample is not at rest.
    #[error("the motion does not end at rest: joint `{joint}` still moves at {speed:.6} rad/s")]
    NotAtRest {
        /// Joint name.
        joint: String,
        /// Its final speed, rad/s.
        speed: f64,
    },
    /// A NaN or an infinity in the motion.
    #[error("sample {sample}: a value is not finite")]
    NonFinite {
        /// Sample index.
        sample: usize,
    },
    /// A taught waypoint that is not one of the motion's samples.
    #[error("taught waypoint {waypoint} is not a sample of the validated motion")]
    WaypointNotOnPath {
        /// Waypoint number (1-based).
        waypoint: usize,
    },
    /// A program longer than the controller takes in one file.
    #[error(
        "the program would have {lines} motion lines, more than the {max} one file takes: {hint}"
    )]
    TooLong {
        /// Motion lines.
        lines: usize,
        /// The most written.
        max: usize,
        /// What to do instead.
        hint: &'static str,
    },
    /// A program name the controller cannot take.
    #[error("`{name}` is not a legal {target} program name: {why}")]
    IllegalName {
        /// The name.
        name: String,
        /// The controller (KRL, URScript).
        target: &'static str,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The episode cannot be proposed where it should run (no such robot, another model,
    /// an unusable scene).
    #[error("cannot validate the episode")]
    Pipeline(#[from] orcestra_pipeline::PipelineError),
    /// The robot model's kinematics could not be built.
    #[error("robot model: {0}")]
    Kinematics(#[from] orcestra_kinematics::KinematicsError),
    /// A ROS message or bag could not be written.
    #[error(transparent)]
    Ros(#[from] crate::ros::RosError),
    /// An output file could not be written (nothing half-written is left).
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file or folder.
        path: std::path::PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}
