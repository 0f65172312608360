//! The whole pipeline on the default scene: the seed's language runs and a taught plan go
//! propose → validate → preview → (edit → validate) → confirm → execute on the physics twin,
//! and the session log records every transition.

use orcestra_physics::TwinWorld;
use orcestra_pipeline::{
    Execution, Pipeline, PipelineOptions, Preview, Stage, Validation, WaypointEdit,
};
use orcestra_plan::*;

fn default_scene() -> Scene {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/default.json"
    );
    io::load(std::path::Path::new(path)).expect("default scene")
}

fn valid(
    pipeline: &mut Pipeline,
    proposal: orcestra_pipeline::Proposal,
) -> orcestra_pipeline::Validated {
    match pipeline.validate(proposal) {
        Validation::Valid(v) => v,
        Validation::Invalid(r) => panic!("rejected: {:#?}", r.report()),
    }
}

#[test]
fn seed_fig3_runs_validate_preview_confirm_and_execute() {
    let scene = default_scene();
    for command in [
        "move the gripper to the bottle of milk, then to the hammer",
        "move the gripper to the orange cube, then to the black box",
    ] {
        let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
        let (response, proposal) = pipeline.propose_command(command).unwrap();
        assert_eq!(response.groundings.len(), 2, "{command}");
        let validated = valid(&mut pipeline, proposal);
        let Preview::Arm {
            joint_trajectory,
            world_tcp_path,
            world_targets,
            ..
        } = validated.preview().clone()
        else {
            panic!("an arm preview")
        };
        assert_eq!(world_targets.len(), 2);
        // The previewed TCP path passes through both targets.
        for target in &world_targets {
            let nearest = world_tcp_path
                .iter()
                .map(|p| {
                    ((p[0] - target[0]).powi(2)
                        + (p[1] - target[1]).powi(2)
                        + (p[2] - target[2]).powi(2))
                    .sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-6,
                "{command}: path misses a target by {nearest} m"
            );
        }
        let confirmed = pipeline.confirm(validated);
        let mut twin = TwinWorld::from_scene(pipeline.scene()).unwrap();
        let execution = pipeline.execute(confirmed, &mut twin).unwrap();
        let Execution::Done(report) = execution else {
            panic!("{command}: aborted: {:?}", execution.report().outcome)
        };
        assert!(report.outcome.is_completed());
        // The twin did what the preview showed: it ends on the last trajectory point.
        let last = joint_trajectory.points.last().unwrap();
        let q = twin.joint_positions(&response.plan.target_robot).unwrap();
        let worst = q
            .iter()
            .zip(&last.positions)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 0.01,
            "{command}: final joints off the preview by {worst} rad"
        );
        assert_eq!(
            pipeline.log().stages_of(0),
            vec![
                Stage::Proposed,
                Stage::Validated,
                Stage::Confirmed,
                Stage::Executing,
                Stage::Done
            ]
        );
    }
}

#[test]
fn edits_void_validation_and_are_validated_again() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline
        .propose_command("move the gripper to the orange cube, then to the black box")
        .unwrap();
    let validated = valid(&mut pipeline, proposal);
    let first = validated.plan().clone();
    // The operator drags the second waypoint 3 cm up.
    let PlanMotion::ArmTcpPath { world_tcp_targets } = &first.motion else {
        panic!()
    };
    let mut p = world_tcp_targets[1].position;
    p[2] += 0.03;
    let edited = pipeline
        .edit(
            validated,
            WaypointEdit::Move {
                index: 1,
                position: p,
            },
        )
        .unwrap();
    assert_eq!(edited.id().revision, 1);
    let revalidated = valid(&mut pipeline, edited);
    let Preview::Arm { world_targets, .. } = revalidated.preview() else {
        panic!()
    };
    assert!((world_targets[1][2] - p[2]).abs() < 1e-12);
    // An edit into the table is caught by the re-validation.
    let bad = pipeline
        .edit(
            revalidated,
            WaypointEdit::Move {
                index: 0,
                position: [0.2, 0.1, 0.6],
            },
        )
        .unwrap();
    assert!(matches!(pipeline.validate(bad), Validation::Invalid(_)));
    assert_eq!(
        pipeline.log().stages_of(0),
        vec![
            Stage::Proposed,
            Stage::Validated,
            Stage::Edited,
            Stage::Validated,
            Stage::Edited,
            Stage::Rejected
        ]
    );
    // Bad edits are refused and hand the proposal back.
    let (_, proposal) = pipeline
        .propose_command("move the gripper to the orange cube")
        .unwrap();
    let validated = valid(&mut pipeline, proposal);
    let err = pipeline
        .edit(validated, WaypointEdit::Remove { index: 9 })
        .unwrap_err();
    assert!(err.error.to_string().contains("waypoint 9"));
}

#[test]
fn taught_plans_for_every_embodiment_validate() {
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let manual = |robot_id: &str, motion| MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: robot_id.into(),
        source: PlanSource::Manual,
        motion,
        contact_allowed: false,
        playback_rate: 0.5,
        arm_path: orcestra_plan::ArmPath::Cartesian,
    };
    let arm = manual(
        "kr600",
        PlanMotion::ArmTcpPath {
            world_tcp_targets: vec![WorldTcpTarget {
                gripper: None,
                position: [4.6, 0.3, 1.4],
                orientation: None,
                note: String::new(),
                joints: None,
            }],
        },
    );
    let p = pipeline.propose(arm);
    assert!(matches!(
        valid(&mut pipeline, p).preview(),
        Preview::Arm { .. }
    ));

    let route = manual(
        "scout",
        PlanMotion::BaseRoute {
            world_route_points: vec![[-2.0, -1.0], [-1.0, -1.0]],
        },
    );
    let p = pipeline.propose(route);
    let v = valid(&mut pipeline, p);
    let Preview::Base { predicted_path, .. } = v.preview() else {
        panic!()
    };
    let end = predicted_path.last().unwrap();
    assert!(((end[0] + 1.0).powi(2) + (end[1] + 1.0).powi(2)).sqrt() <= 0.05);

    let (response, p) = pipeline
        .propose_command("raise the g1's left hand to the bottle")
        .unwrap();
    assert_eq!(response.plan.kind, PlanKind::HumanoidReach);
    let v = valid(&mut pipeline, p);
    let Preview::Humanoid {
        min_balance_margin_m,
        ..
    } = v.preview()
    else {
        panic!()
    };
    assert!(*min_balance_margin_m >= 0.02);
}

#[test]
fn validation_reports_serialise_and_reload() {
    let mut pipeline = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let (_, p) = pipeline
        .propose_command("move the gripper to the orange cube")
        .unwrap();
    let report = pipeline.validate(p).report().clone();
    let text = io::to_json_string(&report).unwrap();
    let back: ValidationReport = io::from_json_str(&text, "<report>").unwrap();
    assert_eq!(back, report);
}

#[test]
fn an_arm_episode_replays_through_its_q0_wherever_the_arm_stands_now() {
    // Record on the UR3 where it stands (home joints), then replay after moving it along
    // the table with its joints elsewhere: the preview goes to q0 first, then the path.
    let scene = default_scene();
    let recorder = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let robot = recorder.scene().robot("ur3").unwrap().clone();
    let world = |p: [f64; 3]| robot.world_from_base * nalgebra::Point3::from(p);
    let targets: Vec<[f64; 3]> = [[0.25, 0.1, 0.25], [0.3, -0.05, 0.2]]
        .iter()
        .map(|p| {
            let w = world(*p);
            [w.x, w.y, w.z]
        })
        .collect();
    let plan = MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: "ur3".into(),
        source: PlanSource::Manual,
        motion: PlanMotion::ArmTcpPath {
            world_tcp_targets: targets
                .iter()
                .map(|&position| WorldTcpTarget {
                    gripper: None,
                    position,
                    orientation: None,
                    note: String::new(),
                    joints: None,
                })
                .collect(),
        },
        contact_allowed: false,
        playback_rate: 0.5,
        arm_path: orcestra_plan::ArmPath::Cartesian,
    };
    let mut recorder = recorder;
    let proposal = recorder.propose(plan);
    let recorded = valid(&mut recorder, proposal);
    let episode = recorder.episode_of("e", &recorded).unwrap();
    let q0 = episode.q0.clone();
    assert_eq!(q0.len(), 6);

    let mut moved = scene.clone();
    let r = moved.robot_mut("ur3").unwrap();
    r.world_from_base = planar_pose(0.05, 0.15, 0.75, 0.4);
    let mut q_now = q0.clone();
    q_now[0] += 0.6;
    q_now[3] -= 0.3;
    r.joint_positions = q_now.clone();
    let mut pipeline = Pipeline::new(moved, PipelineOptions::default()).unwrap();
    let proposal = pipeline.propose_episode(&episode, None).unwrap();
    assert_eq!(proposal.start_joints(), Some(q0.as_slice()));
    let v = valid(&mut pipeline, proposal);
    let Preview::Arm {
        joint_trajectory, ..
    } = v.preview()
    else {
        panic!("an arm preview")
    };
    let first = &joint_trajectory.points[0].positions;
    assert!(
        first.iter().zip(&q_now).all(|(a, b)| (a - b).abs() < 1e-9),
        "starts where the arm is: {first:?}"
    );
    assert!(
        joint_trajectory.points.iter().any(|p| p
            .positions
            .iter()
            .zip(&q0)
            .all(|(a, b)| (a - b).abs() < 1e-9)),
        "passes through the recorded q0"
    );
    // Executed on the twin, it completes.
    let mut twin = pipeline.build_twin().unwrap();
    let confirmed = pipeline.confirm(v);
    let execution = pipeline.execute(confirmed, &mut twin).unwrap();
    assert!(matches!(execution, Execution::Done(_)), "{execution:?}");
}

#[test]
fn a_replay_into_an_obstacle_is_refused_before_the_twin_moves() {
    let scene = default_scene();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../episodes/ur3_pick_and_place.json"
    );
    let episode: Episode = io::load(std::path::Path::new(path)).expect("example episode");
    // A crate put where the first recorded target lands in the world.
    let EpisodeWaypoints::Tcp(w) = &episode.waypoints else {
        panic!("a TCP episode")
    };
    let robot = scene.robot("ur3").unwrap();
    let first = robot.world_from_base * nalgebra::Point3::from(w[0].position);
    let mut blocked = scene.clone();
    let mut obstacle = blocked.objects[0].clone();
    obstacle.label = "test crate".into();
    obstacle.aliases.clear();
    obstacle.shape = ObjectShape::Box {
        half_extents: [0.08, 0.08, 0.08],
    };
    obstacle.world_from_object = nalgebra::Isometry3::translation(first.x, first.y, first.z);
    obstacle.mass = None;
    blocked.objects.push(obstacle);
    let e = orcestra_pipeline::replay_in_scene(blocked, &episode, None, None).unwrap_err();
    let orcestra_pipeline::PipelineError::Rejected(report) = &e else {
        panic!("{e}")
    };
    assert!(!report.valid);
    assert!(e.to_string().contains("test crate"), "{e}");
    // Where nothing is in the way it replays.
    let done = orcestra_pipeline::replay_in_scene(scene, &episode, None, None).unwrap();
    assert!(done.outcome.is_completed(), "{:?}", done.outcome);
}
