//! The OpenAI-compatible chat-completions client for Qwen3-VL on vLLM or SGLang.
//!
//! One request per plan: a system prompt naming the scene's robots and objects
//! ([`crate::prompt`]), a user message with the image as a `data:` URL content part and the
//! command, and `response_format: {"type": "json_schema", ...}` with the schema of `R`
//! generated from the plan types. The reply goes through [`crate::extract`]; when it holds
//! no parseable `R`, one more request (and only one) adds the reply and a JSON-only reminder.

use std::sync::Arc;
use std::time::{Duration, Instant};

use base64::Engine;
use orcestra_gateway_api::error_chain;
use orcestra_plan::{ResponseSource, Scene, VlmResponse};
use serde::Deserialize;
use serde_json::{Value, json};
use tracing::{debug, warn};

use crate::config::VlmConfig;
use crate::error::GatewayError;
use crate::extract::{self, ReplyError};
use crate::image_prep::PreparedImage;
use crate::prompt::system_prompt;

/// `json_schema.name` of the structured-output request.
pub const SCHEMA_NAME: &str = "orcestra_vlm_response";
/// Largest reply body read from the VLM, bytes.
pub const MAX_REPLY_BYTES: usize = 4 * 1024 * 1024;
/// The reminder sent with the one retry.
pub const JSON_REMINDER: &str = "Your previous reply was not a valid JSON object of the required schema. \
Reply again with only that JSON object: no markdown fences, no prose before or after it.";

/// Why the VLM gave no usable response.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VlmError {
    /// Connection refused, DNS failure, reset before a reply.
    #[error("the VLM at {url} cannot be reached: {message}")]
    Unreachable {
        /// Endpoint.
        url: String,
        /// Transport error.
        message: String,
    },
    /// No reply within the connect or read timeout.
    #[error("the VLM at {url} did not answer within {timeout_ms} ms")]
    Timeout {
        /// Endpoint.
        url: String,
        /// The timeout that elapsed.
        timeout_ms: u64,
    },
    /// An HTTP error status.
    #[error("the VLM answered HTTP {status}: {excerpt}")]
    Http {
        /// The status code.
        status: u16,
        /// The body's first characters.
        excerpt: String,
    },
    /// The body is not an OpenAI chat completion.
    #[error("the VLM reply is not a chat completion: {0}")]
    Protocol(String),
    /// `finish_reason: "length"`: the JSON was cut at `max_tokens`.
    #[error(
        "the VLM reply was truncated at max_tokens ({max_tokens}); raise ORCESTRA_VLM_MAX_TOKENS"
    )]
    Truncated {
        /// The `max_tokens` sent.
        max_tokens: u32,
    },
    /// The reply text holds no usable `R` (after the retry for parse failures).
    #[error("{error} (after {attempts} attempt(s))")]
    Reply {
        /// What was wrong.
        error: ReplyError,
        /// Requests made.
        attempts: u32,
    },
}

/// A checked response and how it came.
#[derive(Debug, Clone, PartialEq)]
pub struct VlmOutcome {
    /// `R`, coordinates mapped to the operator's image, diagnostics filled.
    pub response: VlmResponse,
    /// Requests made (1, or 2 after a retry).
    pub attempts: u32,
    /// Time spent waiting on the VLM, ms (all attempts).
    pub elapsed_ms: f64,
}

#[derive(Deserialize)]
struct Completion {
    #[serde(default)]
    model: Option<String>,
    choices: Vec<Choice>,
}

#[derive(Deserialize)]
struct Choice {
    message: ChoiceMessage,
    #[serde(default)]
    finish_reason: Option<String>,
}

#[derive(Deserialize)]
struct ChoiceMessage {
    #[serde(default)]
    content: Option<Value>,
}

/// The VLM client; cheap to clone (one connection pool).
#[derive(Clone)]
pub struct VlmClient {
    http: reqwest::Client,
    config: Arc<VlmConfig>,
    url: Arc<str>,
    schema: Arc<Value>,
    /// Stands in for the data URL while the body is serialised; spliced in afterwards, so
    /// the megabyte of base64 is copied once instead of scanned by the serialiser. Random,
    /// so no scene label or reply can contain it.
    placeholder: Arc<str>,
}

impl std::fmt::Debug for VlmClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VlmClient")
            .field("url", &self.url)
            .field("model", &self.config.model)
            .finish()
    }
}

/// The schema of `R` as sent in `response_format` (the `$schema` key dropped: some servers
/// refuse drafts they do not know).
pub fn response_schema() -> Value {
    let mut schema = orcestra_plan::schema::schema_of::<VlmResponse>();
    if let Some(map) = schema.as_object_mut() {
        map.remove("$schema");
    }
    schema
}

impl VlmClient {
    /// A client for this backend.
    pub fn new(config: VlmConfig) -> Result<Self, GatewayError> {
        let http = reqwest::Client::builder()
            .connect_timeout(config.connect_timeout)
            .pool_idle_timeout(Duration::from_secs(60))
            .build()
            .map_err(|e| GatewayError::HttpClient(e.to_string()))?;
        Ok(VlmClient {
            http,
            url: config.chat_completions_url().into(),
            config: Arc::new(config),
            schema: Arc::new(response_schema()),
            placeholder: format!("@@orcestra-image-{}@@", uuid::Uuid::new_v4().simple()).into(),
        })
    }

    /// The configured model name.
    pub fn model(&self) -> &str {
        &self.config.model
    }

    /// The configuration.
    pub fn config(&self) -> &VlmConfig {
        &self.config
    }

    /// Asks the VLM for a response to `command` about `image` in `scene`, with at most one
    /// retry (JSON-only reminder) when the reply holds no parseable `R`.
    pub async fn plan(
        &self,
        image: &PreparedImage,
        scene: &Scene,
        command: &str,
    ) -> Result<VlmOutcome, VlmError> {
        let mut data_url = format!("data:{};base64,", image.format.mime());
        base64::engine::general_purpose::STANDARD.encode_string(&image.bytes, &mut data_url);
        let (w, h) = image.sent_size;
        let mut messages = vec![
            json!({"role": "system", "content": system_prompt(scene)}),
            json!({"role": "user", "content": [
                {"type": "image_url", "image_url": {"url": &*self.placeholder}},
                {"type": "text", "text": format!("The image is {w}×{h} pixels.\nCommand: {command}")},
            ]}),
        ];
        let started = Instant::now();
        let mut attempts = 0;
        loop {
            attempts += 1;
            let (text, model) = self.complete(&messages, &data_url).await?;
            let parsed = extract::parse_reply(&text);
            match parsed {
                Ok(mut response) => {
                    extract::check_plausible(&response, scene, image.sent_size)
                        .map_err(|error| VlmError::Reply { error, attempts })?;
                    extract::map_to_original(&mut response, image.sent_size, image.original_size);
                    let elapsed_ms = started.elapsed().as_secs_f64() * 1e3;
                    let d = &mut response.diagnostics;
                    d.source = ResponseSource::Vlm;
                    d.model = model.unwrap_or_else(|| self.config.model.clone());
                    d.timings_ms.clear();
                    d.timings_ms.insert("vlm".to_owned(), elapsed_ms);
                    return Ok(VlmOutcome {
                        response,
                        attempts,
                        elapsed_ms,
                    });
                }
                Err(error @ ReplyError::Implausible { .. }) => {
                    return Err(VlmError::Reply { error, attempts });
                }
                Err(error) if attempts >= 2 => return Err(VlmError::Reply { error, attempts }),
                Err(error) => {
                    warn!(%error, "VLM reply unparseable; retrying once with a JSON-only reminder");
                    messages.push(json!({"role": "assistant", "content": text}));
                    messages.push(json!({"role": "user", "content": JSON_REMINDER}));
                }
            }
        }
    }

    /// One chat completion: the reply text and the model that answered.
    async fn complete(
        &self,
        messages: &[Value],
        data_url: &str,
    ) -> Result<(String, Option<String>), VlmError> {
        let body = self.request_body(messages, data_url)?;
        let mut request = self
            .http
            .post(&*self.url)
            .timeout(self.config.read_timeout)
            .header(reqwest::header::CONTENT_TYPE, "application/json")
            .body(body);
        if let Some(key) = &self.config.api_key {
            request = request.bearer_auth(key);
        }
        let mut response = request.send().await.map_err(|e| self.transport_error(&e))?;
        let status = response.status();
        let mut bytes = Vec::new();
        while let Some(chunk) = response
            .chunk()
            .await
            .map_err(|e| self.transport_error(&e))?
        {
            if bytes.len() + chunk.len() > MAX_REPLY_BYTES {
                return Err(VlmError::Protocol(format!(
                    "reply larger than {MAX_REPLY_BYTES} bytes"
                )));
            }
            bytes.extend_from_slice(&chunk);
        }
        if !status.is_success() {
            let excerpt: String = String::from_utf8_lossy(&bytes).chars().take(300).collect();
            return Err(VlmError::Http {
                status: status.as_u16(),
                excerpt,
            });
        }
        let completion: Completion =
            serde_json::from_slice(&bytes).map_err(|e| VlmError::Protocol(e.to_string()))?;
        let choice = completion
            .choices
            .into_iter()
            .next()
            .ok_or_else(|| VlmError::Protocol("no choices".to_owned()))?;
        if choice.finish_reason.as_deref() == Some("length") {
            return Err(VlmError::Truncated {
                max_tokens: self.config.max_tokens,
            });
        }
        let text = match choice.message.content {
            Some(Value::String(s)) => s,
            // Some servers send content parts; join their text.
            Some(Value::Array(parts)) => parts
                .iter()
                .filter_map(|p| p.get("text").and_then(Value::as_str))
                .collect::<Vec<_>>()
                .join(""),
            _ => String::new(),
        };
        debug!(chars = text.len(), "VLM replied");
        Ok((text, completion.model))
    }

    fn request_body(&self, messages: &[Value], data_url: &str) -> Result<Vec<u8>, VlmError> {
        let request = json!({
            "model": self.config.model,
            "messages": messages,
            "temperature": 0.0,
            "max_tokens": self.config.max_tokens,
            "response_format": {
                "type": "json_schema",
                "json_schema": {"name": SCHEMA_NAME, "schema": &*self.schema},
            },
        });
        let text = serde_json::to_string(&request)
            .map_err(|e| VlmError::Protocol(format!("cannot serialise the request: {e}")))?;
        let placeholder = &*self.placeholder;
        let at = text
            .find(placeholder)
            .ok_or_else(|| VlmError::Protocol("image placeholder lost".to_owned()))?;
        let mut body = Vec::with_capacity(text.len() + data_url.len());
        body.extend_from_slice(&text.as_bytes()[..at]);
        body.extend_from_slice(data_url.as_bytes());
        body.extend_from_slice(&text.as_bytes()[at + placeholder.len()..]);
        Ok(body)
    }

    fn transport_error(&self, e: &reqwest::Error) -> VlmError {
        if e.is_timeout() {
            let timeout = if e.is_connect() {
                self.config.connect_timeout
            } else {
                self.config.read_timeout
            };
            VlmError::Timeout {
                url: self.url.to_string(),
                timeout_ms: timeout.as_millis() as u64,
            }
        } else {
            VlmError::Unreachable {
                url: self.url.to_string(),
                message: error_chain(e),
            }
        }
    }
}
