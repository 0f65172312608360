//! The Unitree G1's arms as IK chains, and where their joints sit in the 29-DoF joint vector.
//!
//! Each arm is the chain `torso_link -> {left,right}_palm`: 7 revolute joints (shoulder
//! pitch, roll, yaw, elbow, wrist roll, pitch, yaw); the palm point is orcestra's own fixed
//! link 8 cm into the rubber hand (which is mounted 0.0415 m beyond the wrist yaw joint), so
//! a reach target is where the palm goes, not the hand's mounting flange. `torso_link` sits above the three waist joints, so hand
//! targets are expressed in the torso frame: a target in the pelvis or world frame must be
//! mapped through `pelvis_from_torso` (e.g. `RobotDescription::link_pose(q, "torso_link")`)
//! first. The solver is numeric (damped least squares with restarts); no closed form.

use orcestra_plan::{Hand, RobotModel};
use orcestra_robot_model::{RobotDescription, builtin_description};

use crate::chain::Chain;
use crate::error::KinematicsError;
use crate::ik::ArmKinematics;

/// Base link of both arm chains (the catalogue's G1 torso link).
pub const G1_ARM_BASE_LINK: &str = orcestra_robot_model::catalogue::G1_TORSO_LINK;

/// Joints of the left arm, shoulder first.
pub const G1_LEFT_ARM_JOINTS: [&str; 7] = [
    "left_shoulder_pitch_joint",
    "left_shoulder_roll_joint",
    "left_shoulder_yaw_joint",
    "left_elbow_joint",
    "left_wrist_roll_joint",
    "left_wrist_pitch_joint",
    "left_wrist_yaw_joint",
];

/// Joints of the right arm, shoulder first.
pub const G1_RIGHT_ARM_JOINTS: [&str; 7] = [
    "right_shoulder_pitch_joint",
    "right_shoulder_roll_joint",
    "right_shoulder_yaw_joint",
    "right_elbow_joint",
    "right_wrist_roll_joint",
    "right_wrist_pitch_joint",
    "right_wrist_yaw_joint",
];

/// Indices of the left arm's joints in the G1's 29-DoF joint vector (URDF order: left leg
/// 0–5, right leg 6–11, waist yaw/roll/pitch 12–14, left arm 15–21, right arm 22–28).
pub const G1_LEFT_ARM_INDICES: [usize; 7] = [15, 16, 17, 18, 19, 20, 21];

/// Indices of the right arm's joints in the G1's 29-DoF joint vector.
pub const G1_RIGHT_ARM_INDICES: [usize; 7] = [22, 23, 24, 25, 26, 27, 28];

/// The hand's end-effector link (the chain's tip).
pub fn g1_hand_link(hand: Hand) -> &'static str {
    let [left, right] = orcestra_robot_model::catalogue::G1_PALM_LINKS;
    match hand {
        Hand::Left => left,
        Hand::Right => right,
    }
}

/// The arm's joint names, shoulder first (the order of the arm chain's joint vector).
pub fn g1_arm_joint_names(hand: Hand) -> [&'static str; 7] {
    match hand {
        Hand::Left => G1_LEFT_ARM_JOINTS,
        Hand::Right => G1_RIGHT_ARM_JOINTS,
    }
}

/// Indices of the arm's joints in the G1's 29-DoF vector (the constants above).
pub fn g1_arm_indices(hand: Hand) -> [usize; 7] {
    match hand {
        Hand::Left => G1_LEFT_ARM_INDICES,
        Hand::Right => G1_RIGHT_ARM_INDICES,
    }
}

/// Indices of the arm's joints in `desc`'s movable-joint vector, looked up by name (for a
/// G1 description whose joint order may differ from the built-in one).
pub fn g1_arm_joint_indices(
    desc: &RobotDescription,
    hand: Hand,
) -> Result<[usize; 7], KinematicsError> {
    let mut out = [0; 7];
    for (slot, name) in out.iter_mut().zip(g1_arm_joint_names(hand)) {
        let joint = desc.joint_id(name)?;
        *slot = desc.joints[joint]
            .dof_index
            .ok_or_else(|| KinematicsError::MissingLink(name.to_owned()))?;
    }
    Ok(out)
}

/// The arm chain of `hand` from the built-in G1 description.
pub fn g1_arm(hand: Hand) -> Result<ArmKinematics, KinematicsError> {
    let desc = builtin_description(&RobotModel::G1)
        .ok_or_else(|| KinematicsError::NotBuiltin("g1".to_owned()))??;
    g1_arm_from_description(&desc, hand)
}

/// The arm chain of `hand` from a G1 description (e.g. the vendor URDF).
pub fn g1_arm_from_description(
    desc: &RobotDescription,
    hand: Hand,
) -> Result<ArmKinematics, KinematicsError> {
    let chain = Chain::from_description(desc, G1_ARM_BASE_LINK, g1_hand_link(hand))?;
    Ok(ArmKinematics::from_chain(chain))
}

/// Copies the arm's 7 joint values out of a 29-DoF joint vector; `None` when it is too short.
pub fn arm_from_full(hand: Hand, full: &[f64]) -> Option<[f64; 7]> {
    let idx = g1_arm_indices(hand);
    let mut out = [0.0; 7];
    for (o, &i) in out.iter_mut().zip(&idx) {
        *o = *full.get(i)?;
    }
    Some(out)
}

/// Writes the arm's 7 joint values into a 29-DoF joint vector; `false` (and nothing written)
/// when `full` is too short or `arm` is not 7 long.
pub fn write_arm_to_full(hand: Hand, arm: &[f64], full: &mut [f64]) -> bool {
    let idx = g1_arm_indices(hand);
    if arm.len() != 7 || idx.iter().any(|&i| i >= full.len()) {
        return false;
    }
    for (&i, &v) in idx.iter().zip(arm) {
        full[i] = v;
    }
    true
}
