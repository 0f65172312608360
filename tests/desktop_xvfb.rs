//! The desktop window for real: under Xvfb, `orcestra desktop --script FILE` places a UR3,
//! teaches three waypoints, previews, confirms, waits for the execution on the twin and
//! writes a screenshot (rendered to a texture and read back). The test checks the exit
//! status (no script failure, no error state) and the picture: the placed robot and the
//! waypoint markers where they project.
//!
//! With `DISPLAY` unset the test starts `Xvfb` itself. Without Xvfb it fails — loudly under
//! CI (`cargo xtask test` installs `xvfb` and Mesa's Vulkan driver as root).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use nalgebra::Point3;
use orcestra_desktop::orbit::OrbitCamera;
use orcestra_render::RgbaImage;

mod common;
use common::looks_like;

const INSTALL: &str = "apt-get install -y xvfb mesa-vulkan-drivers libvulkan1 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0";

/// An Xvfb this test started. Stopped with SIGTERM so that it removes its lock file and
/// socket (SIGKILL leaves them behind), SIGKILL only when it does not go.
struct Xvfb(Option<Child>);

impl Drop for Xvfb {
    fn drop(&mut self) {
        let Some(c) = self.0.as_mut() else { return };
        if let Ok(pid) = i32::try_from(c.id()) {
            // SAFETY: signalling our own child process.
            unsafe {
                libc::kill(pid, libc::SIGTERM);
            }
        }
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(3) {
            if let Ok(Some(_)) = c.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = c.kill();
        let _ = c.wait();
    }
}

fn which(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join(program).is_file()))
}

/// Serialises the choice of a display number between the tests of this binary.
static STARTING_XVFB: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A display: the caller's, or an Xvfb started here.
fn display() -> (String, Xvfb) {
    let _one_at_a_time = STARTING_XVFB
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Ok(d) = std::env::var("DISPLAY")
        && !d.is_empty()
    {
        return (d, Xvfb(None));
    }
    if !which("Xvfb") {
        if std::env::var_os("CI").is_some() {
            panic!("CI: the desktop test needs Xvfb and it is missing: {INSTALL}");
        }
        panic!("the desktop test needs a display: set DISPLAY or install Xvfb ({INSTALL})");
    }
    // Xvfb picks a free display number itself (`-displayfd`: it skips displays in use and
    // takes over stale lock files) and writes it on stdout once it accepts connections.
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1280x800x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("starting Xvfb: {e}"));
    let stdout = child.stdout.take().expect("piped stdout");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = std::io::BufRead::read_line(&mut std::io::BufReader::new(stdout), &mut line);
        let _ = tx.send(line);
    });
    let line = match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(line) => line,
        Err(_) => {
            let _ = child.kill();
            panic!("Xvfb did not report a display within 20 s");
        }
    };
    let n: u32 = line.trim().parse().unwrap_or_else(|_| {
        let status = child.try_wait().ok().flatten();
        panic!(
            "Xvfb reported no display number (`{}`, exit {status:?})",
            line.trim()
        )
    });
    let display = format!(":{n}");
    (display, Xvfb(Some(child)))
}

fn scene_path() -> PathBuf {
    // The frozen copy of the default scene the render crate's reference pictures use.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/orcestra-render/tests/reference/reference_scene.json")
}

/// Runs `orcestra desktop --script` with `steps` (plus `extra` arguments) on `display` and
/// returns its exit status and log.
fn run_script(
    display: &str,
    dir: &Path,
    steps: serde_json::Value,
    extra: &[&str],
) -> (std::process::ExitStatus, String) {
    let script = serde_json::json!({"schema_version": 1, "steps": steps});
    let script_path = dir.join("script.json");
    std::fs::write(&script_path, serde_json::to_string_pretty(&script).unwrap()).unwrap();
    let xdg = dir.join("xdg");
    std::fs::create_dir_all(&xdg).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&xdg, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_orcestra"))
        .arg("desktop")
        .arg("--scene")
        .arg(scene_path())
        .arg("--script")
        .arg(&script_path)
        .args(extra)
        .env("DISPLAY", display)
        .env("XDG_RUNTIME_DIR", &xdg)
        .env("WAYLAND_DISPLAY", "")
        .env("NO_COLOR", "1")
        .env(
            "ORCESTRA_LOG",
            "info,wgpu_core=warn,wgpu_hal=warn,naga=warn",
        )
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start orcestra desktop");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(600) {
            let _ = child.kill();
            panic!("orcestra desktop did not finish its script in 600 s");
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    let out = child.wait_with_output().unwrap();
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (status, log)
}

#[test]
fn script_places_teaches_previews_executes_and_screenshots() {
    let (display, _xvfb) = display();
    let dir = std::env::temp_dir().join(format!("orcestra-desktop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("shot.png");
    let base = [0.45, -0.25];
    let waypoints = [[0.72, -0.20, 1.0], [0.70, -0.05, 0.95], [0.62, -0.25, 0.92]];
    let eye = [1.55, -1.25, 1.55];
    let target = [0.42, -0.22, 0.85];
    let steps = serde_json::json!([
        {"place": {"model": "ur3", "x": base[0], "y": base[1], "yaw": 0.0}},
        {"add_waypoint": waypoints[0]},
        {"add_waypoint": waypoints[1]},
        {"add_waypoint": waypoints[2]},
        "preview",
        "confirm",
        "wait_execution",
        {"camera": {"eye": eye, "target": target}},
        {"screenshot": shot},
    ]);
    let (status, log) = run_script(&display, &dir, steps, &[]);
    assert!(
        status.success(),
        "orcestra desktop failed ({status}):\n{log}"
    );
    assert!(
        log.contains("execution done"),
        "the execution did not complete:\n{log}"
    );
    let image = RgbaImage::load_png(&shot).unwrap_or_else(|e| panic!("screenshot: {e}\n{log}"));
    let size = (image.width, image.height);
    let camera = OrbitCamera::looking(Point3::from(eye), Point3::from(target)).view();
    // The placed UR3: its base cylinder just above the table top.
    let ur3 = [[0.78, 0.79, 0.8], [0.33, 0.62, 0.86]];
    let anchor = Point3::new(base[0], base[1], 0.75 + 0.04);
    let ([x, y], _) = camera.project(&anchor, size).expect("base in view");
    let near: Vec<[u8; 4]> = (-2..=2)
        .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
        .filter_map(|(dx, dy)| image.pixel((x as i64 + dx) as u32, (y as i64 + dy) as u32))
        .collect();
    let robot_px = near
        .iter()
        .filter(|p| ur3.iter().any(|c| looks_like(**p, *c, 0.1)))
        .count();
    assert!(
        robot_px >= 10,
        "the placed UR3 is not visible at ({x:.0}, {y:.0}): {near:?}"
    );
    let magenta = orcestra_render::overlays::palette::WAYPOINT;
    let visible = waypoints
        .iter()
        .filter(|w| {
            let ([x, y], _) = camera
                .project(&Point3::from(**w), size)
                .expect("waypoint in view");
            image
                .pixel(x as u32, y as u32)
                .is_some_and(|p| looks_like(p, magenta, 0.12))
        })
        .count();
    assert!(
        visible >= 2,
        "only {visible} of 3 waypoint markers visible in the screenshot"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_language_path_goes_through_a_gateway_with_the_view_and_its_camera() {
    let (display, _xvfb) = display();
    let dir = std::env::temp_dir().join(format!("orcestra-desktop-gw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("requests");
    let runtime = tokio::runtime::Runtime::new().unwrap();
    // A real gateway on loopback (no VLM configured: its embedded interpreter answers), which
    // keeps every request it gets.
    let gateway = runtime
        .block_on(orcestra_gateway::spawn_ephemeral(
            orcestra_gateway::GatewayConfig::default().with_save_dir(Some(saved.clone())),
        ))
        .expect("gateway on loopback");
    let url = gateway.url();
    let shot = dir.join("language.png");
    let steps = serde_json::json!([
        {"camera": {"eye": [1.3, -1.0, 1.6], "target": [0.3, 0.3, 0.8]}},
        {"command": "move the gripper to the orange cube, then to the black box"},
        "confirm",
        "wait_execution",
        {"screenshot": shot},
    ]);
    let (status, log) = run_script(&display, &dir, steps, &["--gateway", &url]);
    runtime.block_on(gateway.shutdown()).unwrap();
    assert!(
        status.success(),
        "orcestra desktop failed ({status}):\n{log}"
    );
    assert!(log.contains("execution done"), "not executed:\n{log}");
    assert!(
        log.contains("language command sent to the gateway"),
        "the command did not go to the gateway:\n{log}"
    );
    // The gateway got the rendered view and a scene whose camera is that view's.
    let requests: Vec<PathBuf> = std::fs::read_dir(&saved)
        .expect("the gateway saved the request")
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(requests.len(), 1, "{requests:?}");
    let request = &requests[0];
    let image = RgbaImage::load_png(&request.join("image.png")).expect("the view as PNG");
    assert!(image.distinct_colours() > 30, "the view is not blank");
    assert_eq!(
        orcestra_gateway::image_prep::target_size(
            image.width,
            image.height,
            orcestra_gateway::config::DEFAULT_MAX_IMAGE_PIXELS
        ),
        (image.width, image.height),
        "the view is sent at the size the VLM takes: nothing to resample"
    );
    let scene: serde_json::Value =
        serde_json::from_slice(&std::fs::read(request.join("scene.json")).unwrap()).unwrap();
    let camera = &scene["camera"];
    assert_eq!(camera["image_size"]["width"], image.width, "{camera}");
    assert_eq!(camera["image_size"]["height"], image.height, "{camera}");
    let eye = &camera["world_from_camera"]["position"];
    assert!(
        (eye[0].as_f64().unwrap() - 1.3).abs() < 1e-6,
        "the camera is the window's view: {camera}"
    );
    assert!(
        std::fs::read_to_string(request.join("command.txt"))
            .unwrap()
            .contains("orange cube")
    );
    assert!(request.join("response.json").is_file());
    assert!(RgbaImage::load_png(&shot).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}
