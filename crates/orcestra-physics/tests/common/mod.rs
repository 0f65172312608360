//! Shared helpers of the physics integration tests: scenes and trajectories, from the
//! workspace's test-support crate.
#![allow(unused_imports)]

pub use orcestra_test_support::{
    default_scene, joint_move, joint_tour, pose, single_robot_scene, table,
};
