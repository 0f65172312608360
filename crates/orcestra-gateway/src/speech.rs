//! Speech: the spoken command through an OpenAI-compatible `/v1/audio/transcriptions`
//! (Whisper on vLLM). Multipart fields `file`, `model`, `language`, `response_format=json`;
//! the reply's `text` becomes the command.

use std::sync::Arc;

use serde::Deserialize;

use crate::config::TranscriptionConfig;
use crate::error::GatewayError;
use orcestra_gateway_api::error_chain;

/// Why no transcript came.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpeechError {
    /// Connection refused or reset.
    #[error("the transcription server at {url} cannot be reached: {message}")]
    Unreachable {
        /// Endpoint.
        url: String,
        /// Transport error.
        message: String,
    },
    /// No reply in time.
    #[error("the transcription server at {url} did not answer within {timeout_ms} ms")]
    Timeout {
        /// Endpoint.
        url: String,
        /// The timeout.
        timeout_ms: u64,
    },
    /// An HTTP error status.
    #[error("the transcription server answered HTTP {status}: {excerpt}")]
    Http {
        /// Status code.
        status: u16,
        /// Body's first characters.
        excerpt: String,
    },
    /// No `text` in the reply.
    #[error("the transcription reply has no text: {0}")]
    Protocol(String),
}

#[derive(Deserialize)]
struct Transcription {
    text: String,
}

/// The transcription client; cheap to clone.
#[derive(Clone)]
pub struct SpeechClient {
    http: reqwest::Client,
    config: Arc<TranscriptionConfig>,
    url: Arc<str>,
}

impl std::fmt::Debug for SpeechClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpeechClient")
            .field("url", &self.url)
            .field("model", &self.config.model)
            .finish()
    }
}

pub use orcestra_gateway_api::media::audio_extension;

impl SpeechClient {
    /// A client for this backend.
    pub fn new(config: TranscriptionConfig) -> Result<Self, GatewayError> {
        let http = reqwest::Client::builder()
            .connect_timeout(config.timeout)
            .build()
            .map_err(|e| GatewayError::HttpClient(e.to_string()))?;
        Ok(SpeechClient {
            http,
            url: config.transcriptions_url().into(),
            config: Arc::new(config),
        })
    }

    /// The configured model.
    pub fn model(&self) -> &str {
        &self.config.model
    }

    /// Transcribes audio bytes of the given MIME type; the transcript, trimmed.
    pub async fn transcribe(&self, audio: Vec<u8>, mime: &str) -> Result<String, SpeechError> {
        let file_name = format!("command.{}", audio_extension(mime));
        let valid = reqwest::multipart::Part::bytes(Vec::new())
            .mime_str(mime)
            .is_ok();
        let mime = if valid {
            mime
        } else {
            "application/octet-stream"
        };
        let part = reqwest::multipart::Part::bytes(audio)
            .file_name(file_name)
            .mime_str(mime)
            .map_err(|e| SpeechError::Protocol(e.to_string()))?;
        let mut form = reqwest::multipart::Form::new()
            .part("file", part)
            .text("model", self.config.model.clone())
            .text("response_format", "json");
        if let Some(language) = &self.config.language {
            form = form.text("language", language.clone());
        }
        let mut request = self
            .http
            .post(&*self.url)
            .timeout(self.config.timeout)
            .multipart(form);
        if let Some(key) = &self.config.api_key {
            request = request.bearer_auth(key);
        }
        let response = request.send().await.map_err(|e| self.transport_error(&e))?;
        let status = response.status();
        let bytes = response
            .bytes()
            .await
            .map_err(|e| self.transport_error(&e))?;
        if !status.is_success() {
            return Err(SpeechError::Http {
                status: status.as_u16(),
                excerpt: String::from_utf8_lossy(&bytes).chars().take(300).collect(),
            });
        }
        let reply: Transcription =
            serde_json::from_slice(&bytes).map_err(|e| SpeechError::Protocol(e.to_string()))?;
        Ok(reply.text.trim().to_owned())
    }

    fn transport_error(&self, e: &reqwest::Error) -> SpeechError {
        if e.is_timeout() {
            SpeechError::Timeout {
                url: self.url.to_string(),
                timeout_ms: self.config.timeout.as_millis() as u64,
            }
        } else {
            SpeechError::Unreachable {
                url: self.url.to_string(),
                message: error_chain(e),
            }
        }
    }
}
