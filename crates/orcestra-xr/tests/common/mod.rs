//! The real OpenXR runtime for the XR tests: Monado 25 built once by
//! `../shared/xr/runtime/build.sh` (cached outside the repository), its environment set in
//! this test process before the first OpenXR call. Each test file is its own process (one
//! `XrInstance` per process at a time) with one test function.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The shared runtime folder beside the checkout.
pub fn runtime_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/xr/runtime")
}

/// Builds (once) and configures the runtime; `None` (said loudly) where `../shared` is
/// absent outside CI; under CI a missing runtime fails the test.
pub fn setup_runtime(remote: bool) -> Option<()> {
    let build = runtime_dir().join("build.sh");
    if !build.exists() {
        let msg = format!(
            "XR TEST SKIPPED: no OpenXR runtime source at {} (../shared is missing)",
            build.display()
        );
        if std::env::var_os("CI").is_some() {
            panic!("{msg}; under CI the XR tests must run");
        }
        eprintln!("{msg}");
        return None;
    }
    let out = Command::new("sh")
        .arg(&build)
        .output()
        .expect("running the runtime's build.sh");
    assert!(
        out.status.success(),
        "building the OpenXR runtime failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let env = Command::new("sh")
        .arg(&build)
        .arg("--env")
        .output()
        .expect("build.sh --env");
    let text = String::from_utf8_lossy(&env.stdout).into_owned();
    let config = std::env::temp_dir().join(format!("orcestra-xr-test-{}", std::process::id()));
    std::fs::create_dir_all(&config).expect("a config folder");
    for line in text.lines() {
        let Some(rest) = line.strip_prefix("export ") else {
            continue;
        };
        for pair in rest.split_whitespace() {
            if let Some((k, v)) = pair.split_once('=') {
                // SAFETY: set before any thread of this test process reads the environment.
                unsafe { std::env::set_var(k, v) };
            }
        }
    }
    // SAFETY: as above.
    unsafe {
        std::env::set_var("XDG_CONFIG_HOME", &config);
        if remote {
            std::env::remove_var("SIMULATED_ENABLE");
            std::env::set_var("P_OVERRIDE_ACTIVE_CONFIG", "remote");
        }
    }
    Some(())
}

/// The manifest path build.sh prints.
pub fn manifest() -> PathBuf {
    let out = Command::new("sh")
        .arg(runtime_dir().join("build.sh"))
        .output()
        .expect("build.sh");
    PathBuf::from(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .last()
            .unwrap_or("")
            .trim(),
    )
}

pub mod remote;

/// The runtime with the remote driver on `port` (head and controllers scripted over TCP).
pub fn setup_runtime_remote(port: u16) -> Option<()> {
    setup_runtime(true)?;
    let config = PathBuf::from(std::env::var_os("XDG_CONFIG_HOME").expect("set by setup"));
    std::fs::create_dir_all(config.join("monado")).unwrap();
    std::fs::write(
        config.join("monado/config_v0.json"),
        format!(r#"{{"active":"remote","remote":{{"version":0,"port":{port},"view_count":2}}}}"#),
    )
    .unwrap();
    Some(())
}

/// The XR tests' app options: the default scene in VR, the twin at full speed.
pub fn options(
    surfaces: Box<dyn orcestra_xr::surfaces::SurfaceSource>,
    episodes_dir: Option<PathBuf>,
) -> orcestra_xr::XrOptions {
    orcestra_xr::XrOptions {
        scene: orcestra_plan::default_scene(),
        scene_dir: None,
        mode: orcestra_xr::Mode::Vr,
        gateway: None,
        api_layers: Vec::new(),
        surfaces,
        fast_playback: true,
        episodes_dir,
    }
}
