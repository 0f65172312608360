//! Episodes through the pipeline: taught (validated against the scene, then recorded),
//! replayed where the robot stands now (validated there, confirmed, and the validated
//! preview executed on the twin — the twin re-plans nothing), tracked within 1 mm, moved
//! with the base, deterministic, and refused with typed reasons before anything moves.

use nalgebra::Point3;
use orcestra_pipeline::{
    Pipeline, PipelineError, PipelineOptions, Placement, ReplayReport, TeachRequest, Validation,
    replay_in_scene, teach_in_scene,
};
use orcestra_plan::*;

use orcestra_test_support::default_scene;

fn tcp_targets(points: &[[f64; 3]]) -> PlanMotion {
    PlanMotion::ArmTcpPath {
        world_tcp_targets: points
            .iter()
            .map(|&position| WorldTcpTarget {
                gripper: None,
                position,
                orientation: None,
                note: "taught".into(),
                joints: None,
            })
            .collect(),
    }
}

/// The README's UR3 lesson: the UR3 on its table at x = 0, y = 0.25, three waypoints.
fn ur3_episode() -> Episode {
    let request = TeachRequest {
        name: "ur3_lesson".into(),
        robot_id: "ur3".into(),
        placement: Some(Placement {
            x: 0.0,
            y: 0.25,
            yaw: 0.0,
        }),
        q0: None,
        motion: tcp_targets(&[[0.3, 0.2, 0.9], [0.25, 0.05, 0.85], [0.3, -0.05, 0.95]]),
        playback_rate: 0.5,
    };
    teach_in_scene(default_scene(), &request)
        .expect("the lesson validates")
        .episode
}

fn assert_tracked(report: &ReplayReport) {
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert!(report.tracking.samples > 100);
    assert!(report.tracking.tcp_rms_m <= 1e-3, "{:?}", report.tracking);
    let world = report
        .world_tcp_rms_m
        .expect("an arm replay measures its TCP");
    assert!(world <= 1e-3, "world TCP RMS {world} m");
    let end = report
        .preview_end_error_m
        .expect("an arm replay ends somewhere");
    assert!(
        end <= 1e-3,
        "the twin ended {end} m from where the preview ended"
    );
}

#[test]
fn a_taught_ur3_episode_replays_where_the_robot_stands_now() {
    let episode = ur3_episode();
    assert_eq!(episode.robot_id, "ur3");
    assert_eq!(episode.waypoint_count(), 3);
    let report = replay_in_scene(
        default_scene(),
        &episode,
        None,
        Some(Placement {
            x: 0.05,
            y: 0.15,
            yaw: 0.3,
        }),
    )
    .unwrap();
    println!("{}", serde_json::to_string(&report.tracking).unwrap());
    assert_tracked(&report);
}

/// The same episode at two base poses: the previewed world TCP paths differ by exactly the
/// base displacement (the same joint motion), and the twin follows both within 1 mm.
#[test]
fn a_replay_moves_with_the_base() {
    let episode = ur3_episode();
    let first = Placement {
        x: 0.0,
        y: 0.25,
        yaw: 0.0,
    };
    let second = Placement {
        x: 0.05,
        y: 0.15,
        yaw: 0.3,
    };
    let a = replay_in_scene(default_scene(), &episode, None, Some(first)).unwrap();
    let b = replay_in_scene(default_scene(), &episode, None, Some(second)).unwrap();
    assert_tracked(&a);
    assert_tracked(&b);
    let pose_of = |p: Placement| {
        let mut scene = default_scene();
        orcestra_pipeline::place_robot(&mut scene, "ur3", p).unwrap();
        scene.robot("ur3").unwrap().world_from_base
    };
    let b_from_a = pose_of(second) * pose_of(first).inverse();
    assert_eq!(a.world_tcp_targets.len(), b.world_tcp_targets.len());
    for (pa, pb) in a.world_tcp_targets.iter().zip(&b.world_tcp_targets) {
        let mapped = b_from_a * Point3::from(*pa);
        assert!((mapped - Point3::from(*pb)).norm() < 1e-9);
    }
}

#[test]
fn a_kr600_episode_is_tracked_within_a_millimetre() {
    let scene = default_scene();
    let crate_top = scene
        .objects
        .iter()
        .find(|o| o.answers_to("large crate"))
        .unwrap()
        .world_grasp_point();
    let above = |dx: f64, dy: f64, dz: f64| [crate_top.x + dx, crate_top.y + dy, crate_top.z + dz];
    let request = TeachRequest {
        name: "kr600_inspection".into(),
        robot_id: "kr600".into(),
        placement: None,
        q0: None,
        motion: tcp_targets(&[above(0.0, 0.0, 0.6), above(-0.3, -0.3, 0.35)]),
        playback_rate: 0.5,
    };
    let episode = teach_in_scene(scene.clone(), &request).unwrap().episode;
    let report = replay_in_scene(scene, &episode, None, None).unwrap();
    println!("{}", serde_json::to_string(&report.tracking).unwrap());
    assert_tracked(&report);
}

#[test]
fn replays_are_deterministic() {
    let episode = ur3_episode();
    let run = || {
        let report = replay_in_scene(default_scene(), &episode, None, None).unwrap();
        serde_json::to_string(&report).unwrap()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_g1_hand_episode_replays_with_balance() {
    // The demo's reach, validated, recorded as an episode, and replayed where the G1 stands.
    let scene = default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline
        .propose_command("raise the G1's left hand to the bottle")
        .unwrap();
    let Validation::Valid(validated) = pipeline.validate(proposal) else {
        panic!("the demo's G1 reach validates");
    };
    let episode = pipeline.episode_of("reach", &validated).unwrap();
    assert_eq!(episode.embodiment, Embodiment::Humanoid);
    let report = replay_in_scene(scene, &episode, None, None).unwrap();
    assert!(report.outcome.is_completed(), "{:?}", report.outcome);
    assert_eq!(report.balance.len(), 1);
    assert!(report.balance[0].balanced, "{:?}", report.balance[0]);
}

#[test]
fn replays_that_cannot_run_are_refused_before_the_twin_moves() {
    let episode = ur3_episode();
    // No such robot.
    let err = replay_in_scene(default_scene(), &episode, Some("nobody"), None).unwrap_err();
    assert!(
        matches!(err, PipelineError::NotInScene(ref id) if id == "nobody"),
        "{err}"
    );
    // Another model.
    let err = replay_in_scene(default_scene(), &episode, Some("kr600"), None).unwrap_err();
    assert!(err.to_string().contains("recorded on a"), "{err}");
    // A NaN waypoint: `finite` fails, nothing runs.
    let mut broken = episode.clone();
    if let EpisodeWaypoints::Tcp(w) = &mut broken.waypoints {
        w[1].position[2] = f64::NAN;
    }
    let err = replay_in_scene(default_scene(), &broken, None, None).unwrap_err();
    let PipelineError::Rejected(report) = err else {
        panic!("expected a rejection, got {err}");
    };
    assert!(!report.valid);
    // Into the table: the arm's waypoints carried below the table top are rejected there.
    let mut sunk = episode;
    if let EpisodeWaypoints::Tcp(w) = &mut sunk.waypoints {
        for p in w.iter_mut() {
            p.position[2] -= 0.3;
        }
    }
    let err = replay_in_scene(default_scene(), &sunk, None, None).unwrap_err();
    assert!(matches!(err, PipelineError::Rejected(_)), "{err}");
}

#[test]
fn teaching_an_unreachable_or_colliding_path_records_nothing() {
    let request = TeachRequest {
        name: "far".into(),
        robot_id: "ur3".into(),
        placement: None,
        q0: None,
        motion: tcp_targets(&[[0.3, 0.2, 0.9], [3.0, 3.0, 3.0]]),
        playback_rate: 0.5,
    };
    let err = teach_in_scene(default_scene(), &request).unwrap_err();
    let PipelineError::Rejected(report) = err else {
        panic!("expected a rejection, got {err}");
    };
    let text: Vec<String> = report.reasons().map(|r| r.to_string()).collect();
    assert!(text.iter().any(|t| t.contains("waypoint 2 is")), "{text:?}");
    // q0 of the wrong length is unusable input, typed.
    let request = TeachRequest {
        q0: Some(vec![0.0; 3]),
        ..request
    };
    let err = teach_in_scene(default_scene(), &request).unwrap_err();
    assert!(matches!(err, PipelineError::InvalidStart { .. }), "{err}");
}
