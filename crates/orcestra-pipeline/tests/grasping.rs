//! Pick-and-place plans through the pipeline on the pick-and-place scene: a response `R`
//! with grasp and release waypoints becomes approach, grasp, lift, carry, lowering, release
//! and retreat, validated with the gripper and the carried object swept, and — executed on
//! the twin — moves the object where the preview said. Bad grasps are refused by name.

use orcestra_physics::TwinWorld;
use orcestra_pipeline::{Execution, Pipeline, PipelineOptions, Preview, Validation};
use orcestra_plan::*;

fn response(robot: &str, waypoints: Vec<ProposedWaypoint>, action: IntentAction) -> VlmResponse {
    VlmResponse {
        schema_version: VlmResponse::SCHEMA_VERSION,
        intent: Intent {
            action,
            summary: "test".into(),
        },
        groundings: Vec::new(),
        plan: PlanProposal {
            kind: PlanKind::ArmTcpPath,
            target_robot: robot.into(),
            hand: None,
            waypoints,
            contact_allowed: false,
        },
        diagnostics: Diagnostics::default(),
    }
}

fn grasp(label: &str) -> ProposedWaypoint {
    ProposedWaypoint {
        target: WaypointTarget::Object(label.into()),
        offset: None,
        gripper: Some(GripperAction::Grasp {
            object: label.into(),
        }),
    }
}

fn release(target: WaypointTarget) -> ProposedWaypoint {
    ProposedWaypoint {
        target,
        offset: None,
        gripper: Some(GripperAction::Release),
    }
}

fn relocation(robot: &str, label: &str, destination: WaypointTarget) -> VlmResponse {
    response(
        robot,
        vec![grasp(label), release(destination)],
        IntentAction::Relocate,
    )
}

fn reasons_of(pipeline: &mut Pipeline, r: &VlmResponse) -> Vec<RejectionReason> {
    let proposal = pipeline.propose_response("test", r);
    match pipeline.validate(proposal) {
        Validation::Valid(_) => panic!("expected a rejection"),
        Validation::Invalid(rejected) => rejected.report().reasons().cloned().collect(),
    }
}

/// Validates, confirms and executes a relocation; returns the preview and where the object
/// ended.
fn relocate(robot: &str, label: &str, destination: WaypointTarget) -> (Preview, [f64; 3], f64) {
    let scene = pick_place_scene();
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).unwrap();
    let proposal = pipeline.propose_response("test", &relocation(robot, label, destination));
    let validated = match pipeline.validate(proposal) {
        Validation::Valid(v) => v,
        Validation::Invalid(r) => panic!("{label}: rejected: {:#?}", r.report()),
    };
    let preview = validated.preview().clone();
    let confirmed = pipeline.confirm(validated);
    let mut twin = TwinWorld::from_scene(pipeline.scene()).unwrap();
    let execution = pipeline.execute(confirmed, &mut twin).unwrap();
    let Execution::Done(report) = execution else {
        panic!("{label}: aborted: {:?}", execution.report().outcome)
    };
    let moved = report
        .objects_moved
        .iter()
        .find(|m| m.label == label)
        .unwrap_or_else(|| panic!("{label} did not move: {:?}", report.objects_moved));
    let slip = report
        .grasps
        .iter()
        .find(|g| g.object == label)
        .map_or(f64::INFINITY, |g| g.max_slip_m);
    (preview, moved.final_position, slip)
}

fn planned_position(preview: &Preview, label: &str) -> [f64; 3] {
    let Preview::Arm {
        grasps,
        joint_trajectory,
        ..
    } = preview
    else {
        panic!("an arm preview")
    };
    assert_eq!(
        joint_trajectory.gripper_events.len(),
        2,
        "grasp and release events"
    );
    grasps
        .iter()
        .find(|g| g.object == label)
        .and_then(|g| g.planned_position)
        .expect("a planned placement")
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn the_ur3_relocates_the_orange_cube_to_table_b() {
    let (preview, final_position, slip) = relocate(
        "ur3",
        "orange cube",
        WaypointTarget::Surface("table_b".into()),
    );
    let planned = planned_position(&preview, "orange cube");
    let error = distance(planned, final_position);
    assert!(
        error < 0.02,
        "placed {error} m from the plan: {final_position:?} for {planned:?}, slip {slip}"
    );
    assert!(slip <= 0.005, "slipped {slip} m in the gripper");
    // On table b: over its top face, resting on it.
    let table_b = &pick_place_scene().surfaces[1];
    assert!(table_b.contains_xy(final_position[0], final_position[1]));
    assert!(
        (final_position[2] - (0.75 + 0.025)).abs() < 0.01,
        "{final_position:?}"
    );
}

#[test]
fn the_kr600_relocates_the_crate_between_the_stands() {
    let (preview, final_position, slip) = relocate(
        "kr600",
        "blue crate",
        WaypointTarget::Surface("stand_b".into()),
    );
    let planned = planned_position(&preview, "blue crate");
    let error = distance(planned, final_position);
    assert!(error < 0.02, "placed {error} m from the plan");
    assert!(slip <= 0.005, "slipped {slip} m on the plate");
}

#[test]
fn impossible_grasps_are_refused_by_name_and_nothing_moves() {
    let scene = pick_place_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let surface = || WaypointTarget::Surface("table_b".into());
    // Wider than the 85 mm stroke... the black box is 10 cm at its narrowest.
    let r = reasons_of(&mut pipeline, &relocation("ur3", "black box", surface()));
    assert!(
        r.iter().any(
            |r| matches!(r, RejectionReason::ObjectTooWide { label, .. } if label == "black box")
        ),
        "{r:?}"
    );
    // Unknown object.
    let r = reasons_of(
        &mut pipeline,
        &relocation("ur3", "purple unicorn", surface()),
    );
    assert!(!r.is_empty(), "{r:?}");
    // Release without a grasp; grasp while holding.
    let r = reasons_of(
        &mut pipeline,
        &response(
            "ur3",
            vec![release(WaypointTarget::Metric([0.1, 0.55, 0.75]))],
            IntentAction::Place,
        ),
    );
    assert!(
        r.iter()
            .any(|r| matches!(r, RejectionReason::GripperSequence { .. })),
        "{r:?}"
    );
    let r = reasons_of(
        &mut pipeline,
        &response(
            "ur3",
            vec![grasp("orange cube"), grasp("green cube")],
            IntentAction::Pick,
        ),
    );
    assert!(
        r.iter()
            .any(|r| matches!(r, RejectionReason::GripperSequence { index: 1, .. })),
        "{r:?}"
    );
    // A place in the air above table b.
    let r = reasons_of(
        &mut pipeline,
        &relocation(
            "ur3",
            "orange cube",
            WaypointTarget::Metric([0.0, 0.6, 1.1]),
        ),
    );
    assert!(
        r.iter()
            .any(|r| matches!(r, RejectionReason::PlacementUnsupported { .. })),
        "{r:?}"
    );
    // No gripper on the default scene's UR3.
    let mut bare = Pipeline::new(default_scene(), PipelineOptions::default()).unwrap();
    let r = reasons_of(&mut bare, &relocation("ur3", "orange cube", surface()));
    assert!(
        r.iter()
            .any(|r| matches!(r, RejectionReason::NoGripper { .. })),
        "{r:?}"
    );
    // Nothing moved: the pipeline's scene is the scene it started from.
    assert_eq!(pipeline.scene().objects, scene.objects);
}

/// The operator's words, through the embedded interpreter, to the object on the other
/// table: the language path and the taught path share the grasp planning.
#[test]
fn language_commands_move_the_objects_they_name() {
    for (command, label, support) in [
        ("move the orange cube to table b", "orange cube", "table_b"),
        (
            "put the orange cube on the black box",
            "orange cube",
            "black box",
        ),
        ("move the blue crate to stand b", "blue crate", "stand_b"),
        (
            "move the bottle of milk to the other table",
            "bottle of milk",
            "table_b",
        ),
    ] {
        let scene = pick_place_scene();
        let mut pipeline = Pipeline::new(scene, PipelineOptions::default()).unwrap();
        let (_, proposal) = pipeline.propose_command(command).unwrap();
        let validated = match pipeline.validate(proposal) {
            Validation::Valid(v) => v,
            Validation::Invalid(r) => panic!(
                "{command}: rejected: {:?}",
                r.report().reasons().collect::<Vec<_>>()
            ),
        };
        let planned = planned_position(validated.preview(), label);
        let confirmed = pipeline.confirm(validated);
        let mut twin = TwinWorld::from_scene(pipeline.scene()).unwrap();
        let execution = pipeline.execute(confirmed, &mut twin).unwrap();
        let Execution::Done(report) = execution else {
            panic!("{command}: aborted: {:?}", execution.report().outcome)
        };
        let moved = report
            .objects_moved
            .iter()
            .find(|m| m.label == label)
            .expect("moved");
        let error = distance(planned, moved.final_position);
        println!(
            "{command}: planned {planned:?} final {:?} error {error:.4} ({support})",
            moved.final_position
        );
        assert!(error < 0.02, "{command}: {error} m from the plan");
    }
}

/// A confirmed relocation recorded as an episode (version 3: the tool, every expanded step
/// with its pose, configuration and gripper action) replays on a fresh twin of the scene
/// from the saved file: the cube is grasped and put down again where the plan put it.
#[test]
fn a_relocation_episode_saves_reloads_and_replays_the_grasp() {
    let scene = pick_place_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline
        .propose_command("move the orange cube to table b")
        .unwrap();
    let Validation::Valid(validated) = pipeline.validate(proposal) else {
        panic!("valid")
    };
    let planned = planned_position(validated.preview(), "orange cube");
    let episode = pipeline.episode_of("cube_to_b", &validated).unwrap();
    assert_eq!(episode.tool, Some(ToolModel::ParallelGripper85));
    let EpisodeWaypoints::Tcp(waypoints) = &episode.waypoints else {
        panic!("arm waypoints")
    };
    let actions: Vec<_> = waypoints.iter().filter_map(|w| w.gripper.clone()).collect();
    assert_eq!(
        actions,
        vec![
            GripperAction::Grasp {
                object: "orange cube".into()
            },
            GripperAction::Release
        ]
    );
    assert_eq!(
        waypoints.len(),
        6,
        "approach, grasp, lift, above, release, retreat"
    );
    let dir = std::env::temp_dir().join(format!("orcestra-grasp-episode-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("cube_to_b.json");
    io::save(&file, &episode).unwrap();
    let loaded: Episode = io::load(&file).unwrap();
    assert_eq!(loaded.schema_version, 3);

    let report = orcestra_pipeline::replay_in_scene(scene.clone(), &loaded, None, None).unwrap();
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    // The replay's twin is the pipeline's own: check the cube on a twin run of the replay's
    // plan instead, through the pipeline.
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let proposal = pipeline.propose_episode(&loaded, None).unwrap();
    let Validation::Valid(validated) = pipeline.validate(proposal) else {
        panic!("the replay validates")
    };
    let confirmed = pipeline.confirm(validated);
    let mut twin = TwinWorld::from_scene(pipeline.scene()).unwrap();
    let Execution::Done(run) = pipeline.execute(confirmed, &mut twin).unwrap() else {
        panic!("the replay runs")
    };
    let moved = run
        .objects_moved
        .iter()
        .find(|m| m.label == "orange cube")
        .unwrap();
    assert!(
        distance(moved.final_position, planned) < 0.02,
        "{moved:?} vs {planned:?}"
    );
    // Another tool on the flange: refused by name.
    let mut other = scene;
    other.robot_mut("ur3").unwrap().tool = None;
    let mut pipeline = Pipeline::new(other, PipelineOptions::default()).unwrap();
    let refused = pipeline.propose_episode(&loaded, None).unwrap_err();
    assert!(
        refused.to_string().contains("parallel_gripper_85"),
        "{refused}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// While the cube is held the jaws stay on its faces (50 mm apart, not closed through it),
/// and they open again after the release.
#[test]
fn the_jaws_hold_the_cube_at_its_width() {
    let mut pipeline = Pipeline::new(pick_place_scene(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline
        .propose_command("move the orange cube to table b")
        .unwrap();
    let Validation::Valid(validated) = pipeline.validate(proposal) else {
        panic!("valid")
    };
    let confirmed = pipeline.confirm(validated);
    let mut twin = TwinWorld::from_scene(pipeline.scene()).unwrap();
    let mut held_openings = Vec::new();
    let mut last_opening = 0.0;
    let mut observe = |w: &TwinWorld| {
        let opening: f64 = w.tool_joint_positions("ur3").unwrap().iter().sum();
        if w.held_object("ur3").unwrap().is_some() {
            held_openings.push(opening);
        }
        last_opening = opening;
    };
    let execution = pipeline
        .execute_observed(confirmed, &mut twin, Some(&mut observe))
        .unwrap();
    assert!(matches!(execution, Execution::Done(_)));
    assert!(
        held_openings.len() > 100,
        "held for {} steps",
        held_openings.len()
    );
    // After the jaws settle on the faces (the first 0.2 s of the hold).
    for opening in &held_openings[100..] {
        assert!(
            (opening - 0.05).abs() < 0.002,
            "jaws {opening} m apart on a 50 mm cube"
        );
    }
    assert!(
        last_opening > 0.08,
        "open after the release: {last_opening}"
    );
}
