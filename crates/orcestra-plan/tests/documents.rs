//! Documents: round trips, strict loading errors with positions, atomic saves.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use orcestra_plan::io::{from_json_str, load, save, to_json_string};
use orcestra_plan::*;

fn sample_episode() -> Episode {
    Episode {
        tool: None,
        schema_version: Episode::SCHEMA_VERSION,
        name: "pick".into(),
        robot_id: "ur3_1".into(),
        model: RobotModel::Ur3,
        embodiment: Embodiment::Manipulator,
        world_from_base_at_record: Isometry3::from_parts(
            Translation3::new(1.0, 2.0, 0.75),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3),
        ),
        q0: vec![0.0, -1.57, 1.57, -1.57, -1.57, 0.0],
        waypoints: EpisodeWaypoints::Tcp(vec![
            TcpWaypoint {
                gripper: None,
                position: [0.3, 0.1, 0.2],
                orientation: None,
                joints: None,
            },
            TcpWaypoint {
                gripper: None,
                position: [0.25, -0.1, 0.3],
                orientation: Some([0.0, 0.0, 0.0, 1.0]),
                joints: None,
            },
        ]),
        playback_rate: 0.5,
        created: "2026-12-12T14:00:00Z".into(),
        arm_path: orcestra_plan::ArmPath::Cartesian,
    }
}

#[test]
fn episode_round_trips_through_json() {
    let episode = sample_episode();
    let text = to_json_string(&episode).unwrap();
    assert!(text.contains("\"world_from_base_at_record\""));
    assert!(text.contains("\"position\""));
    assert!(text.contains("\"orientation\""));
    let back: Episode = from_json_str(&text, "<test>").unwrap();
    assert_eq!(back.robot_id, episode.robot_id);
    assert!(
        (back.world_from_base_at_record.translation.vector
            - episode.world_from_base_at_record.translation.vector)
            .norm()
            < 1e-12
    );
    assert!(
        back.world_from_base_at_record
            .rotation
            .angle_to(&episode.world_from_base_at_record.rotation)
            < 1e-12
    );
    assert_eq!(back.waypoints, episode.waypoints);
}

#[test]
fn pose_serialises_as_position_and_xyzw_orientation() {
    let pose = Isometry3::from_parts(
        Translation3::new(1.0, 2.0, 3.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
    );
    let json = serde_json::to_value(PoseJson::from_isometry(&pose)).unwrap();
    assert_eq!(json["position"], serde_json::json!([1.0, 2.0, 3.0]));
    let q = json["orientation"].as_array().unwrap();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (q[2].as_f64().unwrap() - s).abs() < 1e-12,
        "z component {q:?}"
    );
    assert!(
        (q[3].as_f64().unwrap() - s).abs() < 1e-12,
        "w component last {q:?}"
    );
}

#[test]
fn unknown_version_is_an_error() {
    let mut value = serde_json::to_value(sample_episode()).unwrap();
    value["schema_version"] = serde_json::json!(99);
    let err = from_json_str::<Episode>(&value.to_string(), "ep.json").unwrap_err();
    assert!(
        matches!(err, DocumentError::UnsupportedVersion { ref found, supported, .. } if found == "99" && supported == Episode::SCHEMA_VERSION),
        "{err}"
    );
    value.as_object_mut().unwrap().remove("schema_version");
    let err = from_json_str::<Episode>(&value.to_string(), "ep.json").unwrap_err();
    assert!(err.to_string().contains("missing"), "{err}");
}

#[test]
fn parse_errors_name_file_line_column_and_expectation() {
    let text = to_json_string(&sample_episode())
        .unwrap()
        .replace("\"playback_rate\": 0.5", "\"playback_rate\": \"fast\"");
    let err = from_json_str::<Episode>(&text, "ep.json").unwrap_err();
    let DocumentError::Parse {
        origin,
        line,
        column,
        field,
        message,
        ..
    } = &err
    else {
        panic!("expected a parse error, got {err}");
    };
    assert_eq!(origin, "ep.json");
    let expected_line = text.lines().position(|l| l.contains("\"fast\"")).unwrap() + 1;
    assert_eq!(*line, expected_line);
    assert!(*column > 1);
    assert_eq!(field, "playback_rate");
    assert!(message.contains("expected"), "{message}");
    let shown = err.to_string();
    assert!(
        shown.starts_with(&format!("ep.json:{expected_line}:")),
        "{shown}"
    );

    let err = from_json_str::<Episode>("{\"schema_version\": 1,", "ep.json").unwrap_err();
    assert!(matches!(err, DocumentError::Parse { .. }), "{err}");
}

#[test]
fn non_finite_and_non_unit_poses_are_rejected() {
    let text = to_json_string(&sample_episode()).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut bad = value.clone();
    bad["world_from_base_at_record"]["orientation"] = serde_json::json!([0.0, 0.0, 0.0, 2.0]);
    let err = from_json_str::<Episode>(&bad.to_string(), "ep.json").unwrap_err();
    assert!(err.to_string().contains("norm"), "{err}");
    // JSON has no NaN literal; the nearest hostile input is a huge exponent (→ inf).
    let bad = text.replacen("1.0,", "1e400,", 1);
    let err = from_json_str::<Episode>(&bad, "ep.json");
    assert!(err.is_err());
}

#[test]
fn unknown_fields_are_rejected() {
    let mut value = serde_json::to_value(sample_episode()).unwrap();
    value["speed"] = serde_json::json!(3);
    let err = from_json_str::<Episode>(&value.to_string(), "ep.json").unwrap_err();
    assert!(err.to_string().contains("unknown field"), "{err}");
}

#[test]
fn save_is_atomic_and_leaves_no_temporary_files() {
    let dir = std::env::temp_dir().join(format!("orcestra-plan-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("episode.json");
    save(&path, &sample_episode()).unwrap();
    let mut second = sample_episode();
    second.name = "second".into();
    save(&path, &second).unwrap();
    let back: Episode = load(&path).unwrap();
    assert_eq!(back.name, "second");
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "episode.json")
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // A value that cannot be written (NaN) fails and keeps the old file intact.
    let mut broken = sample_episode();
    broken.playback_rate = f64::NAN;
    let before = std::fs::read_to_string(&path).unwrap();
    let err = save(&path, &broken).unwrap_err();
    assert!(matches!(err, DocumentError::Serialize { .. }), "{err}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn rfc3339_formatting_is_correct() {
    assert_eq!(io::rfc3339_from_unix(0), "1970-01-01T00:00:00Z");
    assert_eq!(io::rfc3339_from_unix(951_782_400), "2000-02-29T00:00:00Z");
    assert_eq!(io::rfc3339_from_unix(1_797_084_000), "2026-12-12T14:00:00Z");
}

#[test]
fn report_is_valid_only_when_every_condition_passes() {
    let ok = ValidationReport::from_reasons(0.5, Condition::ALL.map(|c| (c, Vec::new())));
    assert!(ok.valid);
    let mut reasons = Condition::ALL.map(|c| (c, Vec::new()));
    reasons[5].1.push(RejectionReason::ContactRequested);
    let bad = ValidationReport::from_reasons(0.5, reasons);
    assert!(!bad.valid);
    assert!(!bad.condition(Condition::NoContact).unwrap().passed);
    assert!(bad.condition(Condition::Placed).unwrap().passed);
}

#[test]
fn floats_round_trip_exactly() {
    let mut episode = sample_episode();
    episode.waypoints = EpisodeWaypoints::Tcp(vec![TcpWaypoint {
        gripper: None,
        position: [1.9000000000000004, 0.1 + 0.2, -2.2250738585072014e-308],
        orientation: None,
        joints: None,
    }]);
    episode.q0 = vec![
        std::f64::consts::PI,
        1.0 / 3.0,
        5e-324,
        -0.0,
        123456.789e-3,
        0.123_456_789_012_345_67,
    ];
    let back: Episode = from_json_str(&to_json_string(&episode).unwrap(), "<test>").unwrap();
    assert_eq!(back, episode, "saved episodes must reload bit for bit");
}

#[test]
fn an_oversized_file_is_refused_without_reading_it_all() {
    let dir = std::env::temp_dir().join(format!("orcestra-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.json");
    // Sparse: no disk is written, the reader sees zeros past the limit.
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(io::MAX_DOCUMENT_BYTES + 10).unwrap();
    drop(file);
    let e = load::<Episode>(&path).unwrap_err();
    assert!(e.to_string().contains("larger than"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn saves_of_one_file_from_several_threads_never_mix() {
    let dir = std::env::temp_dir().join(format!("orcestra-race-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("episode.json");
    std::thread::scope(|scope| {
        for t in 0..4 {
            let path = path.clone();
            scope.spawn(move || {
                let mut e = sample_episode();
                e.name = format!("thread {t}");
                for _ in 0..25 {
                    save(&path, &e).unwrap();
                }
            });
        }
    });
    let e: Episode = load(&path).expect("whole, loadable file");
    assert!(e.name.starts_with("thread "));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_loaded_scene_finds_its_urdfs_and_meshes_next_to_the_scene_file() {
    let dir = std::env::temp_dir().join(format!("orcestra-paths-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("cell")).unwrap();
    let default = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/scenes/default.json"
    );
    let mut scene: Scene = load(std::path::Path::new(default)).unwrap();
    scene.robots[0].model = RobotModel::Custom {
        urdf: "robots/arm.urdf".into(),
        embodiment: Embodiment::Manipulator,
        tip_link: None,
    };
    scene.robots[1].model = RobotModel::Custom {
        urdf: "package://my_arm/urdf/arm.urdf".into(),
        embodiment: Embodiment::Manipulator,
        tip_link: None,
    };
    scene.objects[0].shape = ObjectShape::Mesh {
        path: "meshes/part.stl".into(),
        half_extents: [0.1, 0.1, 0.1],
    };
    let file = dir.join("cell/scene.json");
    save(&file, &scene).unwrap();
    let loaded = io::load_scene(&file).unwrap();
    let RobotModel::Custom { urdf, .. } = &loaded.robots[0].model else {
        panic!()
    };
    assert_eq!(
        std::path::Path::new(urdf),
        dir.join("cell/robots/arm.urdf"),
        "relative to the scene file"
    );
    let RobotModel::Custom { urdf, .. } = &loaded.robots[1].model else {
        panic!()
    };
    assert_eq!(urdf, "package://my_arm/urdf/arm.urdf", "URLs stay");
    let ObjectShape::Mesh { path, .. } = &loaded.objects[0].shape else {
        panic!()
    };
    assert_eq!(std::path::Path::new(path), dir.join("cell/meshes/part.stl"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Version 3 carries the tool and the gripper actions; versions 1 and 2 (no tool, no
/// actions) load migrated to 3 as tool-less episodes; a newer version is refused by name.
#[test]
fn episode_versions_one_and_two_load_as_three_and_four_is_refused() {
    let mut episode = sample_episode();
    episode.tool = Some(ToolModel::ParallelGripper85);
    if let EpisodeWaypoints::Tcp(w) = &mut episode.waypoints {
        w[0].gripper = Some(GripperAction::Grasp {
            object: "orange cube".into(),
        });
        w[1].gripper = Some(GripperAction::Release);
    }
    let text = to_json_string(&episode).unwrap();
    assert!(text.contains("\"tool\": \"parallel_gripper_85\""), "{text}");
    assert!(text.contains("\"action\": \"grasp\""), "{text}");
    let back: Episode = from_json_str(&text, "<v3>").unwrap();
    assert_eq!(back, episode);

    for old in [1, 2] {
        let mut value = serde_json::to_value(sample_episode()).unwrap();
        value["schema_version"] = serde_json::json!(old);
        value.as_object_mut().unwrap().remove("tool");
        let migrated: Episode = from_json_str(&value.to_string(), "<old>").unwrap();
        assert_eq!(migrated.schema_version, 3, "version {old} is migrated");
        assert_eq!(migrated.tool, None);
        assert_eq!(migrated.waypoints, sample_episode().waypoints);
    }
    let mut value = serde_json::to_value(&episode).unwrap();
    value["schema_version"] = serde_json::json!(4);
    let err = from_json_str::<Episode>(&value.to_string(), "future.json").unwrap_err();
    assert!(
        err.to_string()
            .contains("episode schema_version 4 is not supported"),
        "{err}"
    );
}
