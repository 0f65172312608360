//! The offline IK pre-solve: taught TCP waypoints → smooth path → arc-length samples → one IK
//! solution per sample → continuity and limit checks → a time-parameterised joint trajectory.
//!
//! Playback then writes joint drive targets straight from the trajectory (no per-frame IK), so
//! the twin follows exactly the path the preview showed. Every sample is solved warm-started
//! from the previous sample's solution (the closed-form solvers of the UR3 and KR 600 return
//! the branch nearest the seed), so the arm stays on one IK branch; a sample-to-sample joint
//! step above [`PresolveOptions::max_joint_step_rad`] means the path crosses a singularity or
//! forces a branch flip, and is reported as [`PresolveError::Discontinuity`], never returned.
//!
//! Path geometry and orientation rules are those of [`crate::spline`]: the start TCP pose
//! `FK(q0)` is the first control point; position-only waypoints keep the interpolated (held)
//! orientation. Samples are evenly spaced in arc length, at most
//! [`PresolveOptions::sample_spacing_m`] apart, and closer where taught orientations turn fast
//! enough that a sample would rotate the TCP by more than
//! [`PresolveOptions::max_rotation_step_rad`].
//!
//! The step threshold is a per-sample test: a singularity passed close by but not through can
//! give large but continuous joint steps below it; such a path is returned, and the timing
//! slows it to the joint limits.

use nalgebra::Isometry3;
use orcestra_plan::JointTrajectory;
use orcestra_robot_model::JointLimits;
use thiserror::Error;

use crate::error::KinematicsError;
use crate::ik::{ArmKinematics, IkError, IkOptions, IkTarget};
pub use crate::spline::TcpWaypoint;
use crate::spline::{SplineError, TcpSpline};
use crate::timing::{
    JointPath, TimingError, TimingLimits, check_rate, limit_usage, time_parameterize,
};

/// Largest joint step of the densified straight line of [`joint_trajectory_to_start`], rad.
pub const JOINT_MOVE_STEP_RAD: f64 = 0.01;

/// Longest joint travel of one rest-to-rest move, rad (m): ten full turns, more than any
/// joint of the catalogue travels.
pub const MAX_JOINT_MOVE: f64 = 20.0 * std::f64::consts::PI;

/// Settings of a pre-solve.
#[derive(Debug, Clone, PartialEq)]
pub struct PresolveOptions {
    /// Largest arc-length spacing of the TCP samples, m (default 0.005); the samples are
    /// evenly spaced within each segment between taught waypoints, and every waypoint is a
    /// sample (see also `max_rotation_step_rad`).
    pub sample_spacing_m: f64,
    /// Largest TCP rotation between consecutive samples, rad (default 0.01): where taught
    /// orientations turn quickly along the path, the spacing shrinks below
    /// `sample_spacing_m` to keep the samples this close in orientation too.
    pub max_rotation_step_rad: f64,
    /// Largest joint change between consecutive samples, rad (default 0.2): a larger step is
    /// a branch flip or a singularity crossing.
    pub max_joint_step_rad: f64,
    /// Playback rate ρ ∈ (0, 1] (see [`crate::timing`]; default 1).
    pub playback_rate: f64,
    /// IK tolerances and budgets per sample.
    pub ik: IkOptions,
}

impl Default for PresolveOptions {
    fn default() -> Self {
        Self {
            sample_spacing_m: 0.005,
            max_rotation_step_rad: 0.01,
            max_joint_step_rad: 0.2,
            playback_rate: 1.0,
            ik: IkOptions::default(),
        }
    }
}

/// A pre-solved arm path, ready for preview and playback.
#[derive(Debug, Clone, PartialEq)]
pub struct PresolvedPath {
    /// TCP pose of each sample, base frame.
    pub base_from_tcp_samples: Vec<Isometry3<f64>>,
    /// Arc length of each sample along the path, m.
    pub arc_length: Vec<f64>,
    /// One trajectory point per sample.
    pub trajectory: JointTrajectory,
    /// Largest joint speed of the trajectory, rad/s.
    pub peak_joint_speed: f64,
    /// Duration of the trajectory, s.
    pub duration: f64,
}

/// Why a taught path could not be pre-solved. Waypoint indices refer to the caller's slice.
#[derive(Debug, Error)]
pub enum PresolveError {
    /// No waypoints, or every waypoint coincides with the start TCP position.
    #[error("the path is empty: no waypoint away from the start pose")]
    EmptyPath,
    /// Playback rate outside (0, 1].
    #[error("playback rate {0} must lie in (0, 1]")]
    InvalidRate(f64),
    /// Sample spacing or joint step threshold not finite and positive.
    #[error("invalid option {name} = {value}")]
    InvalidOption {
        /// Field of [`PresolveOptions`].
        name: &'static str,
        /// Value given.
        value: f64,
    },
    /// The start configuration is malformed (length, NaN).
    #[error("invalid start configuration: {0}")]
    InvalidStart(#[source] KinematicsError),
    /// A waypoint holds NaN or an infinity.
    #[error("waypoint {waypoint} is not finite")]
    NonFinite {
        /// Waypoint index.
        waypoint: usize,
    },
    /// A taught waypoint lies outside the workspace.
    #[error("waypoint {waypoint} is out of reach by {distance:.4} m")]
    Unreachable {
        /// Waypoint index.
        waypoint: usize,
        /// Distance beyond the workspace, m.
        distance: f64,
    },
    /// A taught waypoint is inside the workspace but has no IK solution (joint limits, the
    /// held orientation not reachable there, or no convergence).
    #[error("waypoint {waypoint} has no IK solution: {source}")]
    WaypointUnsolvable {
        /// Waypoint index.
        waypoint: usize,
        /// The solver's reason.
        source: IkError,
    },
    /// IK failed at a path sample between waypoints.
    #[error("IK failed at sample {sample} (near waypoint {waypoint_index}): {source}")]
    IkFailed {
        /// Sample index.
        sample: usize,
        /// Taught waypoint nearest the sample along the path.
        waypoint_index: usize,
        /// The solver's reason.
        source: IkError,
    },
    /// A joint jumps between consecutive samples: branch flip or singularity crossing.
    #[error(
        "joint {joint} jumps {jump:.3} rad at sample {sample} (near waypoint {waypoint_index})"
    )]
    Discontinuity {
        /// Sample index (the jump is from `sample - 1` to `sample`).
        sample: usize,
        /// Joint index.
        joint: usize,
        /// Size of the jump, rad.
        jump: f64,
        /// Taught waypoint nearest the sample along the path.
        waypoint_index: usize,
    },
    /// A sample's solution (or the start configuration) violates a joint position limit.
    #[error("joint {joint} at {value:.4} is outside its limits at sample {sample}")]
    JointLimit {
        /// Sample index (0: the start configuration).
        sample: usize,
        /// Joint index.
        joint: usize,
        /// Joint value, rad or m.
        value: f64,
    },
    /// The path could not be built or sampled.
    #[error(transparent)]
    Spline(SplineError),
    /// The joint path could not be timed (e.g. a joint without a velocity limit).
    #[error(transparent)]
    Timing(#[from] TimingError),
}

impl From<SplineError> for PresolveError {
    fn from(e: SplineError) -> Self {
        match e {
            SplineError::NoWaypoints | SplineError::ZeroLength => PresolveError::EmptyPath,
            SplineError::NonFinite { waypoint } => PresolveError::NonFinite { waypoint },
            other => PresolveError::Spline(other),
        }
    }
}

/// Pre-solves the TCP path from `FK(q0)` through `base_from_tcp_waypoints` into a joint
/// trajectory. Each taught waypoint is checked for reach first (so the operator learns which
/// one is at fault), then every sample is solved, checked for continuity and limits, and the
/// whole is timed at `options.playback_rate`.
pub fn presolve_arm_path(
    arm: &ArmKinematics,
    q0: &[f64],
    base_from_tcp_waypoints: &[TcpWaypoint],
    options: &PresolveOptions,
) -> Result<PresolvedPath, PresolveError> {
    check_rate(options.playback_rate)
        .map_err(|_| PresolveError::InvalidRate(options.playback_rate))?;
    for (name, value) in [
        ("sample_spacing_m", options.sample_spacing_m),
        ("max_rotation_step_rad", options.max_rotation_step_rad),
        ("max_joint_step_rad", options.max_joint_step_rad),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(PresolveError::InvalidOption { name, value });
        }
    }
    let chain = arm.chain();
    chain.check(q0).map_err(PresolveError::InvalidStart)?;
    if let Some(joint) = first_out_of_limits(chain.limits(), q0) {
        return Err(PresolveError::JointLimit {
            sample: 0,
            joint,
            value: q0[joint],
        });
    }
    let timing_limits = TimingLimits::from_joint_limits(chain.limits())?;
    let spline = TcpSpline::new(&chain.fk(q0), base_from_tcp_waypoints)?;

    // Reach pre-check of every taught waypoint, in path order, seeded along the way.
    let mut seed = q0.to_vec();
    let control_s = spline.curve().control_arc_length();
    for (c, waypoint) in spline.control_waypoints().iter().enumerate() {
        let Some(waypoint) = *waypoint else { continue };
        let target = IkTarget::Pose(spline.pose_at(control_s[c]));
        match arm.solve(&target, &seed, &options.ik) {
            Ok(q) => seed = q,
            Err(IkError::Unreachable { distance }) => {
                return Err(PresolveError::Unreachable { waypoint, distance });
            }
            Err(source) => return Err(PresolveError::WaypointUnsolvable { waypoint, source }),
        }
    }

    let turn_rate = spline.max_rotation_per_metre();
    let spacing = if turn_rate > 0.0 {
        options
            .sample_spacing_m
            .min(options.max_rotation_step_rad / turn_rate)
    } else {
        options.sample_spacing_m
    };
    let samples = spline.sample_through_waypoints(spacing)?;
    let dof = chain.dof();
    let mut path = JointPath::with_capacity(dof, samples.len());
    path.positions.extend_from_slice(q0);
    for (k, sample) in samples.iter().enumerate().skip(1) {
        let previous = &path.positions[(k - 1) * dof..k * dof];
        let q = arm
            .solve(&IkTarget::Pose(sample.base_from_tcp), previous, &options.ik)
            .map_err(|source| PresolveError::IkFailed {
                sample: k,
                waypoint_index: spline.nearest_waypoint(sample.s),
                source,
            })?;
        if let Some((joint, jump)) =
            largest_step(previous, &q).filter(|&(_, jump)| jump > options.max_joint_step_rad)
        {
            return Err(PresolveError::Discontinuity {
                sample: k,
                joint,
                jump,
                waypoint_index: spline.nearest_waypoint(sample.s),
            });
        }
        if let Some(joint) = first_out_of_limits(chain.limits(), &q) {
            return Err(PresolveError::JointLimit {
                sample: k,
                joint,
                value: q[joint],
            });
        }
        path.positions.extend_from_slice(&q);
    }

    let trajectory = time_parameterize(
        chain.joint_names(),
        &path,
        &timing_limits,
        options.playback_rate,
    )?;
    let usage = limit_usage(&trajectory, &timing_limits, options.playback_rate)?;
    let duration = trajectory.duration();
    let (arc_length, base_from_tcp_samples) =
        samples.iter().map(|s| (s.s, s.base_from_tcp)).unzip();
    Ok(PresolvedPath {
        base_from_tcp_samples,
        arc_length,
        trajectory,
        peak_joint_speed: usage.peak_joint_speed,
        duration,
    })
}

/// The rest-to-rest joint move from `q_current` to `q0` along the straight line in joint
/// space, timed at `rate` (what an episode does on load: the robot returns to `q0`). Equal
/// configurations give a single point.
pub fn joint_trajectory_to_start(
    joint_names: &[String],
    q_current: &[f64],
    q0: &[f64],
    limits: &[JointLimits],
    rate: f64,
) -> Result<JointTrajectory, TimingError> {
    check_rate(rate)?;
    let timing_limits = TimingLimits::from_joint_limits(limits)?;
    let dof = timing_limits.dof();
    for (sample, q) in [q_current, q0].into_iter().enumerate() {
        if q.len() != dof {
            return Err(TimingError::WrongLength {
                sample,
                expected: dof,
                found: q.len(),
            });
        }
        if !q.iter().all(|v| v.is_finite()) {
            return Err(TimingError::NonFinite { sample });
        }
    }
    let span = largest_step(q_current, q0).map_or(0.0, |(_, d)| d);
    if span > MAX_JOINT_MOVE {
        return Err(TimingError::MoveTooLong {
            span,
            max: MAX_JOINT_MOVE,
        });
    }
    let steps = if span > 0.0 {
        ((span / JOINT_MOVE_STEP_RAD).ceil() as usize).max(2)
    } else {
        0
    };
    let mut path = JointPath::with_capacity(dof, steps + 1);
    for i in 0..=steps {
        let t = if steps == 0 {
            1.0
        } else {
            i as f64 / steps as f64
        };
        path.positions.extend(
            q_current
                .iter()
                .zip(q0)
                .map(|(a, b)| if i == steps { *b } else { a + t * (b - a) }),
        );
    }
    time_parameterize(joint_names, &path, &timing_limits, rate)
}

/// The joint with the largest change from `a` to `b`, and that change.
fn largest_step(a: &[f64], b: &[f64]) -> Option<(usize, f64)> {
    a.iter()
        .zip(b)
        .map(|(x, y)| (y - x).abs())
        .enumerate()
        .fold(None, |best, (j, d)| match best {
            Some((_, bd)) if bd >= d => best,
            _ => Some((j, d)),
        })
}

/// First joint of `q` outside its position limits.
fn first_out_of_limits(limits: &[JointLimits], q: &[f64]) -> Option<usize> {
    q.iter().zip(limits).position(|(v, l)| !l.contains(*v))
}
