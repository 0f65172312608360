//! What the controllers would refuse, checked before anything is written: positions
//! outside the limits, speeds above ρ·v_max, a motion that does not end at rest.

use orcestra_plan::JointTrajectory;
use orcestra_robot_model::JointLimits;

use crate::ExportError;

/// Relative slack on the speed limit: the pre-solve times the path to ρ·v_max exactly, and
/// finite differences of its samples may round above it by this much.
pub const SPEED_TOLERANCE: f64 = 1e-6;
/// Slack on the position limits, rad.
pub const POSITION_TOLERANCE_RAD: f64 = 1e-9;
/// A final speed below this is at rest, rad/s.
pub const REST_SPEED_RAD_S: f64 = 1e-9;

/// Refuses the first sample of `trajectory` outside `limits` or faster than
/// `playback_rate`·v_max, and a motion that does not end at rest.
pub fn check_motion(
    trajectory: &JointTrajectory,
    limits: &[JointLimits],
    playback_rate: f64,
) -> Result<(), ExportError> {
    for (sample, p) in trajectory.points.iter().enumerate() {
        let finite = p.time_from_start.is_finite()
            && p.positions
                .iter()
                .chain(&p.velocities)
                .all(|v| v.is_finite());
        if !finite || p.positions.len() != limits.len() || p.velocities.len() != limits.len() {
            return Err(ExportError::NonFinite { sample });
        }
        for (j, (limit, &q)) in limits.iter().zip(&p.positions).enumerate() {
            let joint = || trajectory.joint_names.get(j).cloned().unwrap_or_default();
            if q < limit.lower - POSITION_TOLERANCE_RAD || q > limit.upper + POSITION_TOLERANCE_RAD
            {
                return Err(ExportError::JointLimit {
                    sample,
                    time_s: p.time_from_start,
                    joint: joint(),
                    value: q,
                    lower: limit.lower,
                    upper: limit.upper,
                });
            }
            let speed = p.velocities.get(j).copied().unwrap_or(0.0).abs();
            let cap = playback_rate * limit.velocity;
            if speed > cap * (1.0 + SPEED_TOLERANCE) + 1e-12 {
                return Err(ExportError::SpeedLimit {
                    sample,
                    time_s: p.time_from_start,
                    joint: joint(),
                    speed,
                    limit: cap,
                });
            }
        }
        if sample > 0 {
            check_interval(trajectory, sample, limits, playback_rate)?;
        }
    }
    if let Some(last) = trajectory.points.last() {
        for (j, v) in last.velocities.iter().enumerate() {
            if v.abs() > REST_SPEED_RAD_S {
                return Err(ExportError::NotAtRest {
                    joint: trajectory.joint_names.get(j).cloned().unwrap_or_default(),
                    speed: v.abs(),
                });
            }
        }
    }
    Ok(())
}

/// Refuses an interval into `sample` that its samples' positions cross faster than
/// ρ·v_max (the speed fields could say otherwise), or one that runs back in time.
fn check_interval(
    trajectory: &JointTrajectory,
    sample: usize,
    limits: &[JointLimits],
    playback_rate: f64,
) -> Result<(), ExportError> {
    let (a, b) = (&trajectory.points[sample - 1], &trajectory.points[sample]);
    let dt = b.time_from_start - a.time_from_start;
    if dt < 0.0 {
        return Err(ExportError::NonFinite { sample });
    }
    for (j, limit) in limits.iter().enumerate() {
        let step = (b.positions[j] - a.positions[j]).abs();
        let cap = playback_rate * limit.velocity;
        // The mean speed over an interval never exceeds the largest speed within it.
        if step > cap * dt * (1.0 + 1e-3) + 1e-9 {
            return Err(ExportError::SpeedLimit {
                sample,
                time_s: b.time_from_start,
                joint: trajectory.joint_names.get(j).cloned().unwrap_or_default(),
                speed: if dt > 0.0 { step / dt } else { f64::INFINITY },
                limit: cap,
            });
        }
    }
    Ok(())
}

/// Refuses a controller setpoint stream (`setpoints`, one every `period_s`) whose step of a
/// joint exceeds what `playback_rate`·v_max allows in one period (the UR driver's check).
pub fn check_steps(
    joint_names: &[String],
    setpoints: &[Vec<f64>],
    limits: &[JointLimits],
    playback_rate: f64,
    period_s: f64,
) -> Result<(), ExportError> {
    for (k, pair) in setpoints.windows(2).enumerate() {
        for (j, limit) in limits.iter().enumerate() {
            let step = (pair[1][j] - pair[0][j]).abs();
            let cap = playback_rate * limit.velocity;
            if step > cap * period_s * (1.0 + 1e-3) + 1e-12 {
                return Err(ExportError::SpeedLimit {
                    sample: k + 1,
                    time_s: (k + 1) as f64 * period_s,
                    joint: joint_names.get(j).cloned().unwrap_or_default(),
                    speed: step / period_s,
                    limit: cap,
                });
            }
        }
    }
    Ok(())
}

/// Refuses a setpoint (one every `period_s`) outside the position limits (an interpolated stream between samples
/// that are inside them can still overshoot).
pub fn check_positions(
    joint_names: &[String],
    setpoints: &[Vec<f64>],
    limits: &[JointLimits],
    period_s: f64,
) -> Result<(), ExportError> {
    for (k, q) in setpoints.iter().enumerate() {
        for (j, (limit, &value)) in limits.iter().zip(q).enumerate() {
            if !value.is_finite()
                || value < limit.lower - POSITION_TOLERANCE_RAD
                || value > limit.upper + POSITION_TOLERANCE_RAD
            {
                return Err(ExportError::JointLimit {
                    sample: k,
                    time_s: k as f64 * period_s,
                    joint: joint_names.get(j).cloned().unwrap_or_default(),
                    value,
                    lower: limit.lower,
                    upper: limit.upper,
                });
            }
        }
    }
    Ok(())
}
