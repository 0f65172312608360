//! Unitree G1 upper-body commands: `unitree_hg/msg/LowCmd` on `/arm_sdk`, where Unitree's
//! own locomotion controller keeps balancing and blends the commanded waist and arm motors
//! in with the weight in motor 29's `q`.

use orcestra_plan::JointTrajectory;

use super::RosError;
use super::cdr::CdrWriter;

/// Number of `motor_cmd` entries in a `unitree_hg/msg/LowCmd`.
pub const LOW_CMD_MOTORS: usize = 35;
/// Joints of the G1 29-DoF; motor index = orcestra's URDF joint order.
pub const G1_JOINTS: usize = 29;
/// Motors commanded through arm_sdk: waist (12..=14), left arm (15..=21), right arm (22..=28).
pub const ARM_SDK_MOTORS: std::ops::RangeInclusive<usize> = 12..=28;
/// The motor (`NOT_USED_JOINT`) whose `q` is the arm_sdk blend weight, 0..1.
pub const ARM_SDK_WEIGHT_MOTOR: usize = 29;
/// Position gain of the commanded motors (Unitree's arm_sdk example).
pub const ARM_SDK_KP: f32 = 60.0;
/// Velocity gain of the commanded motors (Unitree's arm_sdk example).
pub const ARM_SDK_KD: f32 = 1.5;
/// The topic Unitree's arm_sdk listens on.
pub const ARM_SDK_TOPIC: &str = "/arm_sdk";
/// Longest stream written (about 5.5 h at 50 Hz): a guard against absurd periods.
const MAX_SAMPLES: usize = 1_000_000;

/// One `unitree_hg/msg/MotorCmd` (its `reserve` is written as 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorCmd {
    /// 0 = stop (ignored), 1 = FOC (commanded).
    pub mode: u8,
    /// Target position, rad (motor 29: the arm_sdk weight).
    pub q: f32,
    /// Target velocity, rad/s.
    pub dq: f32,
    /// Feed-forward torque, N·m.
    pub tau: f32,
    /// Position gain.
    pub kp: f32,
    /// Velocity gain.
    pub kd: f32,
}

/// One `unitree_hg/msg/LowCmd`; `mode_pr`, `mode_machine`, `reserve` and `crc` are written
/// as 0 (arm_sdk needs no CRC).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowCmd {
    /// The 35 motor commands, index = motor (= URDF joint index for 0..29).
    pub motor_cmd: [MotorCmd; LOW_CMD_MOTORS],
}

impl Default for LowCmd {
    /// All motors mode 0 and zero.
    fn default() -> Self {
        Self {
            motor_cmd: [MotorCmd::default(); LOW_CMD_MOTORS],
        }
    }
}

/// A LowCmd as CDR (1004 bytes: header, 2 mode bytes, 35 × MotorCmd, reserve, crc).
pub fn low_cmd_cdr(command: &LowCmd) -> Vec<u8> {
    let mut cdr = CdrWriter::new();
    cdr.u8(0); // mode_pr
    cdr.u8(0); // mode_machine
    for motor in &command.motor_cmd {
        cdr.u8(motor.mode);
        for value in [motor.q, motor.dq, motor.tau, motor.kp, motor.kd] {
            cdr.f32(value);
        }
        cdr.u32(0); // reserve
    }
    for _ in 0..4 {
        cdr.u32(0); // reserve[4]
    }
    cdr.u32(0); // crc
    cdr.finish()
}

/// The arm_sdk stream of a G1 trajectory, one `(log time ns, LowCmd)` per `period_s`
/// (0.02 s = 50 Hz) from 0.
///
/// `joint_trajectory_29` holds all 29 joints in URDF order (= motor index 0..28). The stream
/// holds its first point while the weight (motor 29's `q`) ramps 0→1 over `ramp_s`, then
/// follows the trajectory (linear interpolation), then holds its last point while the weight
/// ramps 1→0. Motors 12..=28 are mode 1 with `q`, `dq` (central difference of the streamed
/// `q`; 0 at both ends), kp [`ARM_SDK_KP`], kd [`ARM_SDK_KD`]; all others are mode 0 and zero
/// (motor 29 carries only the weight).
///
/// Refused: not 29 joints or no points, wrong position counts, non-finite positions or times,
/// times that go back, `period_s` not > 0, `ramp_s` < 0, streams over a million samples, a
/// resampled value that is not a finite float32 (naming the sample and motor).
pub fn arm_sdk_stream(
    joint_trajectory_29: &JointTrajectory,
    period_s: f64,
    ramp_s: f64,
) -> Result<Vec<(u64, LowCmd)>, RosError> {
    check_g1_trajectory(joint_trajectory_29)?;
    if !(period_s.is_finite() && period_s > 0.0) {
        return Err(RosError::BadStreamParameter {
            name: "period_s",
            value: period_s,
        });
    }
    if !(ramp_s.is_finite() && ramp_s >= 0.0) {
        return Err(RosError::BadStreamParameter {
            name: "ramp_s",
            value: ramp_s,
        });
    }
    let (positions, weights) = resample(joint_trajectory_29, period_s, ramp_s)?;
    let mut stream = Vec::with_capacity(positions.len());
    for (sample, weight) in weights.iter().enumerate() {
        let mut command = LowCmd::default();
        command.motor_cmd[ARM_SDK_WEIGHT_MOTOR].q = *weight as f32;
        for motor in ARM_SDK_MOTORS {
            let q = positions[sample][motor];
            let dq = match (sample.checked_sub(1), positions.get(sample + 1)) {
                (Some(before), Some(after)) => {
                    (after[motor] - positions[before][motor]) / (2.0 * period_s)
                }
                _ => 0.0,
            };
            command.motor_cmd[motor] = MotorCmd {
                mode: 1,
                q: to_f32(q, sample, "q", motor)?,
                dq: to_f32(dq, sample, "dq", motor)?,
                tau: 0.0,
                kp: ARM_SDK_KP,
                kd: ARM_SDK_KD,
            };
        }
        let log_time_ns = (sample as f64 * period_s * 1e9).round() as u64;
        stream.push((log_time_ns, command));
    }
    Ok(stream)
}

/// The streamed joint positions and blend weights, one per period: ramp-in hold, motion,
/// ramp-out hold.
fn resample(
    trajectory: &JointTrajectory,
    period_s: f64,
    ramp_s: f64,
) -> Result<(Vec<Vec<f64>>, Vec<f64>), RosError> {
    let points = &trajectory.points;
    let (first, last) = match (points.first(), points.last()) {
        (Some(first), Some(last)) => (first, last),
        _ => return Err(not_g1(trajectory)),
    };
    let start = first.time_from_start;
    let duration = last.time_from_start - start;
    let ramp_steps = whole_steps(ramp_s / period_s);
    let motion_steps = whole_steps(duration / period_s);
    let count = ramp_steps
        .saturating_mul(2)
        .saturating_add(motion_steps)
        .saturating_add(1);
    if count > MAX_SAMPLES {
        return Err(RosError::TooMany {
            what: "arm_sdk samples",
            count,
        });
    }
    let mut positions = Vec::with_capacity(count);
    let mut weights = Vec::with_capacity(count);
    for step in 0..=ramp_steps {
        positions.push(first.positions.clone());
        weights.push(ramp_weight(step, ramp_steps));
    }
    for step in 1..=motion_steps {
        let t = start + (step as f64 * period_s).min(duration);
        positions.push(
            trajectory
                .positions_at(t)
                .ok_or_else(|| not_g1(trajectory))?,
        );
        weights.push(1.0);
    }
    for step in 1..=ramp_steps {
        positions.push(last.positions.clone());
        weights.push(1.0 - ramp_weight(step, ramp_steps));
    }
    Ok((positions, weights))
}

/// Weight `step / steps` of a ramp (1 when there is no ramp).
fn ramp_weight(step: usize, steps: usize) -> f64 {
    if steps == 0 {
        1.0
    } else {
        step as f64 / steps as f64
    }
}

/// The whole number of periods that cover `periods` (a ratio within 1e-9 of an integer is
/// that integer, so 1.0 s / 0.02 s is 50 steps, not 51). Saturates for huge ratios.
fn whole_steps(periods: f64) -> usize {
    let nearest = periods.round();
    let steps = if (periods - nearest).abs() < 1e-9 {
        nearest
    } else {
        periods.ceil()
    };
    steps.max(0.0) as usize
}

/// `value` as a finite float32, or the typed refusal.
fn to_f32(value: f64, sample: usize, field: &'static str, motor: usize) -> Result<f32, RosError> {
    let narrow = value as f32;
    if narrow.is_finite() {
        Ok(narrow)
    } else {
        Err(RosError::NonFiniteSample {
            sample,
            field,
            motor,
            value,
        })
    }
}

/// The input checks: 29 joints, at least one point, 29 finite positions per point, finite
/// times that never go back.
fn check_g1_trajectory(trajectory: &JointTrajectory) -> Result<(), RosError> {
    if trajectory.joint_names.len() != G1_JOINTS || trajectory.points.is_empty() {
        return Err(not_g1(trajectory));
    }
    let mut previous = f64::NEG_INFINITY;
    for (index, point) in trajectory.points.iter().enumerate() {
        if point.positions.len() != G1_JOINTS {
            return Err(RosError::LengthMismatch {
                point: index,
                field: "positions",
                len: point.positions.len(),
                joints: G1_JOINTS,
            });
        }
        let bad = point.positions.iter().zip(&trajectory.joint_names);
        if let Some((value, joint)) = bad.into_iter().find(|(v, _)| !v.is_finite()) {
            return Err(RosError::NonFinitePoint {
                point: index,
                field: "positions",
                joint: joint.clone(),
                value: *value,
            });
        }
        let t = point.time_from_start;
        if !t.is_finite() {
            return Err(RosError::BadTime {
                point: index,
                seconds: t,
            });
        }
        if t < previous {
            return Err(RosError::TimesNotIncreasing {
                point: index,
                seconds: t,
            });
        }
        previous = t;
    }
    Ok(())
}

/// The refusal for a trajectory that is not the G1's 29 joints with points.
fn not_g1(trajectory: &JointTrajectory) -> RosError {
    RosError::NotG1Trajectory {
        joints: trajectory.joint_names.len(),
        points: trajectory.points.len(),
    }
}
