//! Errors of building and driving the twin world. Outcomes of an execution that ran (a
//! collision, a limit, an unstable or non-finite state, a timeout) are not errors but
//! [`crate::AbortReason`]s inside a report; errors are inputs the twin could not take at all.

use orcestra_plan::Embodiment;

/// Why a twin world could not be built, or a command could not be started.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// No robot with this id in the world.
    #[error("no robot `{id}` in the twin world (robots: {known})")]
    UnknownRobot {
        /// The id asked for.
        id: String,
        /// The ids that exist, comma-separated.
        known: String,
    },
    /// Two robots share an id.
    #[error("the scene has two robots with id `{0}`")]
    DuplicateRobot(String),
    /// The robot's URDF could not be loaded or queried.
    #[error("robot `{robot}`: {source}")]
    Model {
        /// Robot id.
        robot: String,
        /// What the model loader said.
        #[source]
        source: orcestra_robot_model::ModelError,
    },
    /// A kinematics set-up failed (chain extraction, IK construction).
    #[error("robot `{robot}`: {source}")]
    Kinematics {
        /// Robot id.
        robot: String,
        /// What the kinematics crate said.
        #[source]
        source: orcestra_kinematics::KinematicsError,
    },
    /// A robot's base stands neither on the floor nor on a support surface.
    #[error(
        "robot `{robot}`: its lowest point is at z = {lowest_z:.3} m at (x, y) = ({x:.3}, {y:.3}), \
         which is on no support (floor at z = {floor_z:.3} m{surfaces}); tolerance {tolerance:.3} m"
    )]
    BaseOffSurface {
        /// Robot id.
        robot: String,
        /// World x of the base, m.
        x: f64,
        /// World y of the base, m.
        y: f64,
        /// World z of the robot's lowest collision point, m.
        lowest_z: f64,
        /// Floor height, m.
        floor_z: f64,
        /// The surfaces under the base with their heights, as text (empty when none).
        surfaces: String,
        /// Allowed gap or overlap, m.
        tolerance: f64,
    },
    /// A scene entry is not usable (non-finite or non-positive size, bad pose, bad mass).
    #[error("scene: {what}")]
    InvalidScene {
        /// What is wrong, naming the entry.
        what: String,
    },
    /// A command was given to a robot of the wrong kind.
    #[error("robot `{robot}` is a {actual} robot; this command needs a {expected}")]
    WrongEmbodiment {
        /// Robot id.
        robot: String,
        /// What the command needs.
        expected: Embodiment,
        /// What the robot is.
        actual: Embodiment,
    },
    /// An episode recorded on another model.
    #[error("episode is for a {episode} but robot `{robot}` is a {robot_model}")]
    ModelMismatch {
        /// Robot id.
        robot: String,
        /// Model in the episode (catalogue key or `custom:URDF`).
        episode: String,
        /// Model of the robot in the world.
        robot_model: String,
    },
    /// A joint trajectory that does not fit the robot (names, lengths, times).
    #[error("robot `{robot}`: invalid joint trajectory: {what}")]
    InvalidTrajectory {
        /// Robot id.
        robot: String,
        /// What is wrong.
        what: String,
    },
    /// A floor route the controller cannot take.
    #[error("robot `{robot}`: invalid route: {source}")]
    InvalidRoute {
        /// Robot id.
        robot: String,
        /// The route check's finding.
        #[source]
        source: orcestra_kinematics::mobile::RouteError,
    },
    /// The episode could not be turned into a replay plan.
    #[error("robot `{robot}`: episode cannot be replayed: {what}")]
    Episode {
        /// Robot id.
        robot: String,
        /// What the planner reported.
        what: String,
    },
    /// An option out of range (time step, duration, gains).
    #[error("invalid option: {0}")]
    InvalidOption(String),
}
