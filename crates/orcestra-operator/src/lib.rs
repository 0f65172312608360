//! The operator workflow of orcestra, independent of any window or headset: placing twins
//! (a ghost that lands on support surfaces), jogging joints and the TCP, teaching waypoints,
//! the language path, preview, confirm or cancel, execution on the physics twin in a
//! background thread (animated from the twin's own states), saving and replaying episodes.
//!
//! The desktop window (`orcestra-desktop`), its script runner and the headset front end
//! drive the same [`AppState`] methods, so what is tested under Xvfb is what runs on the
//! Quest. Every plan goes through [`orcestra_pipeline::Pipeline`] (propose → validate →
//! edit → confirm → execute); nothing here calls IK or physics directly. No window, input
//! or async-runtime dependency lives here: the crate builds for `aarch64-linux-android`.

pub mod exec;
pub mod language;
pub mod picking;
pub mod state;
mod teach;
pub mod view;

pub use state::{AppState, Level, PlanStage, TaughtPoint, Tool};
pub use view::{
    plan_camera, preview_overlays, rejection_overlays, render_overlays_png, validation_overlays,
};
