//! The start of an arm plan: an episode's `q0` checked against the arm, the straight
//! rest-to-rest move there, and the peak joint speed of a trajectory.

use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_plan::{JointTrajectory, RejectionReason};

/// Refuses a start configuration `q0` that does not fit the arm or lies outside its limits.
pub(super) fn check_start_configuration(
    chain: &orcestra_kinematics::Chain,
    q0: &[f64],
) -> Result<(), Vec<RejectionReason>> {
    let names = chain.joint_names();
    if q0.len() != chain.dof() {
        return Err(vec![RejectionReason::IkFailed {
            index: 0,
            detail: format!(
                "the start configuration has {} joints, the arm {}",
                q0.len(),
                chain.dof()
            ),
        }]);
    }
    for ((name, limits), &value) in names.iter().zip(chain.limits()).zip(q0) {
        if !value.is_finite() || !limits.contains(value) {
            return Err(vec![RejectionReason::JointLimit {
                joint: name.clone(),
                value,
                lower: limits.lower,
                upper: limits.upper,
            }]);
        }
    }
    Ok(())
}

/// The straight rest-to-rest move from the arm's current joints to `q0` (checked by
/// [`check_start_configuration`]).
pub(super) fn move_to_start(
    chain: &orcestra_kinematics::Chain,
    q_current: &[f64],
    q0: &[f64],
    playback_rate: f64,
) -> Result<JointTrajectory, Vec<RejectionReason>> {
    joint_trajectory_to_start(
        chain.joint_names(),
        q_current,
        q0,
        chain.limits(),
        playback_rate,
    )
    .map_err(|e| {
        vec![RejectionReason::IkFailed {
            index: 0,
            detail: format!("the move to the start configuration: {e}"),
        }]
    })
}

/// Largest joint speed of a trajectory, rad/s.
pub(super) fn peak_speed(t: &JointTrajectory) -> f64 {
    t.points
        .iter()
        .flat_map(|p| p.velocities.iter().map(|v| v.abs()))
        .fold(0.0, f64::max)
}
