//! Time parameterisation of joint-space paths under joint velocity and acceleration limits.
//!
//! # Playback rate ρ
//!
//! ρ ∈ (0, 1] is a speed override: ρ = 1 is the fastest motion along the path that the
//! limits allow, and a rate ρ plays the same motion with every time stamp divided by ρ. So
//! joint velocities scale by ρ and accelerations by ρ²: the result obeys `|v_j| ≤ ρ·v_max_j`
//! and `|a_j| ≤ ρ²·a_max_j`, and `duration(ρ) = duration(1) / ρ` exactly.
//!
//! # What the limits mean for sampled data
//!
//! The trajectory is the sequence of samples; what is checked (and what [`limit_usage`]
//! measures) is the finite differences of the positions over the time stamps: the velocity of
//! segment `i` is `(q[i+1] − q[i]) / dt[i]`, the acceleration at an interior sample is the
//! change of segment velocity over the mean of the two adjacent intervals, and the path starts
//! and ends at rest: the acceleration at the first (last) sample is the first (last) segment
//! velocity gained (lost) over half its interval. The velocities and accelerations written into
//! each [`JointTrajectoryPoint`] are these same numbers (vertex velocity: the derivative of the
//! parabola through three samples), 0 velocity at both ends.
//!
//! # Algorithm
//!
//! A TOPP-RA style pass over the path parameter `s` = sample index: per sample the state is
//! `x = ṡ²`, per segment the control is a constant path acceleration `u`, `x[i+1] = x[i] + 2u`.
//! Joint derivatives along the path come from finite differences of the samples. A backward
//! pass computes the largest controllable `x` at each sample (a 2-D linear program per sample,
//! solved exactly); a forward pass then takes the largest admissible `u` from rest. Each
//! segment's `u` must satisfy the acceleration limits at both of its end samples, so the
//! finite-difference check holds up to a tiny discretisation residue; a final exact check
//! scales all time steps uniformly so that the binding limit is met exactly (removing that
//! residue, usually well under 1 %, or the slack of very short paths).
//!
//! # Default acceleration limits
//!
//! A URDF `<limit>` has no acceleration (UR3 does not carry one; the KR 600 URDF carries the
//! vendor's `joint_limits.yaml` values). Where it is missing, `a_max = 2 s⁻¹ · v_max`
//! ([`DEFAULT_ACCELERATION_PER_VELOCITY`]): full speed is reached in half a second. A joint
//! without a velocity limit is an error: no speed is made up.

use orcestra_plan::{JointTrajectory, JointTrajectoryPoint};
use orcestra_robot_model::JointLimits;
use thiserror::Error;

mod topp;
use topp::topp_time_steps;

/// Default acceleration limit per unit velocity limit, 1/s: `a_max = 2 · v_max` when the
/// model gives no acceleration limit.
pub const DEFAULT_ACCELERATION_PER_VELOCITY: f64 = 2.0;

/// Why a path could not be time-parameterised.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TimingError {
    /// Playback rate outside (0, 1].
    #[error("playback rate {0} must lie in (0, 1]")]
    InvalidRate(f64),
    /// No samples.
    #[error("the joint path is empty")]
    EmptyPath,
    /// A sample has the wrong number of joints.
    #[error("sample {sample} has {found} joint values, expected {expected}")]
    WrongLength {
        /// Sample index.
        sample: usize,
        /// Degrees of freedom of the limits.
        expected: usize,
        /// Values found.
        found: usize,
    },
    /// A sample holds NaN or an infinity.
    #[error("sample {sample} is not finite")]
    NonFinite {
        /// Sample index.
        sample: usize,
    },
    /// Two consecutive samples are identical (a zero-length step cannot be timed).
    #[error("samples {sample} and {} are identical", sample + 1)]
    RepeatedSample {
        /// Index of the first of the two samples.
        sample: usize,
    },
    /// A joint has no finite positive velocity limit.
    #[error("joint {joint} has no finite positive velocity limit")]
    MissingVelocityLimit {
        /// Joint index.
        joint: usize,
    },
    /// A joint's acceleration limit is not finite and positive.
    #[error("joint {joint} has an invalid acceleration limit {value}")]
    InvalidAccelerationLimit {
        /// Joint index.
        joint: usize,
        /// The limit given.
        value: f64,
    },
    /// A joint-space move longer than any real joint travels (a joint value of 1e12 in a
    /// hand-edited scene): refused instead of sampled into millions of points.
    #[error("a joint would travel {span} rad (m) in one move, more than {max}")]
    MoveTooLong {
        /// The largest joint travel asked for.
        span: f64,
        /// The most one move may travel.
        max: f64,
    },
    /// The names do not match the degrees of freedom.
    #[error("{found} joint names for {expected} joints")]
    WrongNameCount {
        /// Degrees of freedom of the limits.
        expected: usize,
        /// Names given.
        found: usize,
    },
}

/// Velocity and acceleration limits per joint, at ρ = 1 (rad/s, rad/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct TimingLimits {
    /// Velocity limit per joint.
    pub velocity: Vec<f64>,
    /// Acceleration limit per joint.
    pub acceleration: Vec<f64>,
}

impl TimingLimits {
    /// From model joint limits, filling missing accelerations with the default.
    pub fn from_joint_limits(limits: &[JointLimits]) -> Result<Self, TimingError> {
        let mut velocity = Vec::with_capacity(limits.len());
        let mut acceleration = Vec::with_capacity(limits.len());
        for (joint, l) in limits.iter().enumerate() {
            if !(l.velocity.is_finite() && l.velocity > 0.0) {
                return Err(TimingError::MissingVelocityLimit { joint });
            }
            let a = l
                .acceleration
                .unwrap_or(DEFAULT_ACCELERATION_PER_VELOCITY * l.velocity);
            if !(a.is_finite() && a > 0.0) {
                return Err(TimingError::InvalidAccelerationLimit { joint, value: a });
            }
            velocity.push(l.velocity);
            acceleration.push(a);
        }
        Ok(Self {
            velocity,
            acceleration,
        })
    }

    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        self.velocity.len()
    }
}

/// A joint-space path: `len()` configurations of `dof` joints, stored row after row.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointPath {
    /// Joints per configuration.
    pub dof: usize,
    /// Configurations, row-major (`len() * dof` values).
    pub positions: Vec<f64>,
}

impl JointPath {
    /// An empty path of `dof` joints with room for `capacity` configurations.
    pub fn with_capacity(dof: usize, capacity: usize) -> Self {
        Self {
            dof,
            positions: Vec::with_capacity(dof * capacity),
        }
    }

    /// From configurations (all must have the same length as the first).
    pub fn from_rows(rows: &[Vec<f64>]) -> Result<Self, TimingError> {
        let dof = rows.first().map_or(0, Vec::len);
        let mut path = Self::with_capacity(dof, rows.len());
        for (sample, row) in rows.iter().enumerate() {
            if row.len() != dof {
                return Err(TimingError::WrongLength {
                    sample,
                    expected: dof,
                    found: row.len(),
                });
            }
            path.positions.extend_from_slice(row);
        }
        Ok(path)
    }

    /// Number of configurations.
    pub fn len(&self) -> usize {
        self.positions.len().checked_div(self.dof).unwrap_or(0)
    }

    /// Whether there is no configuration.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Configuration `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.positions[i * self.dof..(i + 1) * self.dof]
    }
}

/// Peak use of the limits by a trajectory, from finite differences (see the module docs):
/// ratios of `|v|` to `ρ·v_max` and of `|a|` to `ρ²·a_max`, maximised over samples and joints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimitUsage {
    /// Largest velocity ratio (≤ 1 respects the limits).
    pub velocity: f64,
    /// Largest acceleration ratio (≤ 1 respects the limits).
    pub acceleration: f64,
    /// Largest joint speed, rad/s.
    pub peak_joint_speed: f64,
}

/// Validates the playback rate ρ ∈ (0, 1].
pub fn check_rate(rate: f64) -> Result<(), TimingError> {
    if rate.is_finite() && rate > 0.0 && rate <= 1.0 {
        Ok(())
    } else {
        Err(TimingError::InvalidRate(rate))
    }
}

/// Times `path` as fast as `limits` allow at playback rate `rate`, from rest to rest.
/// One sample gives a single point at t = 0.
pub fn time_parameterize(
    joint_names: &[String],
    path: &JointPath,
    limits: &TimingLimits,
    rate: f64,
) -> Result<JointTrajectory, TimingError> {
    check_rate(rate)?;
    let dof = limits.dof();
    if joint_names.len() != dof {
        return Err(TimingError::WrongNameCount {
            expected: dof,
            found: joint_names.len(),
        });
    }
    if path.is_empty() {
        return Err(TimingError::EmptyPath);
    }
    if path.dof != dof || !path.positions.len().is_multiple_of(dof.max(1)) {
        return Err(TimingError::WrongLength {
            sample: 0,
            expected: dof,
            found: path.dof,
        });
    }
    let n = path.len();
    if let Some(i) = (0..n).find(|&i| !path.row(i).iter().all(|v| v.is_finite())) {
        return Err(TimingError::NonFinite { sample: i });
    }
    if let Some(i) = (0..n.saturating_sub(1)).find(|&i| path.row(i) == path.row(i + 1)) {
        return Err(TimingError::RepeatedSample { sample: i });
    }
    let mut dt = if n == 1 {
        Vec::new()
    } else if n == 2 {
        vec![single_step_time(path, limits)]
    } else {
        topp_time_steps(path, limits)
    };
    // Exact finite-difference check, then one uniform time scaling that makes the binding
    // limit exactly active: removes the discretisation residue (or slack) of the profile.
    let usage = usage_of_steps(path, &dt, limits, 1.0);
    let binding = usage.velocity.max(usage.acceleration.sqrt());
    let scale = if binding > 0.0 && binding.is_finite() {
        binding * (1.0 + 1e-12)
    } else {
        1.0
    };
    for h in &mut dt {
        *h *= scale / rate;
    }
    Ok(build_trajectory(joint_names, path, &dt))
}

/// Finite-difference use of the limits by `trajectory` at playback rate `rate`. Errors when
/// a point's positions do not match the limits' degrees of freedom.
pub fn limit_usage(
    trajectory: &JointTrajectory,
    limits: &TimingLimits,
    rate: f64,
) -> Result<LimitUsage, TimingError> {
    check_rate(rate)?;
    let dof = limits.dof();
    let mut path = JointPath::with_capacity(dof, trajectory.points.len());
    for (sample, p) in trajectory.points.iter().enumerate() {
        if p.positions.len() != dof {
            return Err(TimingError::WrongLength {
                sample,
                expected: dof,
                found: p.positions.len(),
            });
        }
        path.positions.extend_from_slice(&p.positions);
    }
    let dt: Vec<f64> = trajectory
        .points
        .windows(2)
        .map(|w| w[1].time_from_start - w[0].time_from_start)
        .collect();
    Ok(usage_of_steps(&path, &dt, limits, rate))
}

/// Limit usage of `path` timed by steps `dt` (rest at both ends).
fn usage_of_steps(path: &JointPath, dt: &[f64], limits: &TimingLimits, rate: f64) -> LimitUsage {
    let (n, dof) = (path.len(), path.dof);
    let mut usage = LimitUsage::default();
    if n < 2 || dt.len() + 1 != n {
        return usage;
    }
    let inv_v: Vec<f64> = limits.velocity.iter().map(|v| 1.0 / (rate * v)).collect();
    let inv_a: Vec<f64> = limits
        .acceleration
        .iter()
        .map(|a| 1.0 / (rate * rate * a))
        .collect();
    // Segment velocities of the previous segment (rest before the first).
    let mut previous = vec![0.0; dof];
    let mut previous_dt = 0.0;
    for i in 0..n {
        let (here, next) = (path.row(i), (i + 1 < n).then(|| path.row(i + 1)));
        let h = dt.get(i).copied().unwrap_or(0.0);
        let mean = 0.5 * (h + previous_dt);
        for j in 0..dof {
            let v = next.map_or(0.0, |next| (next[j] - here[j]) / h);
            let a = (v - previous[j]) / mean;
            usage.acceleration = usage.acceleration.max(a.abs() * inv_a[j]);
            usage.velocity = usage.velocity.max(v.abs() * inv_v[j]);
            usage.peak_joint_speed = usage.peak_joint_speed.max(v.abs());
            previous[j] = v;
        }
        previous_dt = h;
    }
    usage
}

/// Time of a lone rest-to-rest step: `2|Δq| / dt² ≤ a` and `|Δq| / dt ≤ v`.
fn single_step_time(path: &JointPath, limits: &TimingLimits) -> f64 {
    single_step_time_between(path.row(0), path.row(1), limits)
}

fn single_step_time_between(q0: &[f64], q1: &[f64], limits: &TimingLimits) -> f64 {
    (0..q0.len())
        .map(|j| {
            let d = (q1[j] - q0[j]).abs();
            (2.0 * d / limits.acceleration[j])
                .sqrt()
                .max(d / limits.velocity[j])
        })
        .fold(0.0, f64::max)
}

/// Builds the trajectory from the path and its time steps (see the module docs for the
/// velocities and accelerations written).
fn build_trajectory(joint_names: &[String], path: &JointPath, dt: &[f64]) -> JointTrajectory {
    let (n, dof) = (path.len(), path.dof);
    let seg_v = |k: usize, j: usize| (path.row(k + 1)[j] - path.row(k)[j]) / dt[k];
    let mut points = Vec::with_capacity(n);
    let mut t = 0.0;
    for i in 0..n {
        let mut velocities = vec![0.0; dof];
        let mut accelerations = vec![0.0; dof];
        if n >= 2 {
            for j in 0..dof {
                accelerations[j] = if i == 0 {
                    seg_v(0, j) / (0.5 * dt[0])
                } else if i == n - 1 {
                    -seg_v(n - 2, j) / (0.5 * dt[n - 2])
                } else {
                    let (h0, h1) = (dt[i - 1], dt[i]);
                    velocities[j] = (h1 * seg_v(i - 1, j) + h0 * seg_v(i, j)) / (h0 + h1);
                    (seg_v(i, j) - seg_v(i - 1, j)) / (0.5 * (h0 + h1))
                };
            }
        }
        points.push(JointTrajectoryPoint {
            time_from_start: t,
            positions: path.row(i).to_vec(),
            velocities,
            accelerations,
        });
        if i + 1 < n {
            t += dt[i];
        }
    }
    JointTrajectory {
        gripper_events: Vec::new(),
        joint_names: joint_names.to_vec(),
        points,
    }
}
