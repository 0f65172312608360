//! Helpers shared by orcestra's tests, in one place: the default scene, poses and
//! single-robot scenes, joint moves timed by the kinematics crate, the vendor robot
//! descriptions, pixel comparisons and temporary folders.
//!
//! Only ever a dev-dependency (the layering check in `cargo xtask layers` enforces it); it
//! finds the workspace at run time, so no build-time path is compiled in.

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_kinematics::presolve::joint_trajectory_to_start;
use orcestra_plan::{JointTrajectory, PlacedRobot, RobotModel, Scene, SupportSurface};
use orcestra_robot_model::builtin_description;

/// The workspace root: the nearest folder at or above the working directory (cargo runs a
/// test in its package's folder) that holds `Cargo.lock` — found at run time, so no
/// build-time path is compiled in.
pub fn workspace() -> PathBuf {
    let start = std::env::current_dir().expect("a working directory");
    start
        .ancestors()
        .find(|dir| dir.join("Cargo.lock").is_file() && dir.join("assets").is_dir())
        .unwrap_or_else(|| panic!("no workspace root at or above {}", start.display()))
        .to_path_buf()
}

/// The default scene (all four robots, three tables, 14 objects), loaded strictly from
/// `assets/scenes/default.json`.
pub fn default_scene() -> Scene {
    let path = workspace().join("assets/scenes/default.json");
    orcestra_plan::io::load(&path).unwrap_or_else(|e| panic!("default scene: {e}"))
}

/// A pose from x, y, z (m) and yaw about +z (rad).
pub fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// An empty 20 m × 20 m floor with one robot `robot` placed at `world_from_base`.
pub fn single_robot_scene(
    model: RobotModel,
    world_from_base: Isometry3<f64>,
    q: Vec<f64>,
) -> Scene {
    let mut scene = Scene::empty("test", [10.0, 10.0]);
    scene.robots.push(PlacedRobot {
        holding: None,
        tool: None,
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
    let desc = builtin_description(model)
        .expect("a built-in model")
        .expect("its URDF loads");
    let names: Vec<String> = desc
        .movable_joint_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    joint_trajectory_to_start(&names, from, to, &desc.movable_joint_limits(), rate)
        .expect("the move can be timed")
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
    out.expect("at least two configurations")
}

/// The vendor robot descriptions (`../shared/robots`): `ORCESTRA_VENDOR_ROBOTS` (set by
/// `cargo xtask test`), else the folder beside the checkout. Fails — never skips — when it
/// cannot be found; under CI the variable must be set.
pub fn vendor_robots_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("ORCESTRA_VENDOR_ROBOTS") {
        let dir = PathBuf::from(dir);
        assert!(
            dir.is_dir(),
            "ORCESTRA_VENDOR_ROBOTS={} is not a folder",
            dir.display()
        );
        return dir;
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "ORCESTRA_VENDOR_ROBOTS must be set under CI (cargo xtask test sets it)"
    );
    let fallback = workspace().join("../shared/robots");
    assert!(
        fallback.is_dir(),
        "set ORCESTRA_VENDOR_ROBOTS to the vendor robot descriptions (../shared/robots)"
    );
    fallback
}

/// Whether an sRGB pixel looks like `expected` (sRGB 0..1) lit somewhere between 45 % and
/// 125 % brightness: the best brightness factor leaves every channel within `tol` of it.
pub fn looks_like(pixel: [u8; 4], expected: [f32; 3], tol: f32) -> bool {
    let p = [pixel[0], pixel[1], pixel[2]].map(|v| f32::from(v) / 255.0);
    let dot: f32 = p.iter().zip(&expected).map(|(a, b)| a * b).sum();
    let norm: f32 = expected.iter().map(|v| v * v).sum();
    let k = if norm > 1e-6 {
        (dot / norm).clamp(0.45, 1.25)
    } else {
        1.0
    };
    p.iter()
        .zip(&expected)
        .all(|(a, b)| (a - k * b).abs() <= tol)
}

/// Largest channel difference of two pixels.
pub fn channel_diff(a: [u8; 4], b: [u8; 4]) -> u8 {
    (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// A fresh folder for one test, unique per process and name.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orcestra-test-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_build_what_they_say() {
        let scene = default_scene();
        assert_eq!(scene.robots.len(), 4);
        let p = pose(1.0, 2.0, 3.0, std::f64::consts::FRAC_PI_2);
        assert!(
            (p * nalgebra::Point3::new(1.0, 0.0, 0.0) - nalgebra::Point3::new(1.0, 3.0, 3.0))
                .norm()
                < 1e-12
        );
        let t = joint_move(&RobotModel::Ur3, &[0.0; 6], &[0.5; 6], 0.5);
        assert!(t.duration() > 0.0);
        assert!(looks_like([255, 0, 0, 255], [1.0, 0.0, 0.0], 0.05));
        assert!(!looks_like([0, 255, 0, 255], [1.0, 0.0, 0.0], 0.05));
        assert_eq!(channel_diff([10, 20, 30, 0], [12, 15, 30, 0]), 5);
    }
}
