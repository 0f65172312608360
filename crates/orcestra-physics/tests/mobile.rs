//! The Scout V2 on wheel contact: a square route ends within 5 cm of its last point; on a
//! floor with friction 0.01 the same commands leave it far short (the base really moves by
//! tyre friction, nothing sets its pose); a route for an arm is refused.

mod common;

use common::*;
use orcestra_kinematics::mobile::{SkidSteer, base_route};
use orcestra_physics::*;
use orcestra_plan::{BaseRoute, RobotModel};

fn scout_world(floor_friction: f64) -> TwinWorld {
    let scene = single_robot_scene(RobotModel::ScoutV2, pose(0.0, 0.0, 0.0, 0.0), vec![]);
    let options = WorldOptions {
        floor_friction,
        ..Default::default()
    };
    TwinWorld::from_scene_with(&scene, &options).unwrap()
}

/// A 2 m square, counter-clockwise, back to the start.
fn square() -> BaseRoute {
    base_route(
        &[[2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.0, 0.0]],
        &SkidSteer::scout_v2(),
    )
    .unwrap()
}

#[test]
fn scout_drives_a_square_and_ends_within_5_cm() {
    let mut world = scout_world(0.9);
    let report = world.drive_route("scout_base", &square()).err();
    assert!(matches!(report, Some(PhysicsError::UnknownRobot { .. })));
    let report = world.drive_route("robot", &square()).unwrap();
    println!(
        "{}",
        serde_json::to_string(&report.final_base_pose).unwrap()
    );
    println!(
        "goal distance {:?} after {} s",
        report.final_goal_distance_m, report.simulated_s
    );
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert!(report.final_goal_distance_m.unwrap() <= 0.05);
    // It stays on the floor, upright.
    let pose = world.base_pose("robot").unwrap();
    assert!(
        (pose.translation.z - 0.2348).abs() < 0.01,
        "chassis at z = {}",
        pose.translation.z
    );
}

#[test]
fn on_a_slippery_floor_the_same_commands_fall_short() {
    let options = ExecutionOptions {
        timeout_s: Some(30.0),
        ..Default::default()
    };
    let mut grippy = scout_world(0.9);
    let good = grippy
        .drive_route_with("robot", &square(), &options, None)
        .unwrap();
    let mut slippery = scout_world(0.01);
    let bad = slippery
        .drive_route_with("robot", &square(), &options, None)
        .unwrap();
    println!(
        "grip: {:?}, slip: {:?} {:?}",
        good.final_goal_distance_m, bad.final_goal_distance_m, bad.final_base_pose
    );
    assert!(good.outcome.is_completed());
    assert!(matches!(
        bad.outcome,
        Outcome::Aborted {
            reason: AbortReason::Timeout { .. }
        }
    ));
    // In 30 s it did not even reach the first corner (2, 0), which the grippy floor reaches
    // in a few seconds on its way round the whole square.
    let p = bad.final_base_pose;
    assert!(p.x < 1.9 && p.y.abs() < 0.5, "slid to {p:?}");
}

#[test]
fn a_route_for_an_arm_is_refused() {
    let scene = single_robot_scene(RobotModel::Kr600Fortec, pose(0.0, 0.0, 0.0, 0.0), vec![]);
    let mut world = TwinWorld::from_scene(&scene).unwrap();
    assert!(matches!(
        world.drive_route("robot", &square()),
        Err(PhysicsError::WrongEmbodiment { .. })
    ));
    let mut bad = square();
    bad.world_points[1] = [f64::NAN, 0.0];
    let mut scout = scout_world(0.9);
    assert!(matches!(
        scout.drive_route("robot", &bad),
        Err(PhysicsError::InvalidRoute { .. })
    ));
}

/// Same scene, same route: bit-identical final pose (rapier `enhanced-determinism`).
#[test]
fn routes_are_deterministic() {
    let route = base_route(&[[1.0, 0.5], [0.0, 1.0]], &SkidSteer::scout_v2()).unwrap();
    let a = scout_world(0.9).drive_route("robot", &route).unwrap();
    let b = scout_world(0.9).drive_route("robot", &route).unwrap();
    assert!(a.outcome.is_completed());
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}
