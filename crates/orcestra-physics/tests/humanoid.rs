//! The G1 humanoid (fixed pelvis, posture drives): it holds its standing posture for 10 s
//! with the centre of mass inside its feet; a full-body joint trajectory (what the pipeline
//! pre-solves for a reach) lands the hand where FK says, with a balance check. Reaches are
//! planned and episodes replayed by the pipeline (its tests), not by the twin.

mod common;

use common::*;
use orcestra_physics::*;
use orcestra_plan::RobotModel;

fn g1_world(options: &WorldOptions) -> TwinWorld {
    let scene = single_robot_scene(RobotModel::G1, pose(0.5, -0.3, 0.793, 0.4), vec![]);
    TwinWorld::from_scene_with(&scene, options).unwrap()
}

#[test]
fn g1_stays_upright_for_10_s() {
    // Awake all the time: the drives, not sleeping, hold the posture.
    let mut world = g1_world(&WorldOptions {
        allow_sleep: false,
        ..Default::default()
    });
    let pelvis0 = world.base_pose("robot").unwrap();
    let mut worst: f64 = 0.0;
    let mut observer = |w: &TwinWorld| {
        worst = worst.max(w.drive_error("robot").unwrap().joint_max_rad);
    };
    world.step_for_observed(10.0, &mut observer);
    let pelvis = world.base_pose("robot").unwrap();
    assert!((pelvis.translation.vector - pelvis0.translation.vector).norm() < 1e-9);
    assert!(pelvis.rotation.angle_to(&pelvis0.rotation) < 1e-9);
    assert!(worst < 0.01, "posture joint error up to {worst} rad");
    let balance = world.balance("robot", 0.02).unwrap();
    println!("{}", serde_json::to_string(&balance).unwrap());
    assert!(balance.balanced, "{balance:?}");
    assert!(balance.support_polygon.len() >= 4);
}

/// The right arm's joints moved forward and bent from `q_now`, every other joint held.
fn right_arm_forward(q_now: &[f64]) -> Vec<f64> {
    let desc = orcestra_robot_model::catalogue::builtin_description(&RobotModel::G1)
        .unwrap()
        .unwrap();
    let names = desc.movable_joint_names();
    let mut q = q_now.to_vec();
    for (joint, value) in [
        ("right_shoulder_pitch_joint", -0.7),
        ("right_shoulder_roll_joint", -0.2),
        ("right_elbow_joint", 0.6),
    ] {
        let i = names.iter().position(|n| *n == joint).unwrap();
        q[i] += value;
    }
    q
}

#[test]
fn g1_arm_trajectory_lands_where_fk_says_with_balance() {
    // The twin runs a full-body joint trajectory (what the pipeline pre-solves for a
    // reach) on its drives: the simulated hand ends where FK of the goal puts it, and the
    // centre of mass stays inside the feet.
    let mut world = g1_world(&WorldOptions::default());
    let q_now = world.joint_positions("robot").unwrap();
    let goal = right_arm_forward(&q_now);
    let trajectory = joint_move(&RobotModel::G1, &q_now, &goal, 0.5);
    let report = world
        .execute_joint_trajectory("robot", &trajectory)
        .unwrap();
    println!("{}", serde_json::to_string(&report.tracking).unwrap());
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    let desc = orcestra_robot_model::catalogue::builtin_description(&RobotModel::G1)
        .unwrap()
        .unwrap();
    let hand = desc.link_id("right_palm").unwrap();
    let base_from_hand = desc.link_poses(&goal).unwrap()[hand];
    let planned = world.base_pose("robot").unwrap() * base_from_hand;
    let simulated = world
        .link_world_poses("robot")
        .unwrap()
        .into_iter()
        .find(|(name, _)| *name == desc.links[hand].name)
        .unwrap()
        .1;
    let error = (planned.translation.vector - simulated.translation.vector).norm();
    println!("hand error {error} m");
    assert!(error < 0.01, "hand {error} m off FK of the goal");
    let balance = world.balance("robot", DEFAULT_BALANCE_MARGIN_M).unwrap();
    assert!(balance.balanced, "{balance:?}");
}
