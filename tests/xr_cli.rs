//! `orcestra xr` end to end on the real OpenXR runtime (Monado, null compositor, lavapipe),
//! one process per run: (d) no runtime, or a runtime whose Vulkan session cannot be made →
//! exit 2 with one sentence, no panic; bad input → exit 2; a refused script step → exit 1;
//! a script of operator steps through the XR frame loop → exit 0 with the stereo
//! screenshot; (e) a run under the Khronos core-validation layer reports no error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn runtime_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/xr/runtime/build.sh")
}

/// The runtime's environment (`build.sh --env`), built once; `None` (loudly) without
/// `../shared` outside CI.
fn runtime_env(config: &Path) -> Option<Vec<(String, String)>> {
    let build = runtime_script();
    if !build.exists() {
        assert!(
            std::env::var_os("CI").is_none(),
            "no OpenXR runtime at {} under CI",
            build.display()
        );
        eprintln!(
            "XR TEST SKIPPED: no OpenXR runtime source at {}",
            build.display()
        );
        return None;
    }
    let built = Command::new("sh").arg(&build).output().expect("build.sh");
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let out = Command::new("sh")
        .arg(&build)
        .arg("--env")
        .output()
        .expect("build.sh --env");
    let mut env: Vec<(String, String)> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.strip_prefix("export "))
        .flat_map(|rest| {
            rest.split_whitespace()
                .filter_map(|p| p.split_once('=').map(|(k, v)| (k.to_owned(), v.to_owned())))
                .collect::<Vec<_>>()
        })
        .collect();
    std::fs::create_dir_all(config).unwrap();
    env.push((
        "XDG_CONFIG_HOME".into(),
        config.to_string_lossy().into_owned(),
    ));
    Some(env)
}

fn orcestra(env: &[(String, String)], args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_orcestra"))
        .arg("xr")
        .args(args)
        .envs(env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .env("ORCESTRA_LOG", "warn")
        .output()
        .expect("running orcestra xr")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The one `orcestra:` error line, asserting there is exactly one and no panic.
fn one_sentence(o: &Output) -> String {
    let err = stderr(o);
    assert!(!err.contains("panicked"), "a panic:\n{err}");
    let lines: Vec<_> = err.lines().filter(|l| l.starts_with("orcestra:")).collect();
    assert_eq!(lines.len(), 1, "not one error sentence:\n{err}");
    lines[0].to_owned()
}

fn write_script(dir: &Path, name: &str, steps: serde_json::Value) -> PathBuf {
    let path = dir.join(name);
    let doc = serde_json::json!({"schema_version": 1, "steps": steps});
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

#[test]
fn orcestra_xr_on_a_real_runtime_and_without_one() {
    let dir = std::env::temp_dir().join(format!("orcestra-xr-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let Some(env) = runtime_env(&dir.join("config")) else {
        return;
    };

    // (d) No runtime at all.
    let mut none = env.clone();
    none.retain(|(k, _)| k != "XR_RUNTIME_JSON");
    none.push((
        "XR_RUNTIME_JSON".into(),
        dir.join("absent.json").to_string_lossy().into(),
    ));
    let o = orcestra(&none, &["--frames", "10"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let line = one_sentence(&o);
    assert!(line.contains("no OpenXR runtime"), "{line}");
    eprintln!("no runtime: {line}");

    // (d) A runtime whose Vulkan session cannot be made (no Vulkan driver).
    let mut no_vulkan = env.clone();
    no_vulkan.retain(|(k, _)| k != "VK_ICD_FILENAMES");
    no_vulkan.push((
        "VK_ICD_FILENAMES".into(),
        dir.join("no-icd.json").to_string_lossy().into(),
    ));
    let o = orcestra(&no_vulkan, &["--frames", "10"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let line = one_sentence(&o);
    assert!(
        line.contains("refused") && line.contains("Vulkan"),
        "{line}"
    );
    eprintln!("no Vulkan: {line}");

    // Bad input: an unknown mode, a step that makes no sense on a headset.
    let o = orcestra(&env, &["--mode", "ar"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(one_sentence(&o).contains("unknown mode"));
    let camera = write_script(
        &dir,
        "camera.json",
        serde_json::json!([
            {"camera": {"eye": [1.0, 1.0, 1.0], "target": [0.0, 0.0, 0.0]}}
        ]),
    );
    let o = orcestra(&env, &["--script", camera.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_sentence(&o).contains("makes no sense on the headset"));
    let typo = dir.join("typo.json");
    std::fs::write(&typo, r#"{"schema_version": 1, "steps": ["previwe"]}"#).unwrap();
    let o = orcestra(&env, &["--script", typo.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    one_sentence(&o);

    // A refused step: exit 1.
    let refused = write_script(&dir, "refused.json", serde_json::json!(["confirm"]));
    let o = orcestra(&env, &["--script", refused.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("script step 1 was refused"),
        "{}",
        stderr(&o)
    );

    // The desktop's script, performed through the XR frame loop, with the stereo screenshot.
    let shot = dir.join("eyes.png");
    let episode = dir.join("episode.json");
    let script = write_script(
        &dir,
        "teach.json",
        serde_json::json!([
            {"place": {"model": "ur3", "x": 0.45, "y": -0.25, "yaw": 0.0}},
            {"add_waypoint": [0.72, -0.20, 1.0]},
            {"add_waypoint": [0.70, -0.05, 0.95]},
            {"add_waypoint": [0.62, -0.25, 0.92]},
            "preview", "confirm", "wait_execution",
            {"save_episode": episode},
        ]),
    );
    let o = orcestra(
        &env,
        &[
            "--script",
            script.to_str().unwrap(),
            "--screenshot",
            shot.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let png = orcestra_render::RgbaImage::load_png(&shot).expect("the stereo screenshot");
    assert_eq!(png.width, 2 * 320, "two eyes side by side");
    assert!(orcestra_plan::io::load::<orcestra_plan::Episode>(&episode).is_ok());

    // The language path on the headset: a real gateway on loopback (its embedded
    // interpreter answers) gets the head's view at the size the VLM takes, its pinhole
    // camera in the scene and the command; the answer is validated, previewed, confirmed
    // and executed through the XR frame loop.
    let saved = dir.join("requests");
    let tokio = tokio::runtime::Runtime::new().unwrap();
    let gateway = tokio
        .block_on(orcestra_gateway::spawn_ephemeral(
            orcestra_gateway::GatewayConfig::default().with_save_dir(Some(saved.clone())),
        ))
        .expect("gateway on loopback");
    let url = gateway.url();
    let language = write_script(
        &dir,
        "language.json",
        serde_json::json!([
            {"command": "move the gripper to the orange cube, then to the black box"},
            "confirm",
            "wait_execution",
        ]),
    );
    let o = orcestra(
        &env,
        &["--script", language.to_str().unwrap(), "--gateway", &url],
    );
    tokio.block_on(gateway.shutdown()).unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let requests: Vec<PathBuf> = std::fs::read_dir(&saved)
        .expect("the gateway saved the request")
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(requests.len(), 1, "{requests:?}");
    let image = orcestra_render::RgbaImage::load_png(&requests[0].join("image.png"))
        .expect("the head's view as PNG");
    assert!(image.distinct_colours() > 30, "the head's view is blank");
    assert_eq!(
        orcestra_gateway::image_prep::target_size(
            image.width,
            image.height,
            orcestra_gateway::config::DEFAULT_MAX_IMAGE_PIXELS
        ),
        (image.width, image.height),
        "the view is sent at the size the VLM takes"
    );
    let scene: serde_json::Value =
        serde_json::from_slice(&std::fs::read(requests[0].join("scene.json")).unwrap()).unwrap();
    assert_eq!(scene["camera"]["image_size"]["width"], image.width);
    let head_z = scene["camera"]["world_from_camera"]["position"][2]
        .as_f64()
        .unwrap();
    assert!(
        head_z > 1.0,
        "the camera is the standing operator's head: z = {head_z}"
    );

    // (e) Under the Khronos core-validation layer: no error reported. In VR: Debian 12's
    // layer (1.0.20) does not know the FB passthrough layer's structure type and rejects
    // every MR frame (the MR path is checked on the runtime by xr_modes); the reference
    // space falls back to STAGE because the layer predates XR_EXT_local_floor.
    let report = dir.join("validation.txt");
    let mut validated = env.clone();
    validated.push((
        "XR_ENABLE_API_LAYERS".into(),
        "XR_APILAYER_LUNARG_core_validation".into(),
    ));
    validated.push(("XR_CORE_VALIDATION_EXPORT_TYPE".into(), "text".into()));
    validated.push((
        "XR_CORE_VALIDATION_FILE_NAME".into(),
        report.to_string_lossy().into(),
    ));
    let o = orcestra(&validated, &["--frames", "60", "--mode", "vr"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&report).unwrap_or_default();
    let all = format!(
        "{text}\n{}\n{}",
        stderr(&o),
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(
        std::path::Path::new(
            "/usr/lib/x86_64-linux-gnu/openxr/1/api_layers/libXrApiLayer_core_validation.so"
        )
        .exists(),
        "the core-validation layer is not installed (openxr-layer-corevalidation)"
    );
    assert!(
        all.contains("Core Validation"),
        "the core-validation layer did not load:\n{all}"
    );
    let errors: Vec<_> = all
        .lines()
        .filter(|l| l.contains("VUID") || l.to_lowercase().contains("validation error"))
        .collect();
    assert!(
        errors.is_empty(),
        "core validation reported:\n{}",
        errors.join("\n")
    );
    eprintln!(
        "core validation: {} lines of report, no errors",
        text.lines().count()
    );
}
