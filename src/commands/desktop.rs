//! `orcestra desktop`: the windowed debug mode (winit + wgpu + egui) with the whole operator
//! workflow; `--script` performs a list of operator steps and exits (tests under Xvfb).

use std::path::PathBuf;

use orcestra_desktop::{DesktopError, DesktopOptions, run_desktop};

use crate::{Failure, Outcome};

/// Arguments of `orcestra desktop`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene snapshot (default: the embedded default scene, assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Perform this script of operator steps (JSON, the operator_script schema), write the
    /// screenshots it asks for, and exit: 0 when every step worked, 1 otherwise.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Also write a screenshot here when the script is done (or after the first frame).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// The language path asks this orcestra gateway (`orcestra gateway`) for the response R,
    /// sending the current view, the scene and the command; without it the embedded
    /// interpreter answers.
    #[arg(long, value_name = "URL")]
    pub gateway: Option<String>,
}

/// Runs `orcestra desktop`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let options = DesktopOptions {
        scene_path: args.scene.clone(),
        script: args.script.clone(),
        screenshot: args.screenshot.clone(),
        gateway_url: args.gateway.clone(),
    };
    run_desktop(options).map(|()| Outcome::Ok).map_err(|e| {
        let code = match e {
            DesktopError::Scene(_) | DesktopError::Script(_) | DesktopError::Gateway(_) => 2,
            _ => 1,
        };
        Failure {
            code,
            error: e.into(),
        }
    })
}
