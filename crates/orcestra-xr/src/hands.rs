//! Hand tracking (`XR_EXT_hand_tracking`), optional: where a hand is tracked and its
//! controller is not, the palm is the aim (the ray runs along the fingers) and a pinch of
//! thumb and index tips is the trigger — so the same interaction works without controllers.

use nalgebra::{Isometry3, Point3};
use openxr as xr;

use crate::frames::isometry_of_pose;

/// Thumb–index tip distance that starts a pinch, and the larger one that ends it, m.
pub const PINCH_M: (f64, f64) = (0.015, 0.03);

/// Joint indices of XR_EXT_hand_tracking's 26-joint hand.
const PALM: usize = 0;
const THUMB_TIP: usize = 5;
const INDEX_TIP: usize = 10;

fn tracked(j: &xr::HandJointLocation) -> bool {
    j.location_flags.contains(
        xr::SpaceLocationFlags::POSITION_VALID | xr::SpaceLocationFlags::ORIENTATION_VALID,
    )
}

/// The aim pose (the palm: −z along the fingers) and whether the hand pinches, given whether
/// it pinched last frame (hysteresis); `None` when the palm or the tips are not tracked.
pub fn hand_aim(
    joints: &[xr::HandJointLocation],
    was_pinching: bool,
) -> Option<(Isometry3<f64>, bool)> {
    let (palm, thumb, index) = (
        joints.get(PALM)?,
        joints.get(THUMB_TIP)?,
        joints.get(INDEX_TIP)?,
    );
    if !(tracked(palm) && tracked(thumb) && tracked(index)) {
        return None;
    }
    let p = |j: &xr::HandJointLocation| {
        Point3::new(
            j.pose.position.x as f64,
            j.pose.position.y as f64,
            j.pose.position.z as f64,
        )
    };
    let gap = (p(thumb) - p(index)).norm();
    let pinching = if was_pinching {
        gap < PINCH_M.1
    } else {
        gap < PINCH_M.0
    };
    Some((isometry_of_pose(&palm.pose), pinching))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(x: f32, y: f32, z: f32) -> xr::HandJointLocation {
        xr::HandJointLocation {
            location_flags: xr::SpaceLocationFlags::POSITION_VALID
                | xr::SpaceLocationFlags::ORIENTATION_VALID,
            pose: xr::Posef {
                orientation: xr::Quaternionf::IDENTITY,
                position: xr::Vector3f { x, y, z },
            },
            radius: 0.01,
        }
    }

    #[test]
    fn a_pinch_selects_with_hysteresis_and_an_untracked_hand_gives_nothing() {
        let mut hand = vec![joint(0.0, 1.2, -0.3); 26];
        hand[THUMB_TIP] = joint(0.0, 1.2, -0.4);
        hand[INDEX_TIP] = joint(0.01, 1.2, -0.4);
        let (aim, pinch) = hand_aim(&hand, false).unwrap();
        assert!(pinch);
        assert!((aim.translation.vector.y - 1.2).abs() < 1e-6);
        // 2 cm apart: still pinching after a pinch, not a new one.
        hand[INDEX_TIP] = joint(0.02, 1.2, -0.4);
        assert!(hand_aim(&hand, true).unwrap().1);
        assert!(!hand_aim(&hand, false).unwrap().1);
        hand[PALM].location_flags = xr::SpaceLocationFlags::EMPTY;
        assert!(hand_aim(&hand, false).is_none());
    }
}
