//! The checks every JointTrajectory writer makes before it writes a byte.

use orcestra_plan::JointTrajectoryPoint;

use super::RosError;
use super::num::{split_time, total_nanos};

/// Checks `points` against `joint_names` and returns each point's `time_from_start` as
/// `(sec, nanosec)`.
///
/// Refused: a non-finite value (naming the point and joint), positions that are not one per
/// joint, velocities or accelerations that are neither one per joint nor empty (the JTC's
/// rule), a time that is negative or beyond `int32` seconds, and times that do not strictly
/// increase after rounding to nanoseconds.
pub fn check_points(
    joint_names: &[String],
    points: &[JointTrajectoryPoint],
) -> Result<Vec<(i32, u32)>, RosError> {
    for name in joint_names {
        if name.is_empty() || name.chars().any(char::is_control) {
            return Err(RosError::BadName {
                what: "joint name",
                name: name.clone(),
            });
        }
    }
    let mut times = Vec::with_capacity(points.len());
    for (index, point) in points.iter().enumerate() {
        check_array(joint_names, index, "positions", &point.positions, false)?;
        check_array(joint_names, index, "velocities", &point.velocities, true)?;
        check_array(
            joint_names,
            index,
            "accelerations",
            &point.accelerations,
            true,
        )?;
        let time = split_time(point.time_from_start).ok_or(RosError::BadTime {
            point: index,
            seconds: point.time_from_start,
        })?;
        if let Some(&previous) = times.last()
            && total_nanos(time) <= total_nanos(previous)
        {
            return Err(RosError::TimesNotIncreasing {
                point: index,
                seconds: point.time_from_start,
            });
        }
        times.push(time);
    }
    Ok(times)
}

/// One array of one point: length, then finiteness.
fn check_array(
    joint_names: &[String],
    point: usize,
    field: &'static str,
    values: &[f64],
    may_be_empty: bool,
) -> Result<(), RosError> {
    if values.len() != joint_names.len() && !(may_be_empty && values.is_empty()) {
        return Err(RosError::LengthMismatch {
            point,
            field,
            len: values.len(),
            joints: joint_names.len(),
        });
    }
    match values.iter().zip(joint_names).find(|(v, _)| !v.is_finite()) {
        Some((&value, joint)) => Err(RosError::NonFinitePoint {
            point,
            field,
            joint: joint.clone(),
            value,
        }),
        None => Ok(()),
    }
}
