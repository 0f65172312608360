//! ROS 2 messages: YAML, CDR and rosbag2 (mcap) writers.
//!
//! Plain data in, deterministic text or bytes out. Every writer checks every value and
//! refuses ([`RosError`]) what cannot be written faithfully; nothing is clamped.
//!
//! * Arms: [`joint_trajectory_yaml`], [`joint_trajectory_cdr`] (trajectory_msgs/msg/JointTrajectory).
//! * Scout: [`navigate_through_poses_yaml`], [`speed_limit_yaml`], [`path_yaml`] (Nav2).
//! * G1: [`arm_sdk_stream`] and [`low_cmd_cdr`] (unitree_hg/msg/LowCmd on `/arm_sdk`).
//! * Bags: [`write_rosbag2`] (metadata.yaml version 9 + one mcap file), with the schema texts
//!   [`JOINT_TRAJECTORY_MSG`] and [`LOW_CMD_MSG`].

#![warn(missing_docs)]

mod bag;
mod bag_metadata;
mod cdr;
mod check;
mod error;
mod msgdefs;
mod nav2;
mod num;
mod unitree;
mod yaml;

pub use bag::write_rosbag2;
pub use cdr::joint_trajectory_cdr;
pub use error::RosError;
pub use msgdefs::{JOINT_TRAJECTORY_MSG, JOINT_TRAJECTORY_TYPE, LOW_CMD_MSG, LOW_CMD_TYPE};
pub use nav2::{
    RosDistro, navigate_through_poses_yaml, navigate_through_poses_yaml_in, path_yaml,
    path_yaml_in, speed_limit_yaml, yaw_quaternion,
};
pub use num::{format_float, split_time};
pub use unitree::{
    ARM_SDK_KD, ARM_SDK_KP, ARM_SDK_MOTORS, ARM_SDK_TOPIC, ARM_SDK_WEIGHT_MOTOR, G1_JOINTS,
    LOW_CMD_MOTORS, LowCmd, MotorCmd, arm_sdk_stream, low_cmd_cdr,
};
pub use yaml::joint_trajectory_yaml;
