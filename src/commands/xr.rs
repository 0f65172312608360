//! `orcestra xr`: the headset front end on a Linux OpenXR runtime (Monado, SteamVR): the
//! operator workflow with controllers and world-space panels, immersive VR or MR
//! passthrough; `--script` performs operator steps through the XR frame loop and exits.

use std::path::PathBuf;

use orcestra_xr::{Mode, RunOptions, RunOutcome, XrOptions, surfaces::VirtualFloor};

use crate::outcome::bad_input;
use crate::{Failure, Outcome};

/// Arguments of `orcestra xr`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene snapshot (default: the embedded default scene).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// `vr` (immersive) or `mr` (passthrough; falls back to VR where the runtime has none).
    #[arg(long, default_value = "vr")]
    pub mode: String,
    /// The language path asks this orcestra gateway for the response R.
    #[arg(long, value_name = "URL")]
    pub gateway: Option<String>,
    /// Perform this operator script (the operator_script schema) and exit: 0 when every
    /// step succeeded, 1 when one was refused, 2 for unusable input.
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Exit after this many frames.
    #[arg(long, value_name = "N")]
    pub frames: Option<u64>,
    /// Write the last frame's two eye images side by side (PNG).
    #[arg(long, value_name = "FILE.png")]
    pub screenshot: Option<PathBuf>,
}

/// Runs `orcestra xr`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    let mode = orcestra_xr::mode::parse_mode(&args.mode)
        .filter(|m| *m != Mode::Desktop)
        .ok_or_else(|| bad_input(orcestra_xr::InputError::UnknownMode(args.mode.clone())))?;
    let (scene, scene_dir) = match &args.scene {
        Some(path) => (
            orcestra_plan::io::load::<orcestra_plan::Scene>(path).map_err(bad_input)?,
            path.parent().map(PathBuf::from),
        ),
        None => (orcestra_plan::default_scene(), None),
    };
    let script = match &args.script {
        Some(path) => Some(orcestra_operator::script::load_script(path).map_err(bad_input)?),
        None => None,
    };
    if let Some(url) = &args.gateway {
        orcestra_gateway_client::GatewayClient::new(url, None).map_err(bad_input)?;
    }
    let layers = std::env::var("ORCESTRA_XR_LAYERS")
        .map(|v| {
            v.split(',')
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect()
        })
        .unwrap_or_default();
    let options = XrOptions {
        scene,
        scene_dir,
        mode,
        gateway: args.gateway.clone(),
        api_layers: layers,
        surfaces: Box::new(VirtualFloor),
        fast_playback: script.is_some(),
        episodes_dir: None,
    };
    let run = RunOptions {
        script,
        frames: args.frames,
        screenshot: args.screenshot.clone(),
    };
    match orcestra_xr::run(options, run) {
        Ok(RunOutcome::Done { frames }) => {
            eprintln!("orcestra xr: {frames} frames");
            Ok(Outcome::Ok)
        }
        Ok(RunOutcome::Refused { step, why }) => {
            eprintln!("orcestra xr: script step {step} was refused: {why}");
            Ok(Outcome::Rejected)
        }
        Err(e) => Err(Failure {
            code: e.exit_code(),
            error: e.into(),
        }),
    }
}
