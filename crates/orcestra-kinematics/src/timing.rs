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

/// A band `|u + h·x| ≤ c` on the path acceleration (one joint's limit at one sample).
#[derive(Debug, Clone, Copy)]
struct Band {
    h: f64,
    c: f64,
}

/// The constraints of one segment on (x, u): acceleration bands, `x + 2u ∈ [0, x_next_max]`
/// and a bound on x alone (from rows without u).
#[derive(Debug, Default)]
struct SegmentBounds {
    bands: Vec<Band>,
    x_next_max: f64,
    x_max: f64,
}

impl SegmentBounds {
    /// Adds `|alpha·x + beta·u| ≤ gamma` (`gamma > 0`, so x = u = 0 stays feasible).
    fn push(&mut self, alpha: f64, beta: f64, gamma: f64) {
        if beta.abs() < 1e-300 {
            if alpha != 0.0 {
                self.x_max = self.x_max.min(gamma / alpha.abs());
            }
            return;
        }
        self.bands.push(Band {
            h: alpha / beta,
            c: gamma / beta.abs(),
        });
    }

    /// Largest lower and smallest upper bound on u at x, and the slope d(upper − lower)/dx
    /// of the active pieces.
    fn interval(&self, x: f64) -> (f64, f64, f64) {
        let (mut lo, mut lo_h) = (-0.5 * x, 0.5);
        let (mut hi, mut hi_h) = (0.5 * (self.x_next_max - x), 0.5);
        for b in &self.bands {
            let centre = -b.h * x;
            if centre - b.c > lo {
                (lo, lo_h) = (centre - b.c, b.h);
            }
            if centre + b.c < hi {
                (hi, hi_h) = (centre + b.c, b.h);
            }
        }
        (lo, hi, lo_h - hi_h)
    }

    /// Smallest upper bound on u at x.
    fn upper(&self, x: f64) -> f64 {
        self.bands
            .iter()
            .map(|b| b.c - b.h * x)
            .fold(0.5 * (self.x_next_max - x), f64::min)
    }

    /// Largest x in [0, cap] for which some u satisfies the constraints.
    ///
    /// φ(x) = min upper − max lower is concave with φ(0) ≥ 0, so Newton steps from the right
    /// on its active pieces converge monotonically to its largest root in a few steps.
    fn max_feasible_x(&self, cap: f64) -> f64 {
        let mut x = cap.min(self.x_max);
        for _ in 0..64 {
            let (lo, hi, slope) = self.interval(x);
            if lo <= hi + 1e-12 * lo.abs().max(hi.abs()).max(1.0) {
                return x;
            }
            if slope >= 0.0 {
                return 0.0;
            }
            let next = (x - (hi - lo) / slope).max(0.0);
            if next >= x {
                return x; // at the root, to rounding
            }
            x = next;
        }
        0.0
    }
}

/// Per-sample path derivatives: `q'` (central difference) and `q''` (second difference).
struct Derivatives {
    first: Vec<f64>,
    second: Vec<f64>,
    /// Largest `ṡ²` the velocity limits allow at each sample.
    x_velocity: Vec<f64>,
}

fn derivatives(path: &JointPath, limits: &TimingLimits) -> Derivatives {
    let (n, dof) = (path.len(), path.dof);
    let mut first = vec![0.0; n * dof];
    let mut second = vec![0.0; n * dof];
    let mut x_velocity = vec![f64::INFINITY; n];
    for i in 0..n {
        for j in 0..dof {
            let back = (i > 0).then(|| path.row(i)[j] - path.row(i - 1)[j]);
            let fwd = (i + 1 < n).then(|| path.row(i + 1)[j] - path.row(i)[j]);
            let (d1, d2, m) = match (back, fwd) {
                (Some(b), Some(f)) => (0.5 * (b + f), f - b, b.abs().max(f.abs())),
                (Some(b), None) => (b, 0.0, b.abs()),
                (None, Some(f)) => (f, 0.0, f.abs()),
                (None, None) => (0.0, 0.0, 0.0),
            };
            first[i * dof + j] = d1;
            second[i * dof + j] = d2;
            if m > 0.0 {
                let bound = limits.velocity[j] / m;
                x_velocity[i] = x_velocity[i].min(bound * bound);
            }
        }
    }
    Derivatives {
        first,
        second,
        x_velocity,
    }
}

/// Constraints on (x_i, u_i) for segment i: acceleration limits at samples i and i + 1
/// (`x_{i+1} = x_i + 2u_i`) and `0 ≤ x_{i+1} ≤ x_next_max`.
fn segment_constraints(
    d: &Derivatives,
    limits: &TimingLimits,
    i: usize,
    x_next_max: f64,
    out: &mut SegmentBounds,
) {
    out.bands.clear();
    out.x_next_max = x_next_max;
    out.x_max = f64::INFINITY;
    let dof = limits.dof();
    for j in 0..dof {
        let a = limits.acceleration[j];
        let (q1, q2) = (d.first[i * dof + j], d.second[i * dof + j]);
        let (p1, p2) = (d.first[(i + 1) * dof + j], d.second[(i + 1) * dof + j]);
        // |q2·x + q1·u| ≤ a at sample i; |p2·(x + 2u) + p1·u| ≤ a at sample i + 1.
        out.push(q2, q1, a);
        out.push(p2, 2.0 * p2 + p1, a);
    }
}

/// Refinement passes of [`topp_time_steps`] at most.
const REFINEMENT_PASSES: usize = 8;
/// Acceleration overshoot (ratio) below which the profile is left to the uniform scaling.
const REFINEMENT_THRESHOLD: f64 = 1.001;

/// Time steps of the fastest admissible traversal at ρ = 1 (n ≥ 3 samples).
///
/// Where the finite-difference acceleration of a profile overshoots (a sharp corner of the
/// joint path, where `ṡ²` differs between neighbours), the `ṡ²` caps at that sample and its
/// neighbours are lowered by the overshoot and the passes rerun, so one corner does not slow
/// the whole path through the final uniform scaling.
fn topp_time_steps(path: &JointPath, limits: &TimingLimits) -> Vec<f64> {
    let n = path.len();
    let d = derivatives(path, limits);
    let mut caps = d.x_velocity.clone();
    caps[0] = 0.0;
    caps[n - 1] = 0.0;
    let mut cs = SegmentBounds::default();
    let mut x_ctrl = vec![0.0; n];
    let mut x = vec![0.0; n];
    let mut ratios = vec![0.0; n];
    let mut dt = Vec::with_capacity(n - 1);
    for pass in 0..=REFINEMENT_PASSES {
        // Backward pass: controllable x at each sample.
        x_ctrl[n - 1] = 0.0;
        for i in (0..n - 1).rev() {
            segment_constraints(&d, limits, i, x_ctrl[i + 1], &mut cs);
            x_ctrl[i] = cs.max_feasible_x(caps[i]);
        }
        // Forward pass from rest with the largest admissible path acceleration.
        x[0] = 0.0;
        for i in 0..n - 1 {
            segment_constraints(&d, limits, i, x_ctrl[i + 1], &mut cs);
            // Rounding may leave the interval empty by a hair; the final check absorbs it.
            let hi = cs.upper(x[i]);
            x[i + 1] = (x[i] + 2.0 * hi).clamp(0.0, x_ctrl[i + 1]);
        }
        dt.clear();
        dt.extend((0..n - 1).map(|i| {
            let speed_sum = x[i].sqrt() + x[i + 1].sqrt();
            if speed_sum > 0.0 {
                2.0 / speed_sum
            } else {
                // Both ends at rest (degenerate): time the step alone, rest to rest.
                single_step_time_between(path.row(i), path.row(i + 1), limits)
            }
        }));
        if pass == REFINEMENT_PASSES {
            break;
        }
        acceleration_ratios(path, &dt, limits, &mut ratios);
        if ratios.iter().all(|r| *r <= REFINEMENT_THRESHOLD) {
            break;
        }
        for (i, &r) in ratios.iter().enumerate().take(n - 1).skip(1) {
            if r > REFINEMENT_THRESHOLD {
                for k in i - 1..=i + 1 {
                    caps[k] = caps[k].min(x[k] / r);
                }
            }
        }
    }
    dt
}

/// Finite-difference acceleration ratio `max_j |a_j| / a_max_j` at each interior sample
/// (0 at the ends, which the profile meets exactly).
fn acceleration_ratios(path: &JointPath, dt: &[f64], limits: &TimingLimits, out: &mut [f64]) {
    let n = path.len();
    out.fill(0.0);
    for i in 1..n - 1 {
        let (prev, here, next) = (path.row(i - 1), path.row(i), path.row(i + 1));
        let mean = 0.5 * (dt[i] + dt[i - 1]);
        out[i] = (0..path.dof)
            .map(|j| {
                let a = ((next[j] - here[j]) / dt[i] - (here[j] - prev[j]) / dt[i - 1]) / mean;
                a.abs() / limits.acceleration[j]
            })
            .fold(0.0, f64::max);
    }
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
        joint_names: joint_names.to_vec(),
        points,
    }
}
