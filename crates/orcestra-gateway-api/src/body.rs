//! The bodies of `POST /v1/plan` and `GET /healthz` (also OpenAPI components of the server).

use std::collections::BTreeMap;

use orcestra_plan::{Scene, VlmResponse};
use serde::{Deserialize, Serialize};
#[cfg(feature = "openapi")]
fn vlm_response_ref() -> utoipa::openapi::Ref {
    utoipa::openapi::Ref::from_schema_name("VlmResponse")
}

#[cfg(feature = "openapi")]
fn scene_ref() -> utoipa::openapi::Ref {
    utoipa::openapi::Ref::from_schema_name("Scene")
}

/// The answer of `POST /v1/plan`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct PlanResponse {
    /// `R`: the typed response, from the VLM or the embedded interpreter
    /// (`response.diagnostics.source` says which).
    #[cfg_attr(feature = "openapi", schema(schema_with = vlm_response_ref))]
    pub response: VlmResponse,
    /// The command that was planned: the transcript when audio came, else the text.
    pub command: String,
    /// Gateway stage timings, ms: `parse`, `image_prep`, `transcription`, `vlm` or
    /// `interpreter`, `total`.
    pub timings_ms: BTreeMap<String, f64>,
    /// The request id (also in the `x-request-id` response header).
    pub request_id: String,
}

/// `POST /v1/plan` as `application/json`: binary inputs as standard base64.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct PlanRequestJson {
    /// The headset view, JPEG or PNG, standard base64 (optional for the offline interpreter,
    /// required with a VLM backend).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(content_encoding = "base64"))]
    pub image_base64: Option<String>,
    /// `image/jpeg` or `image/png`; when absent the type is sniffed from the bytes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image_mime: Option<String>,
    /// The scene snapshot (orcestra `Scene` JSON, `schema_version` 1; a JSON string holding
    /// it is accepted too).
    #[cfg_attr(feature = "openapi", schema(schema_with = scene_ref))]
    pub scene: Scene,
    /// The command text. With audio too, the transcript wins.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
    /// The spoken command (WAV, MP3, OGG, FLAC, WebM...), standard base64.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(content_encoding = "base64"))]
    pub audio_base64: Option<String>,
    /// `audio/wav`, `audio/mpeg`, ...; default `audio/wav`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub audio_mime: Option<String>,
}

/// One configured backend, as `/healthz` reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct BackendHealth {
    /// Whether it is configured.
    pub configured: bool,
    /// Its model name, when configured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
}

/// The answer of `GET /healthz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Health {
    /// Always `ok` when the gateway answers.
    pub status: String,
    /// Gateway version.
    pub version: String,
    /// The VLM backend; unconfigured: plans come from the embedded interpreter.
    pub vlm: BackendHealth,
    /// The transcription backend; unconfigured: audio is refused with 422.
    pub transcription: BackendHealth,
    /// Which backend answers `/v1/plan`: `vlm` or `embedded_interpreter`.
    pub plan_source: String,
}
