//! Kinematics for orcestra's twins: forward kinematics and Jacobians of URDF chains, IK
//! solvers (closed-form UR and OPW, damped least squares, CCD), reach checks, splines through
//! taught waypoints, the offline IK pre-solve into time-parameterised joint trajectories, and
//! the skid-steer model of the mobile base.
//!
//! All poses are `base_from_tip` in the chain's base link frame (REP-103), metres, radians.

pub mod balance;
pub mod chain;
pub mod error;
pub mod humanoid;
pub mod ik;
pub mod mobile;
pub mod planning;
pub mod presolve;
pub mod reach;
pub mod spline;
pub mod timing;

pub use balance::{Balance, BalanceError, balance};
pub use chain::Chain;
pub use error::KinematicsError;
pub use ik::{ArmKinematics, IkError, IkOptions, IkTarget, SolverKind, pose_error};
pub use reach::{
    ReachCheck, ReachShell, ReachVolume, reach_check, reach_shell, sample_reach_volume,
};

pub use mobile::{GoToGoal, RouteError, SkidSteer, base_route, preview_route, route_length};
pub use planning::{
    JointPlan, JointPlanError, JointPlanOptions, JointTarget, SegmentKind, ToolFreedom,
    plan_joint_path,
};
pub use presolve::{
    PresolveError, PresolveOptions, PresolvedPath, TcpWaypoint, joint_trajectory_to_start,
    presolve_arm_path,
};
pub use spline::{FloorSpline, SplineError, TcpSpline};
pub use timing::{JointPath, TimingError, TimingLimits, time_parameterize};
