//! `orcestra xr`: the headset app's frame loop with an optional operator script, a frame
//! limit and a final stereo screenshot. Script steps are performed inside the frame loop on
//! the operator the controllers drive (one step per frame, waiting for the twin and the
//! gateway as the desktop does).

use std::path::{Path, PathBuf};

use orcestra_operator::script::{ScriptEvent, ScriptRunner};
use orcestra_operator::{OperatorStep, StepOutcome};

use crate::app::{FrameEvent, XrApp, XrOptions};
use crate::error::{InputError, XrError};

/// Frames rendered before a script starts (the session settles, the first input arrives).
pub const SCRIPT_WARMUP_FRAMES: u64 = 10;

/// What `orcestra xr` does besides running.
#[derive(Debug, Default, Clone)]
pub struct RunOptions {
    /// Operator steps to perform, then exit.
    pub script: Option<Vec<OperatorStep>>,
    /// Exit after this many submitted frames.
    pub frames: Option<u64>,
    /// Write the last frame's two eye images side by side here.
    pub screenshot: Option<PathBuf>,
}

/// How the run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// Every step succeeded (or no script), frames submitted.
    Done {
        /// Frames submitted.
        frames: u64,
    },
    /// A script step was refused (exit 1): which, and why.
    Refused {
        /// 1-based step.
        step: usize,
        /// Why, one line.
        why: String,
    },
}

/// Refuses script steps that make no sense on the headset (before anything starts).
pub fn check_script_for_xr(steps: &[OperatorStep]) -> Result<(), InputError> {
    for (i, step) in steps.iter().enumerate() {
        if let OperatorStep::Camera { .. } = step {
            return Err(InputError::StepNotInXr {
                index: i + 1,
                step: "camera",
                why: "the operator's head is the camera on a headset",
            });
        }
    }
    Ok(())
}

fn write_screenshot(app: &XrApp, path: &Path) -> Result<(), XrError> {
    let capture = app
        .last_capture()
        .ok_or_else(|| XrError::Readback("no frame was rendered to capture".into()))?;
    capture
        .side_by_side()
        .save_png(path)
        .map_err(XrError::Render)?;
    tracing::info!(path = %path.display(), "stereo screenshot written");
    Ok(())
}

/// Runs the app until the script is done, the frame limit is reached or the runtime ends
/// the session.
pub fn run(options: XrOptions, run: RunOptions) -> Result<RunOutcome, XrError> {
    if let Some(steps) = &run.script {
        check_script_for_xr(steps)?;
    }
    let mut app = XrApp::new(options)?;
    tracing::info!(runtime = %app.runtime_description(), "headset front end running");
    let mut runner = run.script.clone().map(ScriptRunner::new);
    let mut refused: Option<(usize, String)> = None;
    // A screenshot waits for the capture made after it was asked for: (path, captures then).
    let mut pending_shot: Option<(PathBuf, u64)> = None;
    let mut finishing = false;
    let mut exiting = false;
    loop {
        let event = app.frame()?;
        if event == FrameEvent::Exited {
            break;
        }
        let rendered = app.stats().frames_rendered;
        if let Some((path, _)) = pending_shot.take_if(|(_, at)| app.stats().captures > *at) {
            write_screenshot(&app, &path)?;
        }
        if finishing {
            if pending_shot.is_none() && !exiting {
                exiting = true;
                app.request_exit();
            }
            continue;
        }
        let mut done = run
            .frames
            .is_some_and(|n| app.stats().frames_submitted >= n);
        if let Some(r) = runner.as_mut().filter(|_| rendered >= SCRIPT_WARMUP_FRAMES) {
            match r.advance(&mut app.operator) {
                ScriptEvent::Waiting => {}
                ScriptEvent::Performed {
                    index,
                    step,
                    result,
                } => match *result {
                    Ok(StepOutcome::ScreenshotRequested(path)) => {
                        app.capture_next_frame();
                        pending_shot = Some((path, app.stats().captures));
                    }
                    Ok(_) => {}
                    Err(e) => {
                        tracing::warn!(step = index + 1, ?step, "refused: {}", e.chain());
                        refused = Some((index + 1, e.chain()));
                        done = true;
                    }
                },
                ScriptEvent::Done => {
                    runner = None;
                    done = true;
                }
            }
        }
        if done {
            finishing = true;
            if let Some(path) = run.screenshot.clone() {
                app.capture_next_frame();
                pending_shot = Some((path, app.stats().captures));
            }
        }
    }
    if let Some((path, _)) = pending_shot {
        return Err(XrError::Readback(format!(
            "the session ended before the frame for {} was drawn",
            path.display()
        )));
    }
    let frames = app.stats().frames_submitted;
    Ok(match refused {
        Some((step, why)) => RunOutcome::Refused { step, why },
        None => RunOutcome::Done { frames },
    })
}
