//! The `orcestra` binary end to end: outputs, exit codes (0 ok / 1 rejected / 2 unusable
//! input) and error messages on bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{code, distance, orcestra, stdout_json, temp_dir};

fn vendor_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("ORCESTRA_VENDOR_ROBOTS") {
        return PathBuf::from(dir);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "ORCESTRA_VENDOR_ROBOTS must be set under CI"
    );
    let fallback = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/robots");
    assert!(
        fallback.is_dir(),
        "set ORCESTRA_VENDOR_ROBOTS to ../shared/robots"
    );
    fallback
}

#[test]
fn fk_of_our_ur3_equals_fk_of_the_vendor_ur3() {
    let joints = "0.3,-1.2,1.4,-0.5,1.1,2.0";
    let ours = orcestra(&[
        "fk",
        "--urdf",
        "assets/robots/ur3.urdf",
        "--joints",
        joints,
        "--link",
        "tool0",
    ]);
    assert_eq!(code(&ours), 0, "{}", String::from_utf8_lossy(&ours.stderr));
    let vendor_urdf = vendor_dir().join("ur_description/urdf/ur3.urdf");
    let vendor = orcestra(&[
        "fk",
        "--urdf",
        vendor_urdf.to_str().unwrap(),
        "--package-path",
        vendor_dir().to_str().unwrap(),
        "--joints",
        joints,
        "--link",
        "tool0",
    ]);
    assert_eq!(
        code(&vendor),
        0,
        "{}",
        String::from_utf8_lossy(&vendor.stderr)
    );
    let (a, b) = (stdout_json(&ours), stdout_json(&vendor));
    assert_eq!(a["link"], "tool0");
    for i in 0..3 {
        let d = a["position"][i].as_f64().unwrap() - b["position"][i].as_f64().unwrap();
        assert!(d.abs() < 1e-9, "position {i} differs by {d}");
    }
}

#[test]
fn fk_lists_joints_and_rejects_bad_vectors() {
    let out = orcestra(&[
        "fk",
        "--urdf",
        "assets/robots/kr600_fortec.urdf",
        "--list-joints",
    ]);
    assert_eq!(code(&out), 0);
    let joints = stdout_json(&out);
    assert_eq!(joints.as_array().unwrap().len(), 6);
    assert_eq!(joints[0]["name"], "joint_1");

    for (joints, needle) in [
        ("0,0,0", "expected 6 joint values"),
        ("0,0,nan,0,0,0", "not finite"),
        ("0,0,x,0,0,0", "not a number"),
        ("0,0,9,0,0,0", "outside its limits"),
    ] {
        let out = orcestra(&["fk", "--urdf", "assets/robots/ur3.urdf", "--joints", joints]);
        assert_eq!(code(&out), 2, "{joints}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{joints}: {err}");
    }
    let out = orcestra(&[
        "fk",
        "--urdf",
        "assets/robots/ur3.urdf",
        "--joints",
        "0,0,0,0,0,0",
        "--link",
        "nope",
    ]);
    assert_eq!(code(&out), 2);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown link `nope`"));
    let out = orcestra(&["fk", "--urdf", "/nonexistent.urdf", "--list-joints"]);
    assert_eq!(code(&out), 2);
}

#[test]
fn ik_solves_round_trips_and_types_its_failures() {
    let fk = orcestra(&[
        "fk",
        "--urdf",
        "assets/robots/ur3.urdf",
        "--joints",
        "0.4,-1.0,1.2,-1.5,-1.2,0.3",
        "--link",
        "tool0",
    ]);
    let pose = stdout_json(&fk);
    let values: Vec<String> = pose["position"]
        .as_array()
        .unwrap()
        .iter()
        .chain(pose["orientation"].as_array().unwrap())
        .map(|v| v.to_string())
        .collect();
    let out = orcestra(&["ik", "--robot", "ur3", "--pose", &values.join(",")]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let solved = stdout_json(&out);
    assert_eq!(solved["joints"].as_array().unwrap().len(), 6);
    assert!(solved["position_error_m"].as_f64().unwrap() < 1e-9);

    let out = orcestra(&["ik", "--robot", "ur3", "--pose", "2,0,0.2,1,0,0,0"]);
    assert_eq!(code(&out), 1);
    assert_eq!(stdout_json(&out)["error"], "unreachable");

    for (args, needle) in [
        (
            vec!["ik", "--robot", "ur5", "--pose", "0.3,0,0.2,1,0,0,0"],
            "unknown robot",
        ),
        (
            vec!["ik", "--robot", "ur3", "--pose", "0.3,0,0.2"],
            "needs 7 values",
        ),
        (
            vec!["ik", "--robot", "ur3", "--pose", "0.3,0,0.2,2,0,0,0"],
            "norm",
        ),
        (
            vec![
                "ik",
                "--robot",
                "ur3",
                "--pose",
                "0.3,0,0.2,1,0,0,0",
                "--seed",
                "0,0",
            ],
            "expected 6",
        ),
    ] {
        let out = orcestra(&args);
        assert_eq!(code(&out), 2, "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(needle),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let out = orcestra(&[
        "ik",
        "--robot",
        "kr600_fortec",
        "--pose",
        "2.0,0.3,1.2",
        "--position-only",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stdout));
    let out = orcestra(&[
        "ik",
        "--robot",
        "g1_left_arm",
        "--pose",
        "0.25,0.25,0.1",
        "--position-only",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stdout));
}

#[test]
fn teach_check_show_and_hostile_episodes() {
    let dir = temp_dir("teach");
    let file = dir.join("ur3.json");
    let out = orcestra(&[
        "teach",
        "--robot",
        "ur3",
        "--at",
        "0,0.25,0",
        "--waypoints",
        "0.3,0.2,0.9;0.25,0.05,0.85;0.3,-0.05,0.95",
        "--out",
        file.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let summary = stdout_json(&out);
    assert_eq!(summary["waypoints"], 3);
    assert!(summary["samples"].as_u64().unwrap() > 50);
    assert!(summary["duration_s"].as_f64().unwrap() > 0.0);
    assert!(summary["peak_joint_speed_rad_s"].as_f64().unwrap() > 0.0);

    let check = orcestra(&["episode", "check", file.to_str().unwrap()]);
    assert_eq!(
        code(&check),
        0,
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let show = orcestra(&["episode", "show", file.to_str().unwrap()]);
    assert_eq!(code(&show), 0);
    assert!(String::from_utf8_lossy(&show.stdout).contains("3 TCP targets"));

    // An unreachable waypoint is a rejected task (exit 1) naming the waypoint (counted from
    // 1, as the operator sees them): validated against the scene like the desktop's teaching.
    let out = orcestra(&[
        "teach",
        "--robot",
        "ur3",
        "--at",
        "0,0.25,0",
        "--waypoints",
        "0.3,0.2,0.9;3,3,3",
        "--out",
        dir.join("far.json").to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 1);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("waypoint 2 is"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !dir.join("far.json").exists(),
        "a rejected teach writes nothing"
    );

    let text = std::fs::read_to_string(&file).unwrap();
    let hostile = [
        (
            "version.json",
            text.replace("\"schema_version\": 3", "\"schema_version\": 7"),
            2,
            "schema_version 7",
        ),
        (
            "syntax.json",
            text.replacen('{', "{,", 1),
            2,
            "syntax.json:1:",
        ),
        (
            "model.json",
            text.replace("\"model\": \"ur3\"", "\"model\": \"scout_v2\""),
            1,
            "embodiment",
        ),
        (
            "q0.json",
            text.replace("\"q0\": [", "\"q0\": [0.1,"),
            1,
            "q0",
        ),
        (
            "rate.json",
            text.replace("\"playback_rate\": 0.5", "\"playback_rate\": 3.0"),
            1,
            "playback rate",
        ),
    ];
    for (name, content, expected, needle) in hostile {
        let path = dir.join(name);
        std::fs::write(&path, content).unwrap();
        let out = orcestra(&["episode", "check", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(code(&out), expected, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn schema_prints_every_format() {
    let out = orcestra(&["schema"]);
    assert_eq!(code(&out), 0);
    let all = stdout_json(&out);
    for name in [
        "scene",
        "episode",
        "vlm_response",
        "metric_plan",
        "validation_report",
    ] {
        assert!(all.get(name).is_some(), "{name}");
    }
    let out = orcestra(&["schema", "nope"]);
    assert_eq!(code(&out), 2);
}

#[test]
fn demo_teaches_saves_reloads_and_repositions() {
    let dir = temp_dir("demo");
    let out = orcestra(&["demo", "--out", dir.to_str().unwrap(), "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let all = stdout_json(&out);
    let rows = all["episodes"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let runs = all["twin_runs"].as_array().unwrap();
    assert_eq!(
        runs.len(),
        8,
        "2 arm replays, a Scout route, 2 Fig. 3 runs, a G1 reach, a relocation per arm"
    );
    // Each arm's relocation moved its object within 2 cm of where the plan put it.
    for (robot, label) in [("ur3", "orange cube"), ("kr600", "blue crate")] {
        let run = runs
            .iter()
            .find(|r| r["robot"] == robot && r["objects_moved"].is_array())
            .unwrap_or_else(|| panic!("a relocation by {robot}"));
        let moved = &run["objects_moved"][0];
        assert_eq!(moved["label"], label, "{run}");
        let error = distance(&moved["final_position"], &moved["planned_position"]);
        assert!(error < 0.02, "{label} ended {error} m from the plan: {run}");
    }
    for run in runs {
        assert_eq!(run["completed"], true, "{run}");
        if let Some(rms) = run["tcp_rms_mm"].as_f64() {
            assert!(rms <= 1.0, "TCP tracking within 1 mm RMS: {run}");
        }
    }
    let scout = runs.iter().find(|r| r["robot"] == "scout").unwrap();
    assert!(
        scout["goal_distance_m"].as_f64().unwrap() <= 0.05,
        "{scout}"
    );
    let g1 = runs.iter().find(|r| r["robot"] == "g1").unwrap();
    assert!(g1["balance_margin_m"].as_f64().unwrap() > 0.0, "{g1}");
    for row in rows {
        assert_eq!(row["reloaded"], true, "{row}");
        assert!(
            row["replay_tcp_offset_error_m"].as_f64().unwrap() < 1e-9,
            "{row}"
        );
        let file = PathBuf::from(row["episode"].as_str().unwrap());
        assert!(file.is_file());
    }
    // A preview picture of every plan next to the episodes (needs Mesa's Vulkan driver,
    // which `cargo xtask test` installs).
    assert!(
        all["preview_pictures_skipped"].is_null(),
        "preview pictures were skipped: {} (apt-get install -y mesa-vulkan-drivers libvulkan1)",
        all["preview_pictures_skipped"]
    );
    let pictures = all["preview_pictures"].as_array().unwrap();
    assert_eq!(pictures.len(), 8, "{pictures:?}");
    for p in pictures {
        let p = PathBuf::from(p.as_str().unwrap());
        assert_eq!(p.parent(), Some(dir.as_path()), "next to the episodes");
        let image = orcestra_render::RgbaImage::load_png(&p).unwrap();
        assert!(image.distinct_colours() > 50, "{} looks blank", p.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_executes_only_with_confirm_and_explains_rejections() {
    let command = "move the gripper to the orange cube, then to the black box";
    let out = orcestra(&["plan", "--command", command, "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let dry = stdout_json(&out);
    assert_eq!(dry["executed"], false);
    assert_eq!(dry["report"]["valid"], true);
    assert!(
        dry["preview"]["joint_trajectory"]["points"]
            .as_array()
            .unwrap()
            .len()
            > 10
    );
    assert_eq!(dry["response"]["groundings"].as_array().unwrap().len(), 2);

    let out = orcestra(&["plan", "--command", command, "--confirm", "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let run = stdout_json(&out);
    assert_eq!(run["executed"], true);
    assert_eq!(run["execution"]["outcome"]["status"], "completed");

    let out = orcestra(&["plan", "--command", "fly the kettle to the moon"]);
    assert_eq!(code(&out), 1);
    assert!(String::from_utf8_lossy(&out.stderr).contains("not understood"));
    // Contact is requested: rejected with its reason, never executed even with --confirm.
    let out = orcestra(&[
        "plan",
        "--command",
        "push the orange cube",
        "--confirm",
        "--json",
    ]);
    assert_eq!(code(&out), 1, "{}", String::from_utf8_lossy(&out.stdout));
    let pushed = stdout_json(&out);
    assert_eq!(pushed["executed"], false);
    assert!(pushed["report"].to_string().contains("contact_requested"));
}

#[test]
fn validate_reports_every_condition_with_exit_codes() {
    let dir = temp_dir("validate");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.json");
    let out = orcestra(&[
        "plan",
        "--command",
        "move the gripper to the orange cube",
        "--json",
    ]);
    let response = stdout_json(&out)["response"].clone();
    let good = dir.join("good.json");
    std::fs::write(&good, serde_json::to_string(&response).unwrap()).unwrap();
    let out = orcestra(&[
        "validate",
        "--scene",
        scene.to_str().unwrap(),
        "--response",
        good.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(stdout_json(&out)["conditions"].as_array().unwrap().len(), 6);

    // τ above the grounding's κ: rejected with low_confidence (exit 1).
    let out = orcestra(&[
        "validate",
        "--scene",
        scene.to_str().unwrap(),
        "--response",
        good.to_str().unwrap(),
        "--tau",
        "0.99",
        "--json",
    ]);
    assert_eq!(code(&out), 1);
    assert!(stdout_json(&out).to_string().contains("low_confidence"));

    let mut babble = response.clone();
    babble["plan"]["target_robot"] = serde_json::json!("r2d2");
    let bad = dir.join("babble.json");
    std::fs::write(&bad, babble.to_string()).unwrap();
    let out = orcestra(&[
        "validate",
        "--scene",
        scene.to_str().unwrap(),
        "--response",
        bad.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code(&out), 1);
    assert!(stdout_json(&out).to_string().contains("not_placed"));

    let broken = dir.join("broken.json");
    std::fs::write(&broken, "{\"schema_version\": 1, \"intent\": 3}").unwrap();
    let out = orcestra(&[
        "validate",
        "--scene",
        scene.to_str().unwrap(),
        "--response",
        broken.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 2);
    assert!(String::from_utf8_lossy(&out.stderr).contains("broken.json:1:"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn replay_runs_on_the_twin_and_refuses_bad_input() {
    let dir = temp_dir("replay");
    let file = dir.join("ur3.json");
    let out = orcestra(&[
        "teach",
        "--robot",
        "ur3",
        "--at",
        "0,0.25,0",
        "--waypoints",
        "0.3,0.2,0.9;0.25,0.05,0.85",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let out = orcestra(&[
        "replay",
        file.to_str().unwrap(),
        "--at",
        "0.05,0.15,0.3",
        "--json",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let report = stdout_json(&out);
    assert_eq!(report["outcome"]["status"], "completed");
    assert!(report["tracking"]["tcp_rms_m"].as_f64().unwrap() < 1e-3);
    // Off every surface: a typed failure, no panic.
    let out = orcestra(&["replay", file.to_str().unwrap(), "--robot", "nobody"]);
    assert_eq!(code(&out), 1);
    assert!(String::from_utf8_lossy(&out.stderr).contains("nobody"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_goes_through_the_gateway_end_to_end() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let mut server = Command::new(env!("CARGO_BIN_EXE_orcestra"))
        .args(["gateway", "--bind", &addr])
        .env_remove("ORCESTRA_VLM_URL")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start the gateway");
    let url = format!("http://{addr}");
    let mut out = None;
    for _ in 0..100 {
        let o = orcestra(&[
            "plan",
            "--gateway",
            &url,
            "--command",
            "move the gripper to the orange cube, then to the black box",
            "--json",
        ]);
        if code(&o) == 0 {
            out = Some(o);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = server.kill();
    let _ = server.wait();
    let out = out.expect("the gateway answered");
    let plan = stdout_json(&out);
    assert_eq!(plan["report"]["valid"], true);
    assert_eq!(
        plan["response"]["diagnostics"]["source"],
        "embedded_interpreter"
    );
    assert_eq!(plan["executed"], false);
}
