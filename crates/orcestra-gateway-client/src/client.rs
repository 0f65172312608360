//! The async client: one connection pool per gateway, requests sent as `multipart/form-data`.

use std::time::Duration;

use orcestra_gateway_api::media::{audio_extension, image_extension};
use orcestra_gateway_api::{ErrorBody, Health, PlanResponse, error_chain};
use reqwest::multipart::{Form, Part};

use crate::error::ClientError;
use crate::request::{FileData, PlanRequest};

/// Default time a client waits for a plan.
pub const DEFAULT_CLIENT_TIMEOUT: Duration = Duration::from_secs(120);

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
        let base = gateway_base(url)?;
        let http = reqwest::Client::builder()
            .connect_timeout(Duration::from_secs(5))
            .build()
            .map_err(|e| ClientError::Encode(e.to_string()))?;
        Ok(GatewayClient {
            http,
            base,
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

/// The gateway's base URL (`http://HOST[:PORT]`, a trailing `/` or `/v1/plan` dropped);
/// `https://` only when the client is built with TLS.
fn gateway_base(url: &str) -> Result<String, ClientError> {
    let trimmed = url.trim().trim_end_matches('/');
    let base = trimmed.strip_suffix("/v1/plan").unwrap_or(trimmed);
    let host = base
        .strip_prefix("http://")
        .or_else(|| base.strip_prefix("https://"));
    if host.is_none_or(|h| h.is_empty() || h.contains(char::is_whitespace)) {
        return Err(ClientError::InvalidUrl(url.to_owned()));
    }
    if base.starts_with("https://") && !cfg!(feature = "tls") {
        return Err(ClientError::TlsNotBuilt(url.to_owned()));
    }
    Ok(base.to_owned())
}

fn file_part(file: &FileData, stem: &str) -> Result<Part, ClientError> {
    let ext = image_extension(&file.mime).unwrap_or_else(|| audio_extension(&file.mime));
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
