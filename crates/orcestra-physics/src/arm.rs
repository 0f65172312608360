//! Joint drives: gains from each robot's limits, joint trajectories prepared for the drives
//! (checked, mapped to the robot's joints, clamped to the limits *and reported*), and the
//! tracking statistics.
//!
//! ## Drive law and gains
//!
//! Every movable joint of an arm or of the G1 carries a rapier joint motor with a position
//! and a velocity target, acceleration based (`MotorModel::AccelerationBased`, solved
//! implicitly inside the constraint solver):
//! `q̈ = k·(q*(t+dt) − q) + c·(q̇*(t+dt) − q̇)`, torque capped at the URDF effort limit.
//! The targets are the trajectory sampled at the *end* of the step (velocity feed-forward
//! included), so a ramp is tracked without lag and the residual error is the acceleration
//! term `q̈*/k`. Gains per joint:
//!
//! - `ω = clamp(√(a · L / e), 20 rad/s, 0.5 / dt)` with `a` the joint's acceleration limit
//!   (URDF 1.2 `acceleration`; `5 s⁻¹ × velocity limit` when the URDF has none, as for the
//!   UR3), `L` the robot's reach (farthest link origin from the base at zero, ≥ 0.2 m) and
//!   `e = 0.1 mm` the design TCP error, so a full-limit acceleration costs at most about `e`
//!   at the tool;
//! - `k = ω²`, `c = 2ζω` with `ζ = 1` (critically damped);
//! - motor force cap = the URDF effort (unbounded when the URDF gives none).
//!
//! At 500 Hz `ω·dt ≤ 0.5`, well inside the implicit solver's accurate range.
//!
//! ## Gravity
//!
//! Gravity acts on everything; the links of multibody robots (arms, G1) are
//! gravity-compensated (rapier `gravity_scale = 0` on their bodies), which is exactly the
//! feed-forward torque `τ_g = Σ J_iᵀ m_i g` an industrial controller adds (the KR 600 also has
//! a mechanical counterbalance on A2). The drives therefore spend their effort on motion
//! only; a held payload would not be compensated ([`crate::WorldOptions`] can switch the
//! compensation off).

use nalgebra::Isometry3;
use orcestra_plan::JointTrajectory;
use orcestra_robot_model::{JointLimits, RobotDescription};

use crate::report::{AbortReason, ClampedTarget, TrackingFigures};
use crate::robot_body::DriveGains;

/// Design TCP error of the gain formula, m.
pub const DESIGN_TCP_ERROR_M: f64 = 1e-4;
/// Lowest drive bandwidth, rad/s.
pub const MIN_DRIVE_OMEGA: f64 = 20.0;
/// Damping ratio of the drives.
pub const DRIVE_DAMPING_RATIO: f64 = 1.0;

/// Reach of a robot: the farthest link origin from the base link at the zero configuration
/// (at least 0.2 m), m.
pub fn reach_m(desc: &RobotDescription, base_link: usize) -> f64 {
    let zero = vec![0.0; desc.dof()];
    let Ok(poses) = desc.link_poses(&zero) else {
        return 0.2;
    };
    let base = poses[base_link].translation.vector;
    poses
        .iter()
        .map(|p| (p.translation.vector - base).norm())
        .fold(0.2, f64::max)
}

/// Drive gains of every movable joint (joint-vector order), from the limits, the reach and
/// the time step (formula in the module doc).
pub fn drive_gains(desc: &RobotDescription, base_link: usize, dt: f64) -> Vec<DriveGains> {
    let reach = reach_m(desc, base_link);
    let omega_max = (0.5 / dt).max(MIN_DRIVE_OMEGA);
    desc.movable_joint_limits()
        .iter()
        .map(|l| {
            let accel = l
                .acceleration
                .filter(|a| a.is_finite() && *a > 0.0)
                .unwrap_or_else(|| {
                    if l.velocity.is_finite() && l.velocity > 0.0 {
                        5.0 * l.velocity
                    } else {
                        10.0
                    }
                });
            let omega = (accel * reach / DESIGN_TCP_ERROR_M)
                .sqrt()
                .clamp(MIN_DRIVE_OMEGA, omega_max);
            DriveGains {
                stiffness: omega * omega,
                damping: 2.0 * DRIVE_DAMPING_RATIO * omega,
                max_effort: if l.effort.is_finite() && l.effort > 0.0 {
                    l.effort
                } else {
                    f64::MAX
                },
            }
        })
        .collect()
}

/// What to do with trajectory targets beyond the joint limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitPolicy {
    /// Clamp them to the limit and list them in the report's `clamped_targets`.
    #[default]
    Clamp,
    /// Refuse the trajectory: abort with [`AbortReason::JointLimit`] before moving.
    Abort,
}

/// A joint trajectory checked and mapped onto a robot's drives.
#[derive(Debug, Clone)]
pub struct PreparedTrajectory {
    /// Robot joint-vector index of each trajectory column.
    pub dof_indices: Vec<usize>,
    /// Trajectory joint names.
    pub names: Vec<String>,
    /// Sample times, s from the start (non-decreasing).
    pub times: Vec<f64>,
    /// Positions as requested, per point.
    pub requested: Vec<Vec<f64>>,
    /// Positions clamped into the limits, per point (what the drives get).
    pub positions: Vec<Vec<f64>>,
    /// Velocities per point (empty rows when the trajectory has none).
    pub velocities: Vec<Vec<f64>>,
    /// Clamped targets, for the report.
    pub clamped: Vec<ClampedTarget>,
}

/// Why a trajectory cannot be prepared: a structural mistake (an error for the caller) or
/// a value problem the execution reports as an abort (NaN, a refused limit).
#[derive(Debug, Clone, PartialEq)]
pub enum PrepareError {
    /// Names, lengths or times do not fit; the text says which.
    Invalid(String),
    /// The trajectory cannot run: abort before moving.
    Abort(AbortReason),
}

impl PreparedTrajectory {
    /// Checks `traj` against the robot's movable joints and limits.
    pub fn new(
        traj: &JointTrajectory,
        joint_names: &[&str],
        limits: &[JointLimits],
        policy: LimitPolicy,
    ) -> Result<PreparedTrajectory, PrepareError> {
        if traj.points.is_empty() {
            return Err(PrepareError::Invalid("the trajectory has no points".into()));
        }
        if traj.joint_names.is_empty() {
            return Err(PrepareError::Invalid(
                "the trajectory names no joints".into(),
            ));
        }
        let mut dof_indices = Vec::with_capacity(traj.joint_names.len());
        for name in &traj.joint_names {
            let Some(i) = joint_names.iter().position(|n| n == name) else {
                return Err(PrepareError::Invalid(format!(
                    "joint `{name}` is not a movable joint of the robot (joints: {})",
                    joint_names.join(", ")
                )));
            };
            if dof_indices.contains(&i) {
                return Err(PrepareError::Invalid(format!(
                    "joint `{name}` appears twice"
                )));
            }
            dof_indices.push(i);
        }
        let n = dof_indices.len();
        let mut last_t = 0.0;
        let mut times = Vec::with_capacity(traj.points.len());
        for (k, p) in traj.points.iter().enumerate() {
            if p.positions.len() != n {
                return Err(PrepareError::Invalid(format!(
                    "point {k} has {} positions for {n} joints",
                    p.positions.len()
                )));
            }
            if !(p.velocities.is_empty() || p.velocities.len() == n) {
                return Err(PrepareError::Invalid(format!(
                    "point {k} has {} velocities for {n} joints",
                    p.velocities.len()
                )));
            }
            let t = p.time_from_start;
            if !t.is_finite() {
                return Err(PrepareError::Abort(AbortReason::NonFinite {
                    what: format!("trajectory point {k}: time_from_start is {t}"),
                }));
            }
            if t < 0.0 || t < last_t {
                return Err(PrepareError::Invalid(format!(
                    "point {k}: time_from_start {t} s is negative or decreasing"
                )));
            }
            if let Some(j) = p
                .positions
                .iter()
                .chain(&p.velocities)
                .position(|v| !v.is_finite())
            {
                let joint = &traj.joint_names[j % n];
                return Err(PrepareError::Abort(AbortReason::NonFinite {
                    what: format!("trajectory point {k}: joint `{joint}` value is not finite"),
                }));
            }
            last_t = t;
            times.push(t);
        }
        let requested: Vec<Vec<f64>> = traj.points.iter().map(|p| p.positions.clone()).collect();
        let mut positions = requested.clone();
        let mut clamped = Vec::new();
        for (c, &dof) in dof_indices.iter().enumerate() {
            let l = limits[dof];
            let mut entry: Option<ClampedTarget> = None;
            for (k, row) in positions.iter_mut().enumerate() {
                let v = row[c];
                let to = v.clamp(l.lower, l.upper);
                if to != v {
                    let excess = (v - to).abs();
                    let e = entry.get_or_insert(ClampedTarget {
                        joint: traj.joint_names[c].clone(),
                        points: 0,
                        first_time_s: times[k],
                        max_excess: 0.0,
                        clamped_to: to,
                    });
                    e.points += 1;
                    if excess > e.max_excess {
                        e.max_excess = excess;
                        e.clamped_to = to;
                    }
                    row[c] = to;
                }
            }
            if let Some(e) = entry {
                if policy == LimitPolicy::Abort {
                    let value = if e.clamped_to == l.upper {
                        e.clamped_to + e.max_excess
                    } else {
                        e.clamped_to - e.max_excess
                    };
                    return Err(PrepareError::Abort(AbortReason::JointLimit {
                        joint: e.joint,
                        value,
                        lower: l.lower,
                        upper: l.upper,
                    }));
                }
                tracing::warn!(
                    joint = %e.joint,
                    points = e.points,
                    max_excess = e.max_excess,
                    "joint targets beyond the limit, clamped"
                );
                clamped.push(e);
            }
        }
        let velocities = traj.points.iter().map(|p| p.velocities.clone()).collect();
        Ok(PreparedTrajectory {
            dof_indices,
            names: traj.joint_names.clone(),
            times,
            requested,
            positions,
            velocities,
            clamped,
        })
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }

    /// Drive targets at time `t` (s from the start): clamped positions and velocities,
    /// cubic Hermite between points when the trajectory has velocities, linear otherwise;
    /// held at the ends (zero velocity). Also the requested (unclamped) positions, for the
    /// tracking figures. Velocities of a clamped joint are zeroed while it sits at the limit.
    pub fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], requested: &mut [f64]) {
        let n = self.dof_indices.len();
        let last = self.times.len() - 1;
        if t <= self.times[0] || last == 0 {
            pos[..n].copy_from_slice(&self.positions[0]);
            requested[..n].copy_from_slice(&self.requested[0]);
            vel[..n].fill(0.0);
            return;
        }
        if t >= self.times[last] {
            pos[..n].copy_from_slice(&self.positions[last]);
            requested[..n].copy_from_slice(&self.requested[last]);
            vel[..n].fill(0.0);
            return;
        }
        let i = self.times.partition_point(|&x| x <= t).clamp(1, last);
        let (t0, t1) = (self.times[i - 1], self.times[i]);
        let h = t1 - t0;
        let s = if h > 0.0 { (t - t0) / h } else { 1.0 };
        let hermite = !self.velocities[i - 1].is_empty() && !self.velocities[i].is_empty();
        for c in 0..n {
            let (a, b) = (self.requested[i - 1][c], self.requested[i][c]);
            let (p, v) = if hermite && h > 0.0 {
                let (va, vb) = (self.velocities[i - 1][c] * h, self.velocities[i][c] * h);
                let (s2, s3) = (s * s, s * s * s);
                let p = (2.0 * s3 - 3.0 * s2 + 1.0) * a
                    + (s3 - 2.0 * s2 + s) * va
                    + (-2.0 * s3 + 3.0 * s2) * b
                    + (s3 - s2) * vb;
                let dp = (6.0 * s2 - 6.0 * s) * a
                    + (3.0 * s2 - 4.0 * s + 1.0) * va
                    + (-6.0 * s2 + 6.0 * s) * b
                    + (3.0 * s2 - 2.0 * s) * vb;
                (p, dp / h)
            } else if h > 0.0 {
                (a + s * (b - a), (b - a) / h)
            } else {
                (b, 0.0)
            };
            requested[c] = p;
            let (ca, cb) = (self.positions[i - 1][c], self.positions[i][c]);
            if ca != a || cb != b {
                // Clamped segment: follow the clamped samples linearly.
                pos[c] = ca + s * (cb - ca);
                vel[c] = if h > 0.0 { (cb - ca) / h } else { 0.0 };
            } else {
                pos[c] = p;
                vel[c] = v;
            }
        }
    }
}

/// Running tracking statistics of one execution.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    names: Vec<String>,
    joint_sq: Vec<f64>,
    joint_max: Vec<f64>,
    tcp_sq: f64,
    tcp_max: f64,
    samples: u64,
}

impl Tracker {
    /// A tracker for these joints.
    pub fn new(names: Vec<String>) -> Tracker {
        let n = names.len();
        Tracker {
            names,
            joint_sq: vec![0.0; n],
            joint_max: vec![0.0; n],
            ..Tracker::default()
        }
    }

    /// Adds one step: joint errors (trajectory order) and the TCP error, m.
    pub fn add(&mut self, joint_errors: &[f64], tcp_error: f64) {
        for (k, e) in joint_errors.iter().enumerate() {
            let e = e.abs();
            self.joint_sq[k] += e * e;
            self.joint_max[k] = self.joint_max[k].max(e);
        }
        self.tcp_sq += tcp_error * tcp_error;
        self.tcp_max = self.tcp_max.max(tcp_error);
        self.samples += 1;
    }

    /// The figures so far.
    pub fn figures(&self) -> TrackingFigures {
        let n = self.samples.max(1) as f64;
        TrackingFigures {
            tcp_rms_m: (self.tcp_sq / n).sqrt(),
            tcp_max_m: self.tcp_max,
            joint_names: self.names.clone(),
            joint_rms_rad: self.joint_sq.iter().map(|s| (s / n).sqrt()).collect(),
            joint_max_rad: self.joint_max.clone(),
            samples: self.samples,
        }
    }
}

/// Distance between the origins of two poses, m.
pub fn origin_distance(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use orcestra_plan::JointTrajectoryPoint;

    fn limits() -> Vec<JointLimits> {
        vec![
            JointLimits {
                lower: -1.0,
                upper: 1.0,
                velocity: 1.0,
                effort: 10.0,
                acceleration: None,
            };
            2
        ]
    }

    fn traj(values: &[[f64; 2]]) -> JointTrajectory {
        JointTrajectory {
            gripper_events: Vec::new(),
            joint_names: vec!["a".into(), "b".into()],
            points: values
                .iter()
                .enumerate()
                .map(|(k, v)| JointTrajectoryPoint {
                    time_from_start: k as f64,
                    positions: v.to_vec(),
                    velocities: vec![],
                    accelerations: vec![],
                })
                .collect(),
        }
    }

    #[test]
    fn targets_past_limits_are_clamped_and_reported() {
        let t = traj(&[[0.0, 0.0], [1.5, 0.0], [0.5, -1.2]]);
        let p = PreparedTrajectory::new(&t, &["a", "b"], &limits(), LimitPolicy::Clamp).unwrap();
        assert_eq!(p.positions[1], vec![1.0, 0.0]);
        assert_eq!(p.clamped.len(), 2);
        assert_eq!(p.clamped[0].joint, "a");
        assert!((p.clamped[0].max_excess - 0.5).abs() < 1e-12);
        assert_eq!(p.clamped[1].clamped_to, -1.0);
        let refused = PreparedTrajectory::new(&t, &["a", "b"], &limits(), LimitPolicy::Abort);
        assert!(matches!(
            refused,
            Err(PrepareError::Abort(AbortReason::JointLimit { .. }))
        ));
    }

    #[test]
    fn nan_is_an_abort_and_bad_names_are_invalid() {
        let t = traj(&[[0.0, f64::NAN]]);
        let r = PreparedTrajectory::new(&t, &["a", "b"], &limits(), LimitPolicy::Clamp);
        assert!(matches!(
            r,
            Err(PrepareError::Abort(AbortReason::NonFinite { .. }))
        ));
        let t = traj(&[[0.0, 0.0]]);
        let r = PreparedTrajectory::new(&t, &["a", "c"], &limits(), LimitPolicy::Clamp);
        assert!(matches!(r, Err(PrepareError::Invalid(_))));
    }

    #[test]
    fn sampling_interpolates_and_holds_the_ends() {
        let t = traj(&[[0.0, 0.0], [0.5, -0.5]]);
        let p = PreparedTrajectory::new(&t, &["a", "b"], &limits(), LimitPolicy::Clamp).unwrap();
        let (mut q, mut v, mut r) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        p.sample(0.5, &mut q, &mut v, &mut r);
        assert!((q[0] - 0.25).abs() < 1e-12 && (v[0] - 0.5).abs() < 1e-12);
        p.sample(3.0, &mut q, &mut v, &mut r);
        assert_eq!((q, v), ([0.5, -0.5], [0.0, 0.0]));
    }
}
