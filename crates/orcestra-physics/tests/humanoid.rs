//! The G1 humanoid (fixed pelvis, posture drives): it holds its standing posture for 10 s
//! with the centre of mass inside its feet; hand reaches by IK land on their targets and
//! report a balance check; an episode of hand targets replays with one check per reach.

mod common;

use common::*;
use nalgebra::Point3;
use orcestra_physics::*;
use orcestra_plan::{Embodiment, Episode, EpisodeWaypoints, Hand, RobotModel};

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

fn pelvis_point(world: &TwinWorld, x: f64, y: f64, z: f64) -> Point3<f64> {
    world.base_pose("robot").unwrap() * Point3::new(x, y, z)
}

#[test]
fn g1_reaches_with_a_balance_check() {
    let mut world = g1_world(&WorldOptions::default());
    let target = pelvis_point(&world, 0.30, -0.18, 0.10);
    let report = world
        .reach(
            "robot",
            Hand::Right,
            target,
            0.5,
            &ExecutionOptions::default(),
        )
        .unwrap();
    println!(
        "{}",
        serde_json::to_string(&report.execution.tracking).unwrap()
    );
    println!(
        "hand error {} m, balance margin {} m",
        report.hand_error_m, report.balance.margin_m
    );
    assert!(
        report.execution.outcome.is_completed(),
        "{:?}",
        report.execution.outcome
    );
    assert!(
        report.hand_error_m < 0.01,
        "hand {} m off",
        report.hand_error_m
    );
    assert!(report.balance.balanced);
    // Out of reach: reported, not a panic, nothing moves.
    let far = pelvis_point(&world, 2.0, 0.0, 0.0);
    let report = world
        .reach("robot", Hand::Left, far, 0.5, &ExecutionOptions::default())
        .unwrap();
    assert!(matches!(
        report.execution.outcome,
        Outcome::Aborted {
            reason: AbortReason::Unreachable { .. }
        }
    ));
    assert_eq!(report.execution.steps, 0);
    // Not a humanoid.
    let scene = single_robot_scene(RobotModel::Kr600Fortec, pose(0.0, 0.0, 0.0, 0.0), vec![]);
    let mut kr = TwinWorld::from_scene(&scene).unwrap();
    assert!(matches!(
        kr.reach("robot", Hand::Left, far, 0.5, &ExecutionOptions::default()),
        Err(PhysicsError::WrongEmbodiment { .. })
    ));
}

#[test]
fn g1_episode_replays_with_a_balance_check_per_reach() {
    let mut world = g1_world(&WorldOptions::default());
    let episode = Episode {
        schema_version: Episode::SCHEMA_VERSION,
        name: "wave".into(),
        robot_id: "robot".into(),
        model: RobotModel::G1,
        embodiment: Embodiment::Humanoid,
        world_from_base_at_record: pose(0.0, 0.0, 0.793, 0.0),
        q0: vec![0.0; 29],
        waypoints: EpisodeWaypoints::Hand {
            hand: Hand::Left,
            targets: vec![[0.30, 0.18, 0.10], [0.25, 0.25, 0.25], [0.30, 0.20, 0.15]],
        },
        playback_rate: 0.5,
        created: "2025-01-01T00:00:00Z".into(),
    };
    let report = replay_episode(&mut world, &episode, "robot", &ReplayOptions::default()).unwrap();
    println!("{}", serde_json::to_string(&report.hand_errors_m).unwrap());
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert_eq!(report.balance.len(), 3);
    assert!(report.balance.iter().all(|b| b.balanced));
    assert!(report.hand_errors_m.iter().all(|&e| e < 0.01));
}
