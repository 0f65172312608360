//! Pre-solve failures of taught paths as reasons the operator can act on.

use nalgebra::Point3;
use orcestra_kinematics::ik::ArmKinematics;
use orcestra_kinematics::presolve::PresolveError;
use orcestra_kinematics::reach::reach_check;
use orcestra_plan::{RejectionReason, WorldTcpTarget};

/// A pre-solve failure as a reason. An unreachable waypoint says how far outside the
/// workspace its position is (position-only IK, in mm on screen); a waypoint whose position
/// is reachable but not with the orientation the path holds is an IK failure saying so — never
/// "outside by 0 mm".
pub(super) fn arm_presolve_reason(
    arm: &ArmKinematics,
    e: &PresolveError,
    base_from_world: &nalgebra::Isometry3<f64>,
    world_targets: &[WorldTcpTarget],
) -> RejectionReason {
    let chain = arm.chain();
    if let PresolveError::Unreachable { waypoint, .. }
    | PresolveError::WaypointUnsolvable { waypoint, .. } = e
        && let Some(target) = world_targets.get(*waypoint)
    {
        let base = base_from_world * Point3::from(target.position);
        let reach = reach_check(arm, &base);
        if !reach.reachable {
            return RejectionReason::Unreachable {
                index: *waypoint,
                distance: reach.distance_outside,
            };
        }
        return RejectionReason::IkFailed {
            index: *waypoint,
            detail: format!(
                "its position is within reach, but not with the tool orientation the path holds ({e})"
            ),
        };
    }
    presolve_reason(e, chain.joint_names(), chain.limits())
}

/// Maps a pre-solve failure to the validation report's reasons.
pub(super) fn presolve_reason(
    e: &PresolveError,
    joint_names: &[String],
    limits: &[orcestra_robot_model::JointLimits],
) -> RejectionReason {
    let name = |j: usize| {
        joint_names
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("joint {j}"))
    };
    match e {
        PresolveError::Unreachable { waypoint, distance } => RejectionReason::Unreachable {
            index: *waypoint,
            distance: *distance,
        },
        PresolveError::WaypointUnsolvable { waypoint, source } => RejectionReason::IkFailed {
            index: *waypoint,
            detail: source.to_string(),
        },
        PresolveError::IkFailed {
            waypoint_index,
            sample,
            source,
        } => RejectionReason::IkFailed {
            index: *waypoint_index,
            detail: format!("at path sample {sample}: {source}"),
        },
        PresolveError::Discontinuity {
            sample,
            joint,
            jump,
            ..
        } => RejectionReason::Discontinuity {
            sample: *sample,
            joint: name(*joint),
            jump: *jump,
        },
        PresolveError::JointLimit { joint, value, .. } => {
            let l = limits.get(*joint);
            RejectionReason::JointLimit {
                joint: name(*joint),
                value: *value,
                lower: l.map_or(0.0, |l| l.lower),
                upper: l.map_or(0.0, |l| l.upper),
            }
        }
        PresolveError::NonFinite { waypoint } => RejectionReason::NonFinite { index: *waypoint },
        PresolveError::EmptyPath => RejectionReason::EmptyPlan,
        other => RejectionReason::IkFailed {
            index: 0,
            detail: other.to_string(),
        },
    }
}
