//! The ROS 2 writers: exact YAML text, CDR bytes, rosbag2 folders read back with `mcap`.

mod support;

use std::path::PathBuf;
use support::{names, point};

use orcestra_export::ros::{
    self, JOINT_TRAJECTORY_MSG, JOINT_TRAJECTORY_TYPE, LOW_CMD_MSG, LOW_CMD_TYPE, LowCmd, MotorCmd,
    RosError,
};
use orcestra_plan::JointTrajectoryPoint;

fn three_points() -> Vec<JointTrajectoryPoint> {
    let half_pi = std::f64::consts::FRAC_PI_2;
    vec![
        point(0.0, &[0.0, -half_pi, 1.25], &[0.0; 3], &[0.0; 3]),
        point(
            0.8,
            &[0.1, -1.5, 1.2],
            &[0.25, 0.1, -0.05],
            &[-0.0, 1e-12, 3.0],
        ),
        point(1.6, &[0.2, -1.4, 1.15], &[0.0; 3], &[0.0; 3]),
    ]
}

#[test]
fn joint_trajectory_yaml_is_exact() {
    let yaml = ros::joint_trajectory_yaml(
        &names(&["episode demo", "playback rate 0.5"]),
        &names(&["joint_1", "joint_2", "joint_3"]),
        &three_points(),
        &[(1, "waypoint 1".to_string()), (2, "waypoint 2".to_string())],
    )
    .unwrap();
    let expected = "\
# episode demo
# playback rate 0.5
header:
  stamp: {sec: 0, nanosec: 0}
  frame_id: ''
joint_names: [joint_1, joint_2, joint_3]
points:
- positions: [0.0, -1.570796327, 1.25]
  velocities: [0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0]
  effort: []
  time_from_start: {sec: 0, nanosec: 0}
# waypoint 1
- positions: [0.1, -1.5, 1.2]
  velocities: [0.25, 0.1, -0.05]
  accelerations: [0.0, 0.0, 3.0]
  effort: []
  time_from_start: {sec: 0, nanosec: 800000000}
# waypoint 2
- positions: [0.2, -1.4, 1.15]
  velocities: [0.0, 0.0, 0.0]
  accelerations: [0.0, 0.0, 0.0]
  effort: []
  time_from_start: {sec: 1, nanosec: 600000000}
";
    assert_eq!(yaml, expected);
}

#[test]
fn numbers_have_no_negative_zero_no_exponent_and_carry_nanoseconds() {
    assert_eq!(ros::format_float(-0.0), "0.0");
    assert_eq!(ros::format_float(-4e-10), "0.0");
    assert_eq!(ros::format_float(1.5e-7), "0.00000015");
    assert_eq!(ros::format_float(-2.0), "-2.0");
    assert_eq!(ros::format_float(123456789.0), "123456789.0");
    assert_eq!(ros::format_float(1e20), "100000000000000000000.0");
    assert_eq!(ros::split_time(0.999_999_999_6), Some((1, 0)));
    assert_eq!(ros::split_time(2.000_000_000_4), Some((2, 0)));
    assert_eq!(ros::split_time(1.234_567_890_4), Some((1, 234_567_890)));

    let points = vec![
        point(0.0, &[-0.0], &[], &[]),
        point(0.999_999_999_7, &[1e-15], &[], &[]),
    ];
    let yaml = ros::joint_trajectory_yaml(&[], &names(&["j"]), &points, &[]).unwrap();
    assert!(yaml.contains("- positions: [0.0]\n  velocities: []\n  accelerations: []\n"));
    assert!(yaml.contains("time_from_start: {sec: 1, nanosec: 0}"));
    assert!(!yaml.contains("-0.0"), "{yaml}");
}

#[test]
fn joint_trajectory_refusals_name_the_point_and_joint() {
    let joints = names(&["joint_1", "joint_2", "joint_3"]);
    let mut points = three_points();
    points[2].velocities[1] = f64::NAN;
    match ros::joint_trajectory_yaml(&[], &joints, &points, &[]) {
        Err(RosError::NonFinitePoint {
            point,
            field,
            joint,
            ..
        }) => {
            assert_eq!((point, field, joint.as_str()), (2, "velocities", "joint_2"));
        }
        other => panic!("expected NonFinitePoint, got {other:?}"),
    }
    let mut points = three_points();
    points[1].positions.pop();
    assert!(matches!(
        ros::joint_trajectory_cdr(&joints, &points),
        Err(RosError::LengthMismatch {
            point: 1,
            field: "positions",
            len: 2,
            joints: 3
        })
    ));
    let mut points = three_points();
    points[2].time_from_start = 0.8 + 1e-11; // the same nanosecond as point 1
    assert!(matches!(
        ros::joint_trajectory_cdr(&joints, &points),
        Err(RosError::TimesNotIncreasing { point: 2, .. })
    ));
    let mut points = three_points();
    points[0].time_from_start = f64::INFINITY;
    assert!(matches!(
        ros::joint_trajectory_yaml(&[], &joints, &points, &[]),
        Err(RosError::BadTime { point: 0, .. })
    ));
    assert!(matches!(
        ros::joint_trajectory_yaml(&[], &joints, &three_points(), &[(3, "w".into())]),
        Err(RosError::MarkOutOfRange {
            point: 3,
            points: 3,
            ..
        })
    ));
}

#[test]
fn joint_trajectory_cdr_small_message_bytes_by_hand() {
    let bytes = ros::joint_trajectory_cdr(&names(&["a"]), &[point(1.5, &[1.0], &[], &[])]).unwrap();
    #[rustfmt::skip]
    let expected: Vec<u8> = vec![
        0x00, 0x01, 0x00, 0x00, // encapsulation CDR_LE
        0, 0, 0, 0,             // 0: stamp.sec
        0, 0, 0, 0,             // 4: stamp.nanosec
        1, 0, 0, 0, 0,          // 8: frame_id '' (length 1, NUL)
        0, 0, 0,                // 13: pad to 16
        1, 0, 0, 0,             // 16: joint_names count
        2, 0, 0, 0, b'a', 0,    // 20: "a"
        0, 0,                   // 26: pad to 28
        1, 0, 0, 0,             // 28: points count
        1, 0, 0, 0,             // 32: positions count
        0, 0, 0, 0,             // 36: pad to 40 (float64 alignment)
        0, 0, 0, 0, 0, 0, 0xf0, 0x3f, // 40: 1.0
        0, 0, 0, 0,             // 48: velocities (empty, no padding)
        0, 0, 0, 0,             // 52: accelerations
        0, 0, 0, 0,             // 56: effort
        1, 0, 0, 0,             // 60: time_from_start.sec
        0x00, 0x65, 0xcd, 0x1d, // 64: nanosec 500000000
    ];
    assert_eq!(bytes, expected);
}

/// positions, velocities, accelerations, sec, nanosec of a decoded point.
type DecodedPoint = (Vec<f64>, Vec<f64>, Vec<f64>, i32, u32);

/// Walks a JointTrajectory CDR, checking every alignment, and returns (names, points).
fn parse_joint_trajectory_cdr(bytes: &[u8]) -> (Vec<String>, Vec<DecodedPoint>) {
    struct Reader<'a>(&'a [u8], usize);
    impl Reader<'_> {
        fn align(&mut self, n: usize) {
            while !(self.1 - 4).is_multiple_of(n) {
                assert_eq!(self.0[self.1], 0, "padding at {} is not zero", self.1);
                self.1 += 1;
            }
        }
        fn u32(&mut self) -> u32 {
            self.align(4);
            let v = u32::from_le_bytes(self.0[self.1..self.1 + 4].try_into().unwrap());
            self.1 += 4;
            v
        }
        fn string(&mut self) -> String {
            let n = self.u32() as usize;
            assert_eq!(self.0[self.1 + n - 1], 0, "string without NUL");
            let s = String::from_utf8(self.0[self.1..self.1 + n - 1].to_vec()).unwrap();
            self.1 += n;
            s
        }
        fn f64s(&mut self) -> Vec<f64> {
            let n = self.u32() as usize;
            if n > 0 {
                self.align(8);
            }
            (0..n)
                .map(|_| {
                    let v = f64::from_le_bytes(self.0[self.1..self.1 + 8].try_into().unwrap());
                    self.1 += 8;
                    v
                })
                .collect()
        }
    }
    assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
    let mut r = Reader(bytes, 4);
    assert_eq!((r.u32(), r.u32(), r.string()), (0, 0, String::new()));
    let joints = (0..r.u32()).map(|_| r.string()).collect();
    let points = (0..r.u32())
        .map(|_| {
            let (p, v, a, e) = (r.f64s(), r.f64s(), r.f64s(), r.f64s());
            assert!(e.is_empty());
            (p, v, a, r.u32() as i32, r.u32())
        })
        .collect();
    assert_eq!(r.1, bytes.len(), "trailing bytes");
    (joints, points)
}

#[test]
fn joint_trajectory_cdr_round_trips_with_aligned_layout() {
    let joints = names(&["shoulder_pan_joint", "elbow_joint", "wrist_3_joint"]);
    let points = three_points();
    let bytes = ros::joint_trajectory_cdr(&joints, &points).unwrap();
    let (read_joints, read_points) = parse_joint_trajectory_cdr(&bytes);
    assert_eq!(read_joints, joints);
    assert_eq!(read_points.len(), 3);
    for (read, sent) in read_points.iter().zip(&points) {
        assert_eq!(read.0, sent.positions);
        assert_eq!(read.1, sent.velocities);
        assert_eq!(read.2, sent.accelerations);
    }
    assert_eq!((read_points[2].3, read_points[2].4), (1, 600_000_000));
}

#[test]
fn low_cmd_cdr_layout() {
    let mut command = LowCmd::default();
    command.motor_cmd[0] = MotorCmd {
        mode: 1,
        q: 0.5,
        dq: -0.25,
        tau: 0.0,
        kp: 60.0,
        kd: 1.5,
    };
    command.motor_cmd[29].q = 1.0;
    let bytes = ros::low_cmd_cdr(&command);
    assert_eq!(bytes.len(), 4 + 2 + 2 + 35 * 28 - 4 + 16 + 4); // 1004
    assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
    assert_eq!(&bytes[4..6], &[0, 0]); // mode_pr, mode_machine
    assert_eq!(bytes[6], 1); // motor 0 mode, then 1 byte of padding
    let f32_at = |offset: usize| f32::from_le_bytes(bytes[offset..offset + 4].try_into().unwrap());
    assert_eq!(
        [f32_at(8), f32_at(12), f32_at(16), f32_at(20), f32_at(24)],
        [0.5, -0.25, 0.0, 60.0, 1.5]
    );
    // Motor k >= 1 starts at 28 k after the header (mode, 3 pad, 5 floats, reserve).
    assert_eq!(bytes[4 + 28 * 29], 0);
    assert_eq!(f32_at(4 + 28 * 29 + 4), 1.0);
    assert!(bytes[4 + 35 * 28..].iter().all(|b| *b == 0)); // reserve[4] and crc
}

/// A fresh folder under the system temp dir, removed first.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orcestra-ros-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn rosbag2_folder_reads_back_with_mcap() {
    let root = scratch("bag");
    let bag = root.join("ur3_demo_bag");
    let joints = names(&["joint_1", "joint_2", "joint_3"]);
    let cdr = ros::joint_trajectory_cdr(&joints, &three_points()).unwrap();
    let messages = vec![(1_000, cdr.clone()), (2_500, cdr.clone())];
    ros::write_rosbag2(
        &bag,
        "/scaled_joint_trajectory_controller/joint_trajectory",
        JOINT_TRAJECTORY_TYPE,
        JOINT_TRAJECTORY_MSG,
        &messages,
    )
    .unwrap();

    let file = std::fs::read(bag.join("ur3_demo_bag_0.mcap")).unwrap();
    let metadata = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    ros::write_rosbag2(
        &bag,
        "/scaled_joint_trajectory_controller/joint_trajectory",
        JOINT_TRAJECTORY_TYPE,
        JOINT_TRAJECTORY_MSG,
        &messages,
    )
    .unwrap();
    assert_eq!(
        std::fs::read(bag.join("ur3_demo_bag_0.mcap")).unwrap(),
        file,
        "not deterministic"
    );
    assert_eq!(
        std::fs::read_to_string(bag.join("metadata.yaml")).unwrap(),
        metadata
    );
    let summary = mcap::Summary::read(&file)
        .unwrap()
        .expect("a summary section");
    assert_eq!(summary.stats.as_ref().unwrap().message_count, 2);
    let channel = summary.channels.values().next().unwrap();
    assert_eq!(
        channel.topic,
        "/scaled_joint_trajectory_controller/joint_trajectory"
    );
    assert_eq!(channel.message_encoding, "cdr");
    assert!(channel.metadata["offered_qos_profiles"].contains("reliability: reliable"));
    let schema = channel.schema.as_ref().unwrap();
    assert_eq!(
        (schema.name.as_str(), schema.encoding.as_str()),
        (JOINT_TRAJECTORY_TYPE, "ros2msg")
    );
    assert_eq!(&schema.data[..], JOINT_TRAJECTORY_MSG.as_bytes());
    let read: Vec<_> = mcap::MessageStream::new(&file)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(read.len(), 2);
    assert_eq!((read[0].log_time, read[1].log_time), (1_000, 2_500));
    assert_eq!(&read[1].data[..], &cdr[..]);
    let header = mcap::read::LinearReader::new(&file)
        .unwrap()
        .next()
        .unwrap()
        .unwrap();
    match header {
        mcap::records::Record::Header(h) => assert_eq!(h.profile, "ros2"),
        other => panic!("first record is not the header: {other:?}"),
    }
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|c| c.compression.is_empty())
    );

    for line in [
        "rosbag2_bagfile_information:",
        "  version: 9",
        "  storage_identifier: mcap",
        "  message_count: 2",
        "        name: /scaled_joint_trajectory_controller/joint_trajectory",
        "        type: trajectory_msgs/msg/JointTrajectory",
        "        serialization_format: cdr",
        "    - ur3_demo_bag_0.mcap",
        "    nanoseconds: 1500",
        "    nanoseconds_since_epoch: 1000",
    ] {
        assert!(
            metadata.lines().any(|l| l == line),
            "metadata.yaml lacks {line:?}:\n{metadata}"
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn rosbag2_replaces_an_existing_folder_atomically() {
    let root = scratch("replace");
    let bag = root.join("g1_wave");
    let command = ros::low_cmd_cdr(&LowCmd::default());
    let old: Vec<_> = (0..3).map(|k| (k * 20_000_000, command.clone())).collect();
    ros::write_rosbag2(&bag, "/arm_sdk", LOW_CMD_TYPE, LOW_CMD_MSG, &old).unwrap();
    std::fs::write(bag.join("stale.txt"), "from the old bag").unwrap();

    ros::write_rosbag2(&bag, "/arm_sdk", LOW_CMD_TYPE, LOW_CMD_MSG, &old[..1]).unwrap();
    let file = std::fs::read(bag.join("g1_wave_0.mcap")).unwrap();
    assert_eq!(mcap::MessageStream::new(&file).unwrap().count(), 1);
    assert!(
        !bag.join("stale.txt").exists(),
        "the old folder was not replaced wholesale"
    );
    let left: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("g1_wave")],
        "temporary folders left behind"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn rosbag2_refuses_unwritable_or_illegal_targets() {
    let root = scratch("refuse");
    let a_file = root.join("a_file");
    std::fs::write(&a_file, "not a folder").unwrap();
    let msg = vec![(0, ros::low_cmd_cdr(&LowCmd::default()))];
    assert!(matches!(
        ros::write_rosbag2(
            &a_file.join("bag"),
            "/arm_sdk",
            LOW_CMD_TYPE,
            LOW_CMD_MSG,
            &msg
        ),
        Err(RosError::Io { .. })
    ));
    assert!(matches!(
        ros::write_rosbag2(&a_file, "/arm_sdk", LOW_CMD_TYPE, LOW_CMD_MSG, &msg),
        Err(RosError::NotAFolder(_))
    ));
    assert_eq!(std::fs::read_to_string(&a_file).unwrap(), "not a folder");
    let bag = root.join("bag");
    for topic in ["arm_sdk", "/arm sdk", "/", "/a//b", "/1a"] {
        assert!(
            matches!(
                ros::write_rosbag2(&bag, topic, LOW_CMD_TYPE, LOW_CMD_MSG, &msg),
                Err(RosError::BadName { what: "topic", .. })
            ),
            "{topic}"
        );
    }
    assert!(matches!(
        ros::write_rosbag2(&bag, "/arm_sdk", "unitree_hg/LowCmd", LOW_CMD_MSG, &msg),
        Err(RosError::BadName {
            what: "message type",
            ..
        })
    ));
    assert!(!bag.exists());
    std::fs::remove_dir_all(&root).unwrap();
}
