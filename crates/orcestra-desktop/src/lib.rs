//! orcestra's desktop debug window (`orcestra desktop`): the operator workflow of the
//! headset — placement ghost, robot control, teaching, preview, confirm, execution on the
//! physics twin, the language path, episodes — on winit + wgpu + egui, drawn by
//! `orcestra-render`.
//!
//! The workflow itself is [`orcestra_operator::AppState`], shared with the headset: this
//! crate only turns mouse, keyboard and egui panels into its methods, orbits the camera
//! ([`orbit`]), runs scripts of operator steps for tests under Xvfb ([`script`]) and
//! carries language commands to a gateway when one is set ([`language`]).

mod gfx;
pub mod language;
pub mod orbit;
pub mod script;
mod ui;
mod window;

use std::path::PathBuf;

use orcestra_operator::AppState;

/// What the desktop app starts with.
#[derive(Debug, Clone, Default)]
pub struct DesktopOptions {
    /// Scene file (default: `assets/scenes/default.json` of the workspace).
    pub scene_path: Option<PathBuf>,
    /// A script of steps to perform (see [`script`]); the app exits when it is done.
    pub script: Option<PathBuf>,
    /// Screenshot written when the script is done (or at the first frame without a script).
    pub screenshot: Option<PathBuf>,
    /// Gateway URL of the language path (`None`: the embedded interpreter).
    pub gateway_url: Option<String>,
}

/// Why the desktop app could not run or a script failed.
#[derive(Debug, thiserror::Error)]
pub enum DesktopError {
    /// The scene file cannot be loaded.
    #[error("scene: {0}")]
    Scene(String),
    /// The script file cannot be read or parsed.
    #[error("script `{path}`: {message}")]
    Script {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A script step failed, or the app reached an error state.
    #[error("script failed: {0}")]
    ScriptFailed(String),
    /// The pipeline session or the twin cannot be set up.
    #[error("session: {0}")]
    Session(String),
    /// No window (no display: set DISPLAY, e.g. under `Xvfb :99`).
    #[error(
        "window: {0} (is DISPLAY set? under Xvfb: `Xvfb :99 -screen 0 1280x800x24 -nolisten tcp &` and DISPLAY=:99)"
    )]
    Window(String),
    /// The gateway URL is unusable.
    #[error("gateway: {0}")]
    Gateway(String),
    /// GPU setup or drawing failed.
    #[error("GPU: {0}")]
    Gpu(String),
}

/// The default scene file of the workspace.
pub fn default_scene_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes/default.json")
}

/// Opens the desktop window and runs until it is closed (or the script is done).
pub fn run_desktop(options: DesktopOptions) -> Result<(), DesktopError> {
    let scene_path = options
        .scene_path
        .clone()
        .unwrap_or_else(default_scene_path);
    let scene = orcestra_plan::io::load_scene(&scene_path)
        .map_err(|e| DesktopError::Scene(e.to_string()))?;
    let mut state = AppState::new(scene, scene_path.parent().map(PathBuf::from))
        .map_err(DesktopError::Session)?;
    if let Some(url) = &options.gateway_url {
        language::check_gateway_url(url).map_err(DesktopError::Gateway)?;
    }
    state.gateway_url = options.gateway_url.clone();
    let script = match &options.script {
        Some(path) => {
            state.fast_playback = true;
            Some(script::ScriptRunner::new(script::load_script(path)?))
        }
        None => None,
    };
    let event_loop =
        winit::event_loop::EventLoop::new().map_err(|e| DesktopError::Window(e.to_string()))?;
    let mut app = window::App::new(state, script, options.screenshot.clone());
    event_loop
        .run_app(&mut app)
        .map_err(|e| DesktopError::Window(e.to_string()))?;
    app.outcome
}
