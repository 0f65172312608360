//! The gateway's own HTTP client, for `orcestra plan --gateway URL`, the bench and tests:
//! sends a [`PlanRequest`] as `multipart/form-data` and returns the [`PlanResponse`] or the
//! gateway's typed error.

use std::path::Path;
use std::time::Duration;

use bytes::Bytes;
use orcestra_plan::Scene;
use reqwest::multipart::{Form, Part};

use crate::api::{Health, PlanResponse};
use crate::error::{ErrorBody, ErrorCode, ErrorDetail};
use crate::vlm_client::error_chain;

/// Default time a client waits for a plan.
pub const DEFAULT_CLIENT_TIMEOUT: Duration = Duration::from_secs(120);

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

/// Why a plan request failed on the client side or was refused by the gateway.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClientError {
    /// The gateway URL is not `http(s)://HOST[:PORT]`.
    #[error("not a gateway URL: `{0}` (expected http://HOST:PORT)")]
    InvalidUrl(String),
    /// An input file could not be read.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// The OS error.
        message: String,
    },
    /// The request could not be built.
    #[error("cannot build the request: {0}")]
    Encode(String),
    /// The gateway could not be reached.
    #[error("the gateway at {url} cannot be reached: {message}")]
    Unreachable {
        /// The endpoint.
        url: String,
        /// The transport error.
        message: String,
    },
    /// No answer in time.
    #[error("the gateway at {url} did not answer within {timeout_ms} ms")]
    Timeout {
        /// The endpoint.
        url: String,
        /// The client timeout.
        timeout_ms: u64,
    },
    /// The gateway refused the request with a typed error.
    #[error("the gateway answered HTTP {status} {code}: {message}", code = error.code, message = error.message)]
    Api {
        /// HTTP status.
        status: u16,
        /// The error body.
        error: ErrorDetail,
    },
    /// The gateway's answer is not what this client expects.
    #[error("unexpected answer (HTTP {status}) from the gateway: {message}")]
    Decode {
        /// HTTP status.
        status: u16,
        /// What did not parse.
        message: String,
    },
}

impl ClientError {
    /// The gateway's error code, when the gateway refused the request.
    pub fn code(&self) -> Option<ErrorCode> {
        match self {
            ClientError::Api { error, .. } => Some(error.code),
            _ => None,
        }
    }
}

/// A reusable client for one gateway (one connection pool).
#[derive(Debug, Clone)]
pub struct GatewayClient {
    http: reqwest::Client,
    base: String,
    token: Option<String>,
    timeout: Duration,
}

impl GatewayClient {
    /// A client for the gateway at `url` (`http://127.0.0.1:8787`), with an optional token.
    pub fn new(url: &str, token: Option<&str>) -> Result<Self, ClientError> {
        Self::with_timeout(url, token, DEFAULT_CLIENT_TIMEOUT)
    }

    /// As [`GatewayClient::new`] with a request timeout.
    pub fn with_timeout(
        url: &str,
        token: Option<&str>,
        timeout: Duration,
    ) -> Result<Self, ClientError> {
        let trimmed = url.trim().trim_end_matches('/');
        let base = trimmed.strip_suffix("/v1/plan").unwrap_or(trimmed);
        if !(base.starts_with("http://") || base.starts_with("https://")) || base.len() < 8 {
            return Err(ClientError::InvalidUrl(url.to_owned()));
        }
        let http = reqwest::Client::builder()
            .connect_timeout(Duration::from_secs(5))
            .build()
            .map_err(|e| ClientError::Encode(e.to_string()))?;
        Ok(GatewayClient {
            http,
            base: base.to_owned(),
            token: token.map(str::to_owned),
            timeout,
        })
    }

    /// Sends a plan request (multipart).
    pub async fn plan(&self, request: &PlanRequest) -> Result<PlanResponse, ClientError> {
        let url = format!("{}/v1/plan", self.base);
        let scene = serde_json::to_string(&request.scene)
            .map_err(|e| ClientError::Encode(e.to_string()))?;
        let mut form = Form::new().part(
            "scene",
            Part::text(scene)
                .mime_str("application/json")
                .map_err(|e| ClientError::Encode(e.to_string()))?,
        );
        if let Some(command) = &request.command {
            form = form.text("command", command.clone());
        }
        if let Some(image) = &request.image {
            form = form.part("image", file_part(image, "view")?);
        }
        if let Some(audio) = &request.audio {
            form = form.part("audio", file_part(audio, "command")?);
        }
        let mut builder = self.http.post(&url).timeout(self.timeout).multipart(form);
        if let Some(token) = &self.token {
            builder = builder.bearer_auth(token);
        }
        self.send(&url, builder).await
    }

    /// `GET /healthz`.
    pub async fn health(&self) -> Result<Health, ClientError> {
        let url = format!("{}/healthz", self.base);
        let mut builder = self.http.get(&url).timeout(self.timeout);
        if let Some(token) = &self.token {
            builder = builder.bearer_auth(token);
        }
        self.send(&url, builder).await
    }

    async fn send<T: serde::de::DeserializeOwned>(
        &self,
        url: &str,
        builder: reqwest::RequestBuilder,
    ) -> Result<T, ClientError> {
        let transport = |e: reqwest::Error| {
            if e.is_timeout() {
                ClientError::Timeout {
                    url: url.to_owned(),
                    timeout_ms: self.timeout.as_millis() as u64,
                }
            } else {
                ClientError::Unreachable {
                    url: url.to_owned(),
                    message: error_chain(&e),
                }
            }
        };
        let response = builder.send().await.map_err(transport)?;
        let status = response.status().as_u16();
        let bytes = response.bytes().await.map_err(transport)?;
        if (200..300).contains(&status) {
            return serde_json::from_slice(&bytes).map_err(|e| ClientError::Decode {
                status,
                message: e.to_string(),
            });
        }
        match serde_json::from_slice::<ErrorBody>(&bytes) {
            Ok(body) => Err(ClientError::Api {
                status,
                error: body.error,
            }),
            Err(_) => Err(ClientError::Decode {
                status,
                message: String::from_utf8_lossy(&bytes).chars().take(300).collect(),
            }),
        }
    }
}

fn file_part(file: &FileData, stem: &str) -> Result<Part, ClientError> {
    let ext = match file.mime.as_str() {
        "image/png" => "png",
        "image/jpeg" => "jpg",
        m => crate::speech::audio_extension(m),
    };
    Part::stream_with_length(file.bytes.clone(), file.bytes.len() as u64)
        .file_name(format!("{stem}.{ext}"))
        .mime_str(&file.mime)
        .map_err(|e| ClientError::Encode(format!("MIME type `{}`: {e}", file.mime)))
}

/// Sends one plan request to the gateway at `gateway_url` (a fresh client; reuse a
/// [`GatewayClient`] for many).
pub async fn request_plan(
    gateway_url: &str,
    token: Option<&str>,
    request: &PlanRequest,
) -> Result<PlanResponse, ClientError> {
    GatewayClient::new(gateway_url, token)?.plan(request).await
}
