//! orcestra's desktop debug window (`orcestra desktop`): the operator workflow of the
//! headset — placement ghost, robot control, teaching, preview, confirm, execution on the
//! physics twin, the language path, episodes — on winit + wgpu + egui, drawn by
//! `orcestra-render`.
//!
//! The workflow itself is [`orcestra_operator::Operator`], shared with the headset: this
//! crate is a thin shell — the window, mouse and keyboard mapped to operator steps, egui
//! panels drawn from the operator's view snapshot, the orbit camera ([`orbit`]), and the
//! HTTP call that carries a pending language command to a gateway ([`language`]). Scripts
//! (`--script`) are performed by the operator crate's script runner, one step per frame.

mod gfx;
pub mod language;
pub mod orbit;
mod ui;
mod window;

use std::path::PathBuf;

use orcestra_operator::script::{ScriptRunner, load_script};
use orcestra_operator::{Operator, OperatorError};

/// What the desktop app starts with.
#[derive(Debug, Clone, Default)]
pub struct DesktopOptions {
    /// Scene file (default: the embedded default scene, [`orcestra_plan::default_scene()`]).
    pub scene_path: Option<PathBuf>,
    /// A script of operator steps to perform ([`orcestra_operator::script`]); the app exits
    /// when it is done.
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
    #[error("script")]
    Script(#[source] Box<OperatorError>),
    /// A script step was refused.
    #[error("script step {step} {what} refused")]
    ScriptStep {
        /// 1-based step number.
        step: usize,
        /// The step.
        what: String,
        /// Why.
        #[source]
        error: Box<OperatorError>,
    },
    /// The app reached an error state.
    #[error("script failed: {0}")]
    ScriptFailed(String),
    /// The pipeline session or the twin cannot be set up.
    #[error("session")]
    Session(#[source] Box<OperatorError>),
    /// No window (no display: set DISPLAY, e.g. under `Xvfb :99`).
    #[error(
        "window: {0} (is DISPLAY set? under Xvfb: `Xvfb :99 -screen 0 1280x800x24 -nolisten tcp &` and DISPLAY=:99)"
    )]
    Window(String),
    /// The gateway URL is unusable.
    #[error("gateway: {0}")]
    Gateway(#[source] Box<orcestra_gateway_client::ClientError>),
    /// GPU setup or drawing failed.
    #[error("GPU: {0}")]
    Gpu(String),
}

/// Opens the desktop window and runs until it is closed (or the script is done).
pub fn run_desktop(options: DesktopOptions) -> Result<(), DesktopError> {
    let (scene, scene_dir) = match &options.scene_path {
        Some(path) => (
            orcestra_plan::io::load_scene(path).map_err(|e| DesktopError::Scene(e.to_string()))?,
            path.parent().map(PathBuf::from),
        ),
        None => (orcestra_plan::default_scene(), None),
    };
    let mut operator =
        Operator::new(scene, scene_dir).map_err(|e| DesktopError::Session(Box::new(e)))?;
    if let Some(url) = &options.gateway_url {
        language::check_gateway_url(url).map_err(DesktopError::Gateway)?;
    }
    operator.set_gateway(options.gateway_url.clone());
    let script = match &options.script {
        Some(path) => {
            operator.set_fast_playback(true);
            Some(ScriptRunner::new(
                load_script(path).map_err(|e| DesktopError::Script(Box::new(e)))?,
            ))
        }
        None => None,
    };
    let event_loop =
        winit::event_loop::EventLoop::new().map_err(|e| DesktopError::Window(e.to_string()))?;
    let mut app = window::App::new(operator, script, options.screenshot.clone());
    event_loop
        .run_app(&mut app)
        .map_err(|e| DesktopError::Window(e.to_string()))?;
    app.outcome
}
