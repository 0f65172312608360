//! The ROS 2 writers for the Scout and the G1: Nav2 goals per distro, SpeedLimit and Path,
//! the `arm_sdk` LowCmd stream.

mod support;

use orcestra_export::ros::{self, MotorCmd, RosDistro, RosError};
use orcestra_plan::JointTrajectory;
use support::{names, point};

#[test]
fn navigate_through_poses_per_distro() {
    let poses = [[0.0, 0.8, std::f64::consts::FRAC_PI_2], [1.3, 0.8, -0.0]];
    let humble =
        ros::navigate_through_poses_yaml(&names(&["scout"]), &poses, RosDistro::Humble).unwrap();
    assert_eq!(humble, "\
# scout
poses:
- header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}
  pose: {position: {x: 0.0, y: 0.8, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.707106781, w: 0.707106781}}
- header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}
  pose: {position: {x: 1.3, y: 0.8, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}}
behavior_tree: ''
");
    assert_eq!(
        ros::navigate_through_poses_yaml(&names(&["scout"]), &poses, RosDistro::Jazzy).unwrap(),
        humble
    );
    let rolling =
        ros::navigate_through_poses_yaml(&[], &poses[..1], "Rolling".parse().unwrap()).unwrap();
    assert_eq!(rolling, "\
poses:
  header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}
  poses:
  - header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}
    pose: {position: {x: 0.0, y: 0.8, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.707106781, w: 0.707106781}}
behavior_tree: ''
");
    // yaw = -pi and +pi are the same rotation, written once: w >= 0.
    assert_eq!(
        ros::yaw_quaternion(-std::f64::consts::PI),
        ros::yaw_quaternion(std::f64::consts::PI)
    );
    assert!(matches!(
        "iron".parse::<RosDistro>(),
        Err(RosError::UnknownDistro(_))
    ));
    assert!(matches!(
        ros::navigate_through_poses_yaml(&[], &[], RosDistro::Humble),
        Err(RosError::NoPoses)
    ));
    assert!(matches!(
        ros::navigate_through_poses_yaml(
            &[],
            &[[0.0, 0.0, 0.0], [0.0, f64::NAN, 0.0]],
            RosDistro::Humble
        ),
        Err(RosError::NonFinitePose {
            pose: 1,
            field: "y",
            ..
        })
    ));
}

#[test]
fn speed_limit_and_path() {
    assert_eq!(
        ros::speed_limit_yaml(&names(&["rho 0.5"]), 50.0).unwrap(),
        "# rho 0.5\nheader: {stamp: {sec: 0, nanosec: 0}, frame_id: ''}\npercentage: true\nspeed_limit: 50.0\n"
    );
    for bad in [0.0, -5.0, 100.5, f64::NAN] {
        assert!(
            matches!(
                ros::speed_limit_yaml(&[], bad),
                Err(RosError::SpeedLimitOutOfRange { .. })
            ),
            "{bad}"
        );
    }
    assert_eq!(
        ros::path_yaml(&[], &[[1.0, -2.0, 0.0]]).unwrap(),
        "header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}\nposes:\n\
         - header: {stamp: {sec: 0, nanosec: 0}, frame_id: base_link}\n  \
         pose: {position: {x: 1.0, y: -2.0, z: 0.0}, orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}}\n"
    );
    assert!(ros::path_yaml(&[], &[]).unwrap().ends_with("poses: []\n"));
}

fn g1_trajectory() -> JointTrajectory {
    let mut start = vec![0.0; 29];
    start[14] = 0.05; // waist pitch, held
    let mut end = start.clone();
    end[15] = 0.1; // left shoulder pitch
    end[22] = -0.2; // right shoulder pitch
    JointTrajectory {
        joint_names: (0..29).map(|k| format!("joint_{k}")).collect(),
        points: vec![point(0.0, &start, &[], &[]), point(1.0, &end, &[], &[])],
        gripper_events: vec![],
    }
}

#[test]
fn arm_sdk_stream_ramps_holds_and_moves() {
    let stream = ros::arm_sdk_stream(&g1_trajectory(), 0.02, 1.0).unwrap();
    assert_eq!(stream.len(), 51 + 50 + 50);
    for (k, (t, _)) in stream.iter().enumerate() {
        assert_eq!(*t, k as u64 * 20_000_000);
    }
    let weights: Vec<f32> = stream.iter().map(|(_, c)| c.motor_cmd[29].q).collect();
    assert_eq!(
        (weights[0], weights[50], weights[100], weights[150]),
        (0.0, 1.0, 1.0, 0.0)
    );
    assert!(
        weights
            .windows(2)
            .all(|w| (w[1] - w[0]).abs() <= 0.02 + 1e-6)
    );
    for (_, command) in &stream {
        for (motor, cmd) in command.motor_cmd.iter().enumerate() {
            if (12..=28).contains(&motor) {
                assert_eq!((cmd.mode, cmd.kp, cmd.kd, cmd.tau), (1, 60.0, 1.5, 0.0));
            } else if motor == 29 {
                assert_eq!(MotorCmd { q: 0.0, ..*cmd }, MotorCmd::default());
            } else {
                assert_eq!(*cmd, MotorCmd::default(), "motor {motor}");
            }
        }
        assert_eq!(command.motor_cmd[14].q, 0.05);
    }
    let (_, hold) = &stream[49];
    assert_eq!((hold.motor_cmd[15].q, hold.motor_cmd[15].dq), (0.0, 0.0));
    let (_, mid) = &stream[75];
    assert!((mid.motor_cmd[15].q - 0.05).abs() < 1e-6);
    assert!((mid.motor_cmd[15].dq - 0.1).abs() < 1e-5 && (mid.motor_cmd[22].dq + 0.2).abs() < 1e-5);
    let (_, last) = &stream[150];
    assert_eq!(
        (
            last.motor_cmd[15].q,
            last.motor_cmd[22].q,
            last.motor_cmd[15].dq
        ),
        (0.1, -0.2, 0.0)
    );
}

#[test]
fn arm_sdk_stream_refuses_what_it_cannot_write() {
    let mut short = g1_trajectory();
    short.joint_names.pop();
    assert!(matches!(
        ros::arm_sdk_stream(&short, 0.02, 1.0),
        Err(RosError::NotG1Trajectory { joints: 28, .. })
    ));
    let mut nan = g1_trajectory();
    nan.points[1].positions[20] = f64::NAN;
    match ros::arm_sdk_stream(&nan, 0.02, 1.0) {
        Err(RosError::NonFinitePoint {
            point: 1, joint, ..
        }) => assert_eq!(joint, "joint_20"),
        other => panic!("expected NonFinitePoint, got {other:?}"),
    }
    let mut huge = g1_trajectory();
    // Finite, but its velocity at the start of the motion is no float32.
    huge.points[1].positions[16] = 1e300;
    let refusal = ros::arm_sdk_stream(&huge, 0.02, 1.0);
    assert!(
        matches!(
            refusal,
            Err(RosError::NonFiniteSample {
                sample: 50,
                motor: 16,
                field: "dq",
                ..
            })
        ),
        "{refusal:?}"
    );
    assert!(matches!(
        ros::arm_sdk_stream(&g1_trajectory(), 0.0, 1.0),
        Err(RosError::BadStreamParameter {
            name: "period_s",
            ..
        })
    ));
    assert!(matches!(
        ros::arm_sdk_stream(&g1_trajectory(), 0.02, -1.0),
        Err(RosError::BadStreamParameter { name: "ramp_s", .. })
    ));
    assert!(matches!(
        ros::arm_sdk_stream(&g1_trajectory(), 1e-9, 1.0),
        Err(RosError::TooMany { .. })
    ));
}
