//! `orcestra render` end to end on Mesa's software Vulkan (lavapipe): the scene, a plan's
//! preview, a rejected plan's highlighted waypoints, an episode's replay; typed exit codes on
//! bad input. The checks look at the pictures: what is drawn lands where it projects. Also
//! `orcestra desktop` refusing unusable input before it opens a window.

use std::path::{Path, PathBuf};

mod common;
use common::{log, looks_like, orcestra, temp_dir};

use nalgebra::Point3;
use orcestra_render::{RgbaImage, ViewCamera, overlays::palette};

/// How many pixels within `r` of `at` look like `c`.
fn count_near(image: &RgbaImage, at: [f64; 2], r: i64, c: [f32; 3], tol: f32) -> usize {
    (-r..=r)
        .flat_map(|dy| (-r..=r).map(move |dx| (dx, dy)))
        .filter_map(|(dx, dy)| {
            let (x, y) = (at[0] as i64 + dx, at[1] as i64 + dy);
            (x >= 0 && y >= 0)
                .then(|| image.pixel(x as u32, y as u32))
                .flatten()
        })
        .filter(|p| looks_like(*p, c, tol))
        .count()
}

const EYE: [f64; 3] = [1.4, -1.1, 1.6];
const AT: [f64; 3] = [0.3, 0.25, 0.85];

fn camera_arg() -> String {
    format!(
        "{},{},{},{},{},{}",
        EYE[0], EYE[1], EYE[2], AT[0], AT[1], AT[2]
    )
}

fn camera() -> ViewCamera {
    ViewCamera::look_at(Point3::from(EYE), Point3::from(AT))
}

fn write_plan(dir: &Path, targets: &[[f64; 3]]) -> PathBuf {
    let plan = serde_json::json!({
        "schema_version": 1,
        "robot_id": "ur3",
        "source": {"type": "manual"},
        "motion": {"kind": "arm_tcp_path", "world_tcp_targets": targets
            .iter()
            .map(|t| serde_json::json!({"position": t}))
            .collect::<Vec<_>>()},
        "playback_rate": 0.5
    });
    let path = dir.join("plan.json");
    std::fs::write(&path, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    path
}

#[test]
fn a_rejected_plan_is_drawn_with_its_refused_waypoint_in_red() {
    let dir = temp_dir("rejected");
    // The UR3 stands at (0, 0.25, 0.75): the first target is reachable, the second 2 m off.
    let reachable = [0.25, 0.35, 1.0];
    let unreachable = [0.3, 2.3, 1.0];
    let plan = write_plan(&dir, &[reachable, unreachable]);
    let png = dir.join("rejected.png");
    let out = orcestra(&[
        "render",
        "--plan",
        plan.to_str().unwrap(),
        "--camera",
        &camera_arg(),
        "--size",
        "640x480",
        "--out",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", log(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["valid"], false, "{report}");
    let reasons = report["reasons"].to_string();
    assert!(reasons.contains("waypoint 2"), "{reasons}");
    let image = RgbaImage::load_png(&png).unwrap();
    assert_eq!((image.width, image.height), (640, 480));
    let ([x, y], _) = camera()
        .project(&Point3::from(reachable), (640, 480))
        .unwrap();
    assert!(
        count_near(&image, [x, y], 3, palette::WAYPOINT, 0.12) >= 8,
        "the accepted waypoint is a magenta marker at ({x:.0}, {y:.0})"
    );
    // The refused one is off to the side: its red marker where it projects, if in view.
    let wide = ViewCamera::look_at(Point3::new(0.3, -1.6, 2.4), Point3::new(0.3, 1.3, 0.9));
    let png_wide = dir.join("rejected_wide.png");
    let out = orcestra(&[
        "render",
        "--plan",
        plan.to_str().unwrap(),
        "--camera",
        "0.3,-1.6,2.4,0.3,1.3,0.9",
        "--size",
        "640x480",
        "--out",
        png_wide.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", log(&out));
    assert!(log(&out).contains("REJECTED"), "{}", log(&out));
    let image = RgbaImage::load_png(&png_wide).unwrap();
    let ([x, y], _) = wide
        .project(&Point3::from(unreachable), (640, 480))
        .unwrap();
    assert!(
        count_near(&image, [x, y], 3, palette::REJECTED, 0.12) >= 8,
        "the refused waypoint is red at ({x:.0}, {y:.0})"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_valid_plan_and_an_episode_replay_draw_their_previews() {
    let dir = temp_dir("preview");
    let targets = [[0.25, 0.35, 1.0], [0.35, 0.15, 0.95], [0.2, 0.05, 1.05]];
    let plan = write_plan(&dir, &targets);
    let png = dir.join("plan.png");
    let out = orcestra(&[
        "render",
        "--plan",
        plan.to_str().unwrap(),
        "--camera",
        &camera_arg(),
        "--size",
        "640x480",
        "--out",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", log(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["valid"], true, "{report}");
    assert!(
        report["translucent"].as_u64().unwrap() > 0,
        "ghosts: {report}"
    );
    let image = RgbaImage::load_png(&png).unwrap();
    let visible = targets
        .iter()
        .filter(|t| {
            let ([x, y], _) = camera().project(&Point3::from(**t), (640, 480)).unwrap();
            count_near(&image, [x, y], 3, palette::WAYPOINT, 0.12) >= 5
        })
        .count();
    assert!(visible >= 2, "{visible} of 3 waypoint markers visible");

    // Teach an episode, then draw its replay with the robot elsewhere.
    let episode = dir.join("e.json");
    let out = orcestra(&[
        "teach",
        "--robot",
        "ur3",
        "--robot-id",
        "ur3",
        "--at",
        "0,0.25,0",
        "--waypoints",
        "0.25,0.35,1.0;0.35,0.15,0.95",
        "--out",
        episode.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", log(&out));
    let png = dir.join("episode.png");
    let out = orcestra(&[
        "render",
        "--episode",
        episode.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
        "--size",
        "320x200",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", log(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["valid"], true, "{report}");
    assert!(report["drawn"].as_str().unwrap().contains("episode"));
    assert!(RgbaImage::load_png(&png).unwrap().distinct_colours() > 30);
    // Moved along the table and turned, the replay is drawn relative to the new base pose.
    let out = orcestra(&[
        "render",
        "--episode",
        episode.to_str().unwrap(),
        "--at",
        "0.1,0.15,0.4",
        "--out",
        png.to_str().unwrap(),
        "--size",
        "320x200",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", log(&out));
    let moved: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(moved["valid"], true, "{moved}");
    let out = orcestra(&[
        "render",
        "--episode",
        episode.to_str().unwrap(),
        "--at",
        "0,0",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "--at needs x,y,yaw: {}",
        log(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_render_input_is_refused_with_exit_code_2() {
    let dir = temp_dir("bad");
    let png = dir.join("x.png");
    let png = png.to_str().unwrap();
    for args in [
        vec!["render", "--out", png, "--size", "0x10"],
        vec!["render", "--out", png, "--size", "wide"],
        vec!["render", "--out", png, "--size", "16000x16000"],
        vec!["render", "--out", png, "--camera", "1,2,3"],
        vec!["render", "--out", png, "--camera", "1,1,1,1,1,1"],
        vec!["render", "--out", png, "--camera", "NaN,0,1,0,0,0"],
        vec!["render", "--out", png, "--scene", "/nonexistent/scene.json"],
        vec!["render", "--out", png, "--plan", "Cargo.toml"],
    ] {
        let out = orcestra(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", log(&out));
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("orcestra:")
                || String::from_utf8_lossy(&out.stderr).contains("error:"),
            "{args:?} says why: {}",
            log(&out)
        );
    }
    assert!(!Path::new(png).exists(), "nothing written on bad input");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_desktop_input_is_refused_before_a_window_opens() {
    let dir = temp_dir("desktop-bad");
    let script = dir.join("script.json");
    std::fs::write(&script, r#"{"schema_version": 1, "steps": ["explode"]}"#).unwrap();
    for (args, says) in [
        (
            vec!["desktop", "--script", script.to_str().unwrap()],
            "script.json:1:",
        ),
        (vec!["desktop", "--gateway", "ftp://nowhere"], "gateway"),
        (
            vec!["desktop", "--scene", "/nonexistent/scene.json"],
            "scene",
        ),
    ] {
        // No DISPLAY: these must fail on their input, not on the missing window.
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_orcestra"))
            .args(&args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", log(&out));
        assert!(log(&out).contains(says), "{args:?}: {}", log(&out));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
