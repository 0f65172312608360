//! What a plan request carries: the scene snapshot, the command, the view and the audio.

use std::path::Path;

use bytes::Bytes;
use orcestra_plan::Scene;

use crate::error::ClientError;

/// An encoded file: image or audio.
#[derive(Debug, Clone, PartialEq)]
pub struct FileData {
    /// The bytes (cheap to clone).
    pub bytes: Bytes,
    /// Their MIME type (`image/jpeg`, `image/png`, `audio/wav`, ...).
    pub mime: String,
}

impl FileData {
    /// Bytes with a MIME type.
    pub fn new(bytes: impl Into<Bytes>, mime: impl Into<String>) -> Self {
        FileData {
            bytes: bytes.into(),
            mime: mime.into(),
        }
    }
}

/// One plan request.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    /// The scene snapshot.
    pub scene: Scene,
    /// The command text (with audio too, the transcript wins).
    pub command: Option<String>,
    /// The headset view (JPEG or PNG); required by a gateway with a VLM.
    pub image: Option<FileData>,
    /// The spoken command.
    pub audio: Option<FileData>,
}

impl PlanRequest {
    /// A text command about a scene.
    pub fn new(scene: Scene, command: impl Into<String>) -> Self {
        PlanRequest {
            scene,
            command: Some(command.into()),
            image: None,
            audio: None,
        }
    }

    /// Adds the headset view.
    pub fn with_image(mut self, bytes: impl Into<Bytes>, mime: impl Into<String>) -> Self {
        self.image = Some(FileData::new(bytes, mime));
        self
    }

    /// Adds the headset view from a `.jpg`/`.jpeg`/`.png` file.
    pub fn with_image_file(self, path: &Path) -> Result<Self, ClientError> {
        let bytes = std::fs::read(path).map_err(|e| ClientError::File {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let mime = if ext == "png" {
            "image/png"
        } else {
            "image/jpeg"
        };
        Ok(self.with_image(bytes, mime))
    }

    /// Adds the spoken command.
    pub fn with_audio(mut self, bytes: impl Into<Bytes>, mime: impl Into<String>) -> Self {
        self.audio = Some(FileData::new(bytes, mime));
        self
    }
}
