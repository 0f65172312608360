//! Errors of chain extraction and kinematics set-up (IK failures are [`crate::ik::IkError`]).

use orcestra_robot_model::ModelError;

/// Why a chain or an arm could not be built, or a joint vector was rejected.
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// The robot description could not be loaded or queried (unknown link, not an ancestor, ...).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A joint vector of the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// Degrees of freedom of the chain.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A NaN or infinite joint value.
    #[error("joint value {index} is not finite ({value})")]
    NonFiniteJoint {
        /// Position in the joint vector.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The model has no arm (a mobile base), or a custom model names no tip link.
    #[error("robot model `{0}` has no arm chain (no tool link)")]
    NotAnArm(String),
    /// A custom URDF was asked for where only the built-in catalogue is available.
    #[error(
        "robot model `{0}` is not in the built-in catalogue; load its URDF and use `ArmKinematics::from_description`"
    )]
    NotBuiltin(String),
    /// A link that a fixed chain definition (e.g. the G1 arm) needs is missing.
    #[error("link `{0}` required by the chain definition is missing from the description")]
    MissingLink(String),
}
