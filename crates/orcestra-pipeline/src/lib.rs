//! The shared plan pipeline — the heart of orcestra: every plan, taught or spoken, becomes
//! a typed [`orcestra_plan::MetricPlan`] that is grounded, validated against the twin
//! (eq. 4 of the seed), previewed, optionally edited, confirmed by the operator and only then
//! executed by an [`Executor`] (the physics twin first) — exactly the validated preview.
//!
//! "VLM output is a proposal to be grounded and verified on a co-located twin, not a direct
//! command to the physical robot." The stages are types ([`lifecycle`]): only a
//! [`Confirmed`] plan can execute, and only a [`Validated`] one can be confirmed.
//! Every transition goes to the [`SessionLog`] and to `tracing`.
//!
//! Front ends (CLI, desktop, headset, gateway) call this crate; they never call physics or
//! IK directly.

pub mod episodes;
pub mod executor;
pub mod feasible;
mod jog;
pub mod language;
pub mod lifecycle;
pub mod log;
mod pipeline;
pub mod preview;
pub mod replay;
pub mod scene_model;
pub mod teach;
pub mod validate;

pub use episodes::{EpisodeError, check_episode, episode_from_plan, plan_from_episode};
pub use executor::{Executor, Motion, Observer, TwinExecutor};
pub use jog::{Jog, TCP_JOG_MAX_JOINT_STEP_RAD};
pub use lifecycle::{
    Confirmed, LanguageEvidence, Proposal, Rejected, Validated, Validation, WaypointEdit,
    WaypointGrounding,
};
pub use log::{LogEntry, PlanId, SessionLog, Stage};
/// Why the embedded interpreter did not understand a command ([`Pipeline::propose_command`]).
pub use orcestra_interpreter::InterpretError;
/// The twin and its reports, as front ends see them (built by [`Pipeline::build_twin`]).
pub use orcestra_physics::{AbortReason, ExecutionOptions, ExecutionReport, Outcome, TwinWorld};
pub use pipeline::{Cancellable, EditRefused, Editable, Execution, Pipeline, PipelineOptions};
pub use preview::{MovedObject, Preview};
pub use replay::{Placement, ReplayReport, place_robot, replay_in_scene};
pub use scene_model::SceneModel;
pub use teach::{TaughtEpisode, TeachRequest, teach_in_scene};

/// Why a pipeline session could not be set up or a step could not run.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The scene's colliders could not be built.
    #[error("scene cannot be modelled")]
    Grounding(#[from] orcestra_grounding::GroundingError),
    /// A robot's description could not be loaded.
    #[error("robot model cannot be loaded")]
    Model(#[from] orcestra_robot_model::ModelError),
    /// A placed robot has no description (custom URDF missing).
    #[error("no kinematic description for `{0}`")]
    NoDescription(String),
    /// The scene fails its sanity check (two objects of one label, a NaN pose, ...).
    #[error("unusable scene")]
    Scene(#[from] orcestra_plan::SceneError),
    /// The robot is not in the scene.
    #[error("robot `{0}` is not in the scene")]
    NotInScene(String),
    /// An option out of range.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// A waypoint edit that does not fit the plan.
    #[error("invalid edit: {0}")]
    InvalidEdit(String),
    /// Validation rejected the plan (eq. 4): the report says why, condition by condition.
    #[error("rejected where the robot stands: {}", rejection_text(.0))]
    Rejected(Box<orcestra_plan::ValidationReport>),
    /// Start joints (`q0`) that do not fit the robot.
    #[error("start joints of `{robot}` do not fit the robot")]
    InvalidStart {
        /// The robot.
        robot: String,
        /// What is wrong with them.
        source: orcestra_robot_model::ModelError,
    },
    /// A saved episode is inconsistent in itself.
    #[error("the episode is invalid")]
    Episode(#[from] crate::episodes::EpisodeError),
    /// The twin refused or failed the execution.
    #[error("execution on the twin failed")]
    Physics(#[from] orcestra_physics::PhysicsError),
}

fn rejection_text(report: &orcestra_plan::ValidationReport) -> String {
    let reasons: Vec<String> = report
        .reasons()
        .filter(|r| !matches!(r, orcestra_plan::RejectionReason::Skipped { .. }))
        .map(ToString::to_string)
        .collect();
    reasons.join("; ")
}
