//! The physics twin on rapier (f64): arms on joint drives, the Scout V2 on real wheel
//! contact, the G1 humanoid on posture drives, and episode replay relative to where a twin
//! stands now.
//!
//! Build a [`TwinWorld`] from a [`orcestra_plan::Scene`], then drive it: joint trajectories
//! ([`TwinWorld::execute_joint_trajectory`]), routes ([`TwinWorld::drive_route`]), humanoid
//! reaches ([`TwinWorld::reach`]) or whole episodes ([`replay_episode`]). Every execution
//! returns a serde report: completed or aborted (collision, joint limit, instability,
//! non-finite state, timeout) with tracking figures.
//!
//! Modules: [`world`](TwinWorld::from_scene) builds the twin from a scene, [`robot_body`]
//! turns a URDF into rapier bodies and joints (multibody for arms and the G1, impulse for the
//! Scout's wheels), [`arm`] holds the drive gains and trajectory checks, [`mobile`] the
//! Scout's wheel drives and route following, [`humanoid`] the G1's reaches and balance
//! check; stepping, tasks and their checks live in `exec` and `watch`, reading the state in
//! `state`, episode replay in `replay`. `PHYSICS.md` beside this crate explains the choices.
//!
//! Frames and units follow the workspace: world z up, metres, radians, poses as
//! `nalgebra::Isometry3<f64>` named `a_from_b`. rapier's own math (glam) appears only in
//! [`convert`], the one boundary module.

pub mod arm;
pub mod convert;
mod error;
mod exec;
pub mod humanoid;
mod jog;
pub mod mobile;
mod replay;
mod report;
pub mod robot_body;
mod state;
mod tags;
mod watch;
mod world;

pub use arm::LimitPolicy;
pub use error::PhysicsError;
pub use exec::{DriveError, ExecutionOptions};
pub use humanoid::{BalanceCheck, ReachReport};
pub use replay::{ReplayOptions, ReplayReport, replay_episode};
pub use report::{
    AbortReason, ClampedTarget, ExecutionReport, ExecutionSample, Outcome, PlanarPose,
    TrackingFigures,
};
pub use world::{TwinWorld, WorldOptions};
