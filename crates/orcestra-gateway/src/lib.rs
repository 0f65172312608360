//! The orcestra VLM gateway: the headset view, the scene snapshot and a command (text or
//! audio) in, the typed response `R = (I, {g_j}, P_AI, D)` out.
//!
//! * `POST /v1/plan` — `multipart/form-data` (parts `image`, `scene`, `command`, `audio`) or
//!   `application/json` (`image_base64`, `image_mime`, `scene`, `command`, `audio_base64`,
//!   `audio_mime`) → [`PlanResponse`] `{"response": R, "command", "timings_ms", "request_id"}`.
//! * `GET /healthz` → [`Health`]; `GET /openapi.json` → the OpenAPI 3.1 document.
//!
//! With a VLM configured ([`VlmConfig`]), the image is resized to a bounded pixel count with
//! sides that are multiples of 32 ([`image_prep`]) and sent to an OpenAI-compatible chat
//! completions server (Qwen3-VL on vLLM or SGLang) with structured output
//! ([`vlm_client`]); the reply is extracted, parsed strictly and range-checked
//! ([`extract`]). Without one, the embedded interpreter answers (`diagnostics.source:
//! embedded_interpreter`), so the gateway works on a laptop out of the box. Audio is
//! transcribed through `/v1/audio/transcriptions` ([`speech`]); the transcript wins over a
//! typed command.
//!
//! Hardening: loopback by default; any other address needs `allow_non_loopback` and a
//! bearer token ([`check_bind`]); a body limit (413), a concurrency limit (503 +
//! `Retry-After`), a per-request deadline (504), request ids (`x-request-id`) on every
//! response and in every log line; nothing is written to disk unless `save_dir` is set.
//! Every error is `{"error": {"code", "message"}}` with an [`ErrorCode`].
//!
//! The wire types are `orcestra-gateway-api`'s (re-exported here); the client that talks to
//! this server is `orcestra-gateway-client` (front ends depend on it, not on this crate).
//!
//! ```no_run
//! # async fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! use orcestra_gateway::{GatewayConfig, spawn_ephemeral};
//! let gateway = spawn_ephemeral(GatewayConfig::from_env()?).await?;
//! println!("listening on {}", gateway.url());
//! gateway.shutdown().await?;
//! # Ok(()) }
//! ```

pub mod api;
pub mod config;
pub mod error;
pub mod extract;
pub mod image_prep;
pub mod input;
mod openapi;
pub mod prompt;
mod routes;
pub mod server;
pub mod speech;
mod store;
pub mod vlm_client;

pub use api::{BackendHealth, Health, PlanRequestJson, PlanResponse};
pub use config::{ConfigError, GatewayConfig, TranscriptionConfig, VlmConfig, parse_duration};
pub use error::{ApiError, ErrorBody, ErrorCode, ErrorDetail, GatewayError, status_of};
pub use openapi::openapi_document;
pub use server::{
    GatewayHandle, REQUEST_ID_HEADER, check_bind, router, serve, serve_with_shutdown, spawn,
    spawn_ephemeral, validate_config,
};
pub use vlm_client::{VlmClient, VlmError, response_schema};
