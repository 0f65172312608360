//! The operator workflow of orcestra, independent of any window or headset: placing twins
//! (a ghost that lands on support surfaces), jogging joints and the TCP, teaching waypoints,
//! the language path (the embedded interpreter, or a gateway the front end asks), preview,
//! confirm or cancel, execution on the physics twin in a background thread (animated from
//! the twin's own states), saving and replaying episodes.
//!
//! One entry point: [`Operator::apply`] performs an [`OperatorStep`] (the `operator_script`
//! vocabulary) and says what happened ([`StepOutcome`]) or why it was refused
//! ([`OperatorError`]); [`Operator::view`] is the read-only snapshot renderers and UIs draw;
//! [`Operator::poll`] advances a running execution. The desktop window, scripts under Xvfb
//! ([`script::ScriptRunner`]) and the headset drive the same steps, so what is tested is
//! what runs on the Quest. Every plan goes through [`orcestra_pipeline::Pipeline`] (propose
//! → validate → edit → confirm → execute); nothing here calls IK or physics directly. No
//! window, input or async-runtime dependency lives here, and no file is needed at run time:
//! the crate builds for `aarch64-linux-android`.

mod apply;
mod error;
pub mod exec;
mod export;
mod jog;
pub mod language;
pub mod picking;
pub mod script;
mod state;
mod teach;
pub mod tools;
pub mod view;

pub use apply::{EXECUTION_TIMEOUT, ExecutionEnd, ExecutionResult, StepOutcome};
pub use error::{OperatorError, PlacementProblem};
pub use language::GatewayRequest;
pub use orcestra_plan::OperatorStep;
pub use state::{DETECTED_SURFACE_PREFIX, JointInfo, Level, Operator, Placement, TaughtPoint};
pub use view::{
    OperatorView, PlanStatus, SelectedRobot, plan_camera, preview_overlays, rejection_overlays,
    render_overlays_png, validation_overlays,
};
