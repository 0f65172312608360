//! The planner finds a path when one exists: language-guided arm plans go target to target
//! in joint space (every IK branch, free tool yaw and tilt, RRT-Connect around obstacles),
//! taught Cartesian paths fall back to a labelled joint-space path, episodes record what
//! was chosen, bad input gets typed reasons — and what the planner finds runs on the twin
//! without contact and ends on the target.

use std::time::Instant;

use nalgebra::Point3;
use orcestra_pipeline::{Execution, Pipeline, PipelineOptions, Preview, Validation};
use orcestra_plan::{
    ArmPath, LabelledObject, MetricPlan, ObjectShape, PlanMotion, RejectionReason, Scene,
};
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

fn plan(robot: &str, targets: &[[f64; 3]], arm_path: ArmPath) -> MetricPlan {
    MetricPlan::arm_through(robot, targets, arm_path)
}

fn reasons(v: &Validation) -> Vec<RejectionReason> {
    match v {
        Validation::Valid(_) => Vec::new(),
        Validation::Invalid(r) => r.report().reasons().cloned().collect(),
    }
}

#[test]
fn every_ordered_pair_of_table_objects_validates_for_the_ur3() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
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
                    let Preview::Arm {
                        path,
                        target_joints,
                        world_target_orientations,
                        ..
                    } = v.preview()
                    else {
                        panic!("an arm preview")
                    };
                    assert_eq!(*path, ArmPath::JointSpace, "{command}");
                    assert_eq!(target_joints.len(), v.plan().waypoint_count());
                    assert_eq!(world_target_orientations.len(), target_joints.len());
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

/// Runs a validated plan on a fresh twin: it completes, no object moves by more than 1 mm,
/// and the tool ends within 1 mm of the last target.
fn runs_on_the_twin(scene: &Scene, command_or_plan: Result<&str, MetricPlan>) {
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let validation = match &command_or_plan {
        Ok(command) => validate(&mut pipeline, command),
        Err(plan) => {
            let proposal = pipeline.propose(plan.clone());
            pipeline.validate(proposal)
        }
    };
    let what = format!("{command_or_plan:?}");
    let Validation::Valid(v) = validation else {
        panic!("{what}: refused: {:?}", reasons(&validation));
    };
    let robot_id = v.plan().robot_id.clone();
    let target = match &v.plan().motion {
        PlanMotion::ArmTcpPath { world_tcp_targets } => world_tcp_targets.last().unwrap().position,
        other => panic!("an arm plan, not {other:?}"),
    };
    let mut twin = pipeline.build_twin().unwrap();
    let before: Vec<_> = scene
        .objects
        .iter()
        .map(|o| twin.object_pose(&o.label).unwrap())
        .collect();
    let confirmed = pipeline.confirm(v);
    let execution = pipeline.execute(confirmed, &mut twin).unwrap();
    let Execution::Done(report) = execution else {
        panic!(
            "{what}: the twin stopped it: {:?}",
            execution.report().outcome
        );
    };
    for (o, b) in scene.objects.iter().zip(&before) {
        let after = twin.object_pose(&o.label).unwrap();
        let moved = (after.translation.vector - b.translation.vector).norm();
        assert!(moved < 1e-3, "{what}: `{}` moved {moved:.4} m", o.label);
    }
    let tcp = twin.tool_pose(&robot_id).unwrap().unwrap();
    let error = (tcp.translation.vector - Point3::from(target).coords).norm();
    assert!(
        error < 1e-3,
        "{what}: the tool ended {:.2} mm from the target (tracking {:?})",
        error * 1e3,
        report.tracking.tcp_max_m
    );
}

#[test]
fn planned_paths_run_on_the_twin_without_contact_and_end_on_the_target() {
    let scene = default_scene();
    // Every ordered pair of the UR3's table objects: 72 plans, most of which the straight
    // Cartesian path could not do.
    for a in UR3_TABLE_OBJECTS {
        for b in UR3_TABLE_OBJECTS {
            if a != b {
                let command = format!("move the gripper to the {a}, then to the {b}");
                runs_on_the_twin(&scene, Ok(command.as_str()));
            }
        }
    }
    // The KR 600 in its cell: over the crate, then beside the drum, then back low.
    let kr600 = [[4.2, 0.6, 1.4], [3.3, 1.6, 1.2], [4.0, -0.8, 0.6]];
    runs_on_the_twin(&scene, Err(plan("kr600", &kr600, ArmPath::JointSpace)));
}

#[test]
fn a_taught_path_the_tool_cannot_follow_is_offered_as_a_labelled_joint_space_path() {
    // Taught Cartesian paths between the table objects' tops: the straight TCP path from the
    // arm's branch fails for many; those the fallback saves come back labelled.
    let scene = default_scene();
    let strict = PipelineOptions {
        planning: orcestra_pipeline::feasible::arm_plan::PlanningOptions {
            cartesian_fallback: false,
            ..Default::default()
        },
        ..PipelineOptions::default()
    };
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let mut cartesian_only = Pipeline::new(scene.clone(), strict).unwrap();
    let top = |label: &str| {
        let o = scene.objects.iter().find(|o| o.label == label).unwrap();
        let t = o.world_from_object.translation.vector;
        [t.x, t.y, t.z + 0.12]
    };
    let (mut labelled, mut straight) = (0, 0);
    for a in UR3_TABLE_OBJECTS {
        for b in UR3_TABLE_OBJECTS {
            if a == b {
                continue;
            }
            let targets = [top(a), top(b)];
            let p = cartesian_only.propose(plan("ur3", &targets, ArmPath::Cartesian));
            let strict_valid = matches!(cartesian_only.validate(p), Validation::Valid(_));
            let proposal = pipeline.propose(plan("ur3", &targets, ArmPath::Cartesian));
            let Validation::Valid(v) = pipeline.validate(proposal) else {
                assert!(
                    !strict_valid,
                    "the fallback never loses a valid straight path"
                );
                continue;
            };
            let Preview::Arm {
                path, path_note, ..
            } = v.preview()
            else {
                panic!("an arm preview")
            };
            if strict_valid {
                assert_eq!(
                    *path,
                    ArmPath::Cartesian,
                    "a valid straight path stays straight"
                );
                assert!(path_note.is_none());
                straight += 1;
            } else if *path == ArmPath::JointSpace {
                let note = path_note
                    .as_deref()
                    .expect("a joint-space fallback says why");
                assert!(note.contains("joint-space path"), "{note}");
                labelled += 1;
            }
        }
    }
    assert!(
        straight > 0 && labelled > 0,
        "straight {straight}, labelled {labelled}"
    );
}

#[test]
fn an_episode_records_the_chosen_branch_and_replays_the_same_motion() {
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let Validation::Valid(v) = validate(
        &mut pipeline,
        "move the gripper to the hammer, then to the yellow box",
    ) else {
        panic!("valid")
    };
    let Preview::Arm {
        target_joints: chosen,
        ..
    } = v.preview().clone()
    else {
        panic!("an arm preview")
    };
    let episode = pipeline.episode_of("pair", &v).unwrap();
    assert_eq!(
        episode.schema_version,
        orcestra_plan::Episode::SCHEMA_VERSION
    );
    assert_eq!(episode.arm_path, ArmPath::JointSpace);
    let orcestra_plan::EpisodeWaypoints::Tcp(waypoints) = &episode.waypoints else {
        panic!("TCP waypoints")
    };
    for (w, q) in waypoints.iter().zip(&chosen) {
        assert_eq!(w.joints.as_ref(), Some(q));
        assert!(w.orientation.is_some());
    }
    // Saved and loaded, then replayed where the robot stands: the same configurations.
    let text = serde_json::to_string(&episode).unwrap();
    let loaded: orcestra_plan::Episode =
        orcestra_plan::io::from_json_str(&text, "<episode>").unwrap();
    assert_eq!(loaded, episode);
    let mut replay = Pipeline::new(scene, PipelineOptions::default()).unwrap();
    let proposal = replay.propose_episode(&loaded, None).unwrap();
    let Validation::Valid(r) = replay.validate(proposal) else {
        panic!("the replay validates")
    };
    let Preview::Arm {
        target_joints,
        path,
        ..
    } = r.preview()
    else {
        panic!("an arm preview")
    };
    assert_eq!(*path, ArmPath::JointSpace);
    for (a, b) in target_joints.iter().zip(&chosen) {
        assert!(
            a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9),
            "{a:?} vs {b:?}"
        );
    }
}

#[test]
fn a_version_1_episode_still_loads_as_a_cartesian_path() {
    let path = orcestra_test_support::workspace().join("episodes/ur3_pick_and_place.json");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("\"schema_version\": 1"),
        "the shipped file is version 1"
    );
    let episode: orcestra_plan::Episode =
        orcestra_plan::io::from_json_str(&text, "ur3_pick_and_place.json").unwrap();
    assert_eq!(
        episode.schema_version,
        orcestra_plan::Episode::SCHEMA_VERSION
    );
    assert_eq!(episode.arm_path, ArmPath::Cartesian);
}

#[test]
fn bad_targets_and_starts_get_reasons_a_person_can_act_on() {
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    // A target inside the table, and one 2 m beyond the UR3's reach.
    for (target, expect) in [
        ([0.1, 0.0, 0.7], "inside `table_a`"),
        ([0.1, 2.5, 1.0], "mm outside the workspace"),
    ] {
        let proposal = pipeline.propose(plan("ur3", &[target], ArmPath::JointSpace));
        let v = pipeline.validate(proposal);
        let text: Vec<String> = reasons(&v).iter().map(|r| r.to_string()).collect();
        assert!(
            text.iter().any(|t| t.contains(expect)),
            "{target:?}: {text:?}"
        );
        assert!(
            !text
                .iter()
                .any(|t| t.contains("0.0000 m") || t.contains(" 0 mm"))
        );
    }

    // A target walled in by boxes on every side: every IK branch collides.
    let mut walled = scene.clone();
    let centre = [0.3, -0.2, 0.95];
    for (i, (dx, dy, dz, hx, hy, hz)) in [
        (0.09, 0.0, 0.0, 0.02, 0.11, 0.11),
        (-0.09, 0.0, 0.0, 0.02, 0.11, 0.11),
        (0.0, 0.09, 0.0, 0.11, 0.02, 0.11),
        (0.0, -0.09, 0.0, 0.11, 0.02, 0.11),
        (0.0, 0.0, 0.09, 0.11, 0.11, 0.02),
    ]
    .into_iter()
    .enumerate()
    {
        let mut wall: LabelledObject = scene.objects[0].clone();
        wall.label = format!("wall {i}");
        wall.aliases.clear();
        wall.shape = ObjectShape::Box {
            half_extents: [hx, hy, hz],
        };
        wall.world_from_object =
            nalgebra::Isometry3::translation(centre[0] + dx, centre[1] + dy, centre[2] + dz);
        walled.objects.push(wall);
    }
    let mut pipeline = Pipeline::new(walled, PipelineOptions::default()).unwrap();
    let started = Instant::now();
    let proposal = pipeline.propose(plan("ur3", &[centre], ArmPath::JointSpace));
    let v = pipeline.validate(proposal);
    assert!(
        started.elapsed().as_secs_f64() < 5.0,
        "bounded by the planning budget"
    );
    let r = reasons(&v);
    assert!(
        r.iter().any(|r| matches!(
            r,
            RejectionReason::TargetBlocked { .. }
                | RejectionReason::NoPath { .. }
                | RejectionReason::PlannerTimeout { .. }
        )),
        "{r:?}"
    );
    for reason in &r {
        let text = reason.to_string();
        assert!(!text.contains("``"), "names what blocks: {text}");
    }

    // An arm that already stands inside an object: refused, nothing moves.
    let mut stuck = scene.clone();
    let ur3 = stuck.robot("ur3").unwrap().clone();
    let arm = orcestra_kinematics::ArmKinematics::for_model(&ur3.model).unwrap();
    let tool = ur3.world_from_base * arm.chain().fk(&ur3.joint_positions);
    let mut block: LabelledObject = scene.objects[0].clone();
    block.label = "block around the tool".into();
    block.aliases.clear();
    block.world_from_object = nalgebra::Isometry3::from_parts(tool.translation, Default::default());
    stuck.objects.push(block);
    let mut pipeline = Pipeline::new(stuck, PipelineOptions::default()).unwrap();
    let proposal = pipeline.propose(plan("ur3", &[[0.3, 0.2, 0.95]], ArmPath::JointSpace));
    let r = reasons(&pipeline.validate(proposal));
    assert!(
        r.iter()
            .any(|r| matches!(r, RejectionReason::StartInCollision { with, .. } if with.contains("block"))),
        "{r:?}"
    );
}

#[test]
fn a_planning_budget_outside_its_range_is_refused() {
    for budget in [
        std::time::Duration::ZERO,
        std::time::Duration::from_secs(3600),
    ] {
        let options = PipelineOptions {
            planning: orcestra_pipeline::feasible::arm_plan::PlanningOptions {
                budget,
                ..Default::default()
            },
            ..PipelineOptions::default()
        };
        assert!(
            Pipeline::new(default_scene(), options).is_err(),
            "{budget:?}"
        );
    }
}

#[test]
fn a_far_joint_move_is_planned_around_what_is_in_the_way_and_ends_in_that_configuration() {
    // The UR3 swings to the other side of its base, over the milk and the black box.
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let goal = [2.6, -1.2, 1.6, -1.9, -1.57, 0.4];
    let proposal = pipeline.propose_joint_move("ur3", &goal).unwrap();
    let v = pipeline.validate(proposal);
    let Validation::Valid(v) = v else {
        panic!("refused: {:?}", reasons(&v))
    };
    let Preview::Arm {
        joint_trajectory,
        path,
        ..
    } = v.preview()
    else {
        panic!("an arm preview")
    };
    assert_eq!(*path, ArmPath::JointSpace);
    let end = &joint_trajectory.points.last().unwrap().positions;
    assert!(
        end.iter().zip(&goal).all(|(a, b)| (a - b).abs() < 1e-9),
        "{end:?}"
    );
    let mut twin = pipeline.build_twin().unwrap();
    let confirmed = pipeline.confirm(v);
    let execution = pipeline.execute(confirmed, &mut twin).unwrap();
    assert!(
        execution.report().outcome.is_completed(),
        "{:?}",
        execution.report().outcome
    );
    // A joint vector of the wrong length is a typed error, not a plan.
    assert!(pipeline.propose_joint_move("ur3", &[0.0; 5]).is_err());
}
