//! The G1's `arm_sdk` stream and the Scout's Nav2 goal from validated episodes.

mod support;

use orcestra_export::ros::{ARM_SDK_WEIGHT_MOTOR, LOW_CMD_MOTORS};
use orcestra_export::{ExportFile, ExportFormat, ExportOptions, Program, export};
use support::{example_job, g1_episode, job_in, text};

#[test]
fn the_g1_reach_exports_as_an_arm_sdk_stream_that_ramps_its_weight() {
    let (episode, bytes) = g1_episode();
    let job = job_in(orcestra_plan::default_scene(), &episode, &bytes);
    let Program::Humanoid(h) = &job.program else {
        panic!("a humanoid program")
    };
    assert_eq!(h.joint_names.len(), 29);
    let e = export(&job, &ExportOptions::new(ExportFormat::Unitree), "g1_reach").unwrap();
    let ExportFile::Bag {
        topic,
        type_name,
        messages,
        ..
    } = &e.files[0]
    else {
        panic!("a bag")
    };
    assert_eq!(
        (topic.as_str(), type_name.as_str()),
        ("/arm_sdk", "unitree_hg/msg/LowCmd")
    );
    // 50 Hz over the reach plus a five-second weight ramp at each end (0.2 per second).
    let expected = ((h.trajectory.duration() + 10.0) / 0.02).round() as usize;
    assert!(
        messages.len().abs_diff(expected) <= 3,
        "{} vs {expected}",
        messages.len()
    );
    assert!(messages.windows(2).all(|w| w[1].0 - w[0].0 == 20_000_000));
    assert_eq!(LOW_CMD_MOTORS, 35);
    assert_eq!(ARM_SDK_WEIGHT_MOTOR, 29);
    // The same stream, again: deterministic.
    assert_eq!(
        export(&job, &ExportOptions::new(ExportFormat::Unitree), "g1_reach").unwrap(),
        e
    );
    // Other formats do not fit a humanoid, CSV does.
    assert!(export(&job, &ExportOptions::new(ExportFormat::UrScript), "x").is_err());
    let csv = export(&job, &ExportOptions::new(ExportFormat::Csv), "g1").unwrap();
    assert!(text(&csv, "g1.csv").contains("left_shoulder_pitch_joint_pos"));
}

#[test]
fn the_scout_route_is_a_base_link_goal_facing_the_way_it_arrives() {
    let (episode, job) = example_job("scout_patrol");
    let e = export(
        &job,
        &ExportOptions::new(ExportFormat::Ros2),
        "scout_patrol",
    )
    .unwrap();
    let goal = text(&e, "scout_patrol.yaml");
    let poses = goal
        .lines()
        .filter(|l| l.contains("frame_id: base_link"))
        .count();
    assert_eq!(poses, episode.waypoint_count());
    // First leg straight left (yaw +90°), second straight ahead (yaw 0).
    assert!(goal.contains("position: {x: 0.0, y: 0.8, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.707106781, w: 0.707106781}"), "{goal}");
    assert!(goal.contains(
        "position: {x: 1.3, y: 0.8, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}"
    ));
    assert!(text(&e, "scout_patrol.speed_limit.yaml").contains("speed_limit: 50.0"));
    // Robot-relative: the same goal wherever the Scout stands.
    let (_, bytes) = support::example(&episode.name);
    let mut moved = orcestra_plan::default_scene();
    orcestra_pipeline::place_robot(
        &mut moved,
        "scout",
        orcestra_pipeline::Placement {
            x: -2.5,
            y: -2.5,
            yaw: 0.2,
        },
    )
    .unwrap();
    let there = export(
        &job_in(moved, &episode, &bytes),
        &ExportOptions::new(ExportFormat::Ros2),
        "scout_patrol",
    )
    .unwrap();
    assert_eq!(text(&there, "scout_patrol.yaml"), goal);
}
