//! The physics twin on rapier (f64): arms on joint drives, the Scout V2 on real wheel
//! contact, the G1 humanoid on posture drives.
//!
//! Build a [`TwinWorld`] from a [`orcestra_plan::Scene`], then drive it with what the
//! pipeline validated: joint trajectories ([`TwinWorld::execute_joint_trajectory`]) and
//! routes ([`TwinWorld::drive_route`]). The twin knows no episodes and plans nothing (no IK,
//! no route planning): it runs the artefact it is handed or stops. Every execution returns a
//! serde report: completed or aborted (collision, joint limit, instability, non-finite
//! state, timeout) with tracking figures.
//!
//! Modules: [`world`](TwinWorld::from_scene) builds the twin from a scene, `robot_body`
//! turns a URDF into rapier bodies and joints (multibody for arms and the G1, impulse for the
//! Scout's wheels), [`arm`] holds the drive gains and trajectory checks, [`mobile`] the
//! Scout's wheel drives and route following, [`humanoid`] the G1's balance
//! check; stepping, tasks and their checks live in `exec` and `watch`, reading the state in
//! `state`; end-of-arm tools (`PlacedRobot::tool`) are built in `tool` and the gripper
//! events of a trajectory (grasp, release, the held object's checks) run in `grasp`. ARCHITECTURE.md (the physics section) explains the choices.
//!
//! Frames and units follow the workspace: world z up, metres, radians, poses as
//! `nalgebra::Isometry3<f64>` named `a_from_b`. rapier's own math (glam) appears only in
//! `convert`, the one boundary module; no rapier or glam type is public.

pub mod arm;
mod convert;
mod error;
mod exec;
mod grasp;
pub mod humanoid;
mod jog;
pub mod mobile;
mod report;
mod robot_body;
mod state;
mod tags;
mod tool;
mod watch;
mod world;

pub use arm::LimitPolicy;
pub use error::PhysicsError;
pub use exec::{DriveError, ExecutionOptions};
pub use grasp::{GRASP_FORCE_FRACTION, WEAK_GRASP_STEPS};
pub use humanoid::{BalanceCheck, DEFAULT_BALANCE_MARGIN_M};
pub use report::{
    AbortReason, ClampedTarget, ExecutionReport, ExecutionSample, GraspRecord, OBJECT_MOVED_M,
    ObjectMoved, Outcome, PlanarPose, TrackingFigures,
};
pub use world::{TwinWorld, WorldOptions};
