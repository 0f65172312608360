//! Keeping requests and answers on disk — only when `save_dir` is set.
//!
//! Each request gets a folder `SAVE_DIR/REQUEST_ID/` with `scene.json`, `command.txt`,
//! `image.jpg|png`, `audio.EXT` (what came) and `response.json` or `error.json` (what went
//! back). Files are written atomically; a failure is logged, never answered.

use std::path::PathBuf;

use orcestra_plan::io::write_atomic;
use tracing::warn;

use crate::api::PlanResponse;
use crate::error::{ApiError, ErrorBody};
use crate::input::PlanInput;
use crate::speech::audio_extension;

/// Saves one request and its result (in a blocking task).
pub(crate) async fn save(
    dir: PathBuf,
    request_id: String,
    input: PlanInput,
    result: Result<PlanResponse, ApiError>,
) {
    let job = tokio::task::spawn_blocking(move || save_blocking(dir, &request_id, &input, &result));
    match job.await {
        Ok(Ok(())) => {}
        Ok(Err(e)) => warn!(error = %e, "could not save the request"),
        Err(e) => warn!(error = %e, "saving the request failed"),
    }
}

fn save_blocking(
    dir: PathBuf,
    request_id: &str,
    input: &PlanInput,
    result: &Result<PlanResponse, ApiError>,
) -> Result<(), String> {
    // Request ids are checked to be file-name safe ([A-Za-z0-9._:-], no leading dot).
    let folder = dir.join(request_id);
    std::fs::create_dir_all(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let write = |name: &str, bytes: &[u8]| {
        write_atomic(&folder.join(name), bytes).map_err(|e| e.to_string())
    };
    let scene = serde_json::to_vec_pretty(&input.scene).map_err(|e| e.to_string())?;
    write("scene.json", &scene)?;
    if let Some(command) = &input.command {
        write("command.txt", command.as_bytes())?;
    }
    if let Some(image) = &input.image {
        write(&format!("image.{}", image.format.extension()), &image.bytes)?;
    }
    if let Some(audio) = &input.audio {
        write(
            &format!("audio.{}", audio_extension(&audio.mime)),
            &audio.bytes,
        )?;
    }
    match result {
        Ok(response) => {
            let text = serde_json::to_vec_pretty(response).map_err(|e| e.to_string())?;
            write("response.json", &text)
        }
        Err(error) => {
            let body = ErrorBody {
                error: (*error.detail).clone(),
            };
            let text = serde_json::to_vec_pretty(&body).map_err(|e| e.to_string())?;
            write("error.json", &text)
        }
    }
}
