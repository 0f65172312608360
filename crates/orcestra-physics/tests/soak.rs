//! Soak of the default scene (UR3, KR 600, Scout V2, G1, tables, 14 objects), everything
//! holding still: no NaN, no drift of resting objects or of the braked Scout, arms within
//! 1 mm of where they stood.
//!
//! In CI: 120 simulated seconds with every body kept awake (so the drives and contacts are
//! solved every step, no sleeping to hide creep), then 180 simulated seconds with the default
//! options (still bodies fall asleep, as in normal use). The full hour is opt-in:
//! `ORCESTRA_SOAK_SECONDS=3600 cargo test --release -p orcestra-physics --test soak`
//! runs the awake soak for that long (about 5–10 minutes on one core).

mod common;

use common::*;
use nalgebra::Isometry3;
use orcestra_physics::*;

struct Snapshot {
    objects: Vec<(String, Isometry3<f64>)>,
    tools: Vec<(String, Isometry3<f64>)>,
    scout: Isometry3<f64>,
}

fn snapshot(world: &TwinWorld) -> Snapshot {
    Snapshot {
        objects: world
            .object_labels()
            .iter()
            .map(|l| (l.to_string(), world.object_pose(l).unwrap()))
            .collect(),
        tools: ["ur3", "kr600"]
            .iter()
            .map(|id| (id.to_string(), world.tool_pose(id).unwrap().unwrap()))
            .collect(),
        scout: world.base_pose("scout").unwrap(),
    }
}

fn distance(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}

fn soak(seconds: f64, options: &WorldOptions) {
    let mut world = TwinWorld::from_scene_with(&default_scene(), options).unwrap();
    world.step_for(1.0); // objects settle onto the tables
    let start = snapshot(&world);
    let mut worst_object: (f64, String) = (0.0, String::new());
    let mut worst_tool: f64 = 0.0;
    let mut worst_scout: f64 = 0.0;
    let ids: Vec<String> = world.robot_ids().iter().map(|s| s.to_string()).collect();
    let whole = seconds.floor() as usize;
    for _ in 0..whole {
        world.step_for(1.0);
        for id in &ids {
            let q = world.joint_positions(id).unwrap();
            assert!(
                q.iter().all(|v| v.is_finite()),
                "{id}: non-finite joints {q:?}"
            );
            let base = world.base_pose(id).unwrap();
            assert!(base.translation.vector.iter().all(|v| v.is_finite()));
        }
        let now = snapshot(&world);
        for ((label, a), (_, b)) in start.objects.iter().zip(&now.objects) {
            let d = distance(a, b);
            if d > worst_object.0 {
                worst_object = (d, label.clone());
            }
        }
        for ((_, a), (_, b)) in start.tools.iter().zip(&now.tools) {
            worst_tool = worst_tool.max(distance(a, b));
        }
        worst_scout = worst_scout.max(distance(&start.scout, &now.scout));
    }
    println!(
        "soak {seconds} s (sleep {}): worst object drift {:.2e} m ({}), arm TCP {:.2e} m, scout {:.2e} m, {} steps",
        options.allow_sleep,
        worst_object.0,
        worst_object.1,
        worst_tool,
        worst_scout,
        world.steps()
    );
    assert!(worst_tool < 1e-3, "an arm TCP moved {worst_tool} m");
    assert!(
        worst_object.0 < 2e-3,
        "{} drifted {} m",
        worst_object.1,
        worst_object.0
    );
    // Kept awake, the braked Scout creeps by the solver's residual (a few µm/s with 4 PGS
    // iterations); asleep (the default) it does not move at all.
    let creep_limit = if options.allow_sleep {
        1e-6
    } else {
        2e-5 * seconds
    };
    assert!(
        worst_scout < creep_limit,
        "the braked Scout drifted {worst_scout} m"
    );
    for id in ["ur3", "kr600"] {
        assert!(world.drive_error(id).unwrap().tcp_m < 1e-3);
    }
}

#[test]
fn default_scene_soak_awake() {
    let seconds = std::env::var("ORCESTRA_SOAK_SECONDS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .unwrap_or(120.0);
    soak(
        seconds,
        &WorldOptions {
            allow_sleep: false,
            ..Default::default()
        },
    );
}

#[test]
fn default_scene_soak_three_minutes() {
    soak(180.0, &WorldOptions::default());
}
