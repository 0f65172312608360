//! Shared helpers of the physics integration tests: scenes and trajectories.
#![allow(dead_code)]

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_plan::{JointTrajectory, PlacedRobot, RobotModel, Scene, SupportSurface};
use orcestra_robot_model::builtin_description;

/// The default scene (all four robots, tables, 14 objects).
pub fn default_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/default.json"
    );
    let text = std::fs::read_to_string(path).expect("default scene");
    serde_json::from_str(&text).expect("default scene parses")
}

/// A pose from x, y, z and yaw.
pub fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// An empty 20 m × 20 m floor with one robot placed at `world_from_base`.
pub fn single_robot_scene(
    model: RobotModel,
    world_from_base: Isometry3<f64>,
    q: Vec<f64>,
) -> Scene {
    let mut scene = Scene::empty("test", [10.0, 10.0]);
    scene.robots.push(PlacedRobot {
        id: "robot".into(),
        model,
        world_from_base,
        joint_positions: q,
    });
    scene
}

/// A table whose top is at `height`, centred at (x, y), 1.2 m × 1.2 m.
pub fn table(id: &str, x: f64, y: f64, height: f64) -> SupportSurface {
    SupportSurface {
        id: id.into(),
        centre: [x, y],
        height,
        half_extents: [0.6, 0.6],
        yaw: 0.0,
        thickness: 0.04,
    }
}

/// A rest-to-rest joint move of a built-in model, timed at `rate` by the kinematics crate.
pub fn joint_move(model: &RobotModel, from: &[f64], to: &[f64], rate: f64) -> JointTrajectory {
    let desc = builtin_description(model).unwrap().unwrap();
    let names: Vec<String> = desc
        .movable_joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    joint_trajectory_to_start(&names, from, to, &desc.movable_joint_limits(), rate).unwrap()
}

/// Several rest-to-rest moves through `via`, one after the other, as one trajectory.
pub fn joint_tour(model: &RobotModel, via: &[Vec<f64>], rate: f64) -> JointTrajectory {
    let mut out: Option<JointTrajectory> = None;
    for w in via.windows(2) {
        let leg = joint_move(model, &w[0], &w[1], rate);
        match &mut out {
            None => out = Some(leg),
            Some(t) => {
                let offset = t.duration();
                t.points.extend(leg.points.into_iter().skip(1).map(|mut p| {
                    p.time_from_start += offset;
                    p
                }));
            }
        }
    }
    out.unwrap()
}
