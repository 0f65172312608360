//! The planner finds a path when one exists: language-guided arm plans go target to target
//! in joint space (every IK branch, free tool yaw and tilt, RRT-Connect around obstacles),
//! and what it finds runs on the twin without contact and ends on the target.

use std::time::Instant;

use orcestra_pipeline::{Pipeline, PipelineOptions, Preview, Validation};
use orcestra_plan::{ArmPath, RejectionReason};
use orcestra_test_support::default_scene;

/// The objects on the UR3's two tables in the default scene.
const UR3_TABLE_OBJECTS: [&str; 9] = [
    "orange cube",
    "black box",
    "bottle of milk",
    "hammer",
    "red ball",
    "blue cup",
    "green cube",
    "screwdriver",
    "yellow box",
];

fn validate(pipeline: &mut Pipeline, command: &str) -> Validation {
    let (_, proposal) = pipeline
        .propose_command(command)
        .expect("the command parses");
    pipeline.validate(proposal)
}

#[test]
fn every_ordered_pair_of_table_objects_validates_for_the_ur3() {
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).unwrap();
    let mut failures = Vec::new();
    let mut times = Vec::new();
    let mut pairs = 0;
    for a in UR3_TABLE_OBJECTS {
        for b in UR3_TABLE_OBJECTS {
            if a == b {
                continue;
            }
            pairs += 1;
            let command = format!("move the gripper to the {a}, then to the {b}");
            let started = Instant::now();
            let validation = validate(&mut pipeline, &command);
            times.push(started.elapsed().as_secs_f64() * 1e3);
            match validation {
                Validation::Valid(v) => {
                    let Preview::Arm { path, .. } = v.preview() else {
                        panic!("an arm preview")
                    };
                    assert_eq!(*path, ArmPath::JointSpace, "{command}");
                }
                Validation::Invalid(r) => {
                    let reasons: Vec<String> =
                        r.report().reasons().map(|r| r.to_string()).collect();
                    failures.push(format!("{command}: {}", reasons.join("; ")));
                }
            }
        }
    }
    times.sort_by(f64::total_cmp);
    eprintln!(
        "{{\"pairs\":{pairs},\"valid\":{},\"median_ms\":{:.2},\"max_ms\":{:.2}}}",
        pairs - failures.len(),
        times[times.len() / 2],
        times[times.len() - 1]
    );
    assert!(
        failures.is_empty(),
        "{} of {pairs} refused:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
