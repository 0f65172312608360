//! The route handlers: `POST /v1/plan`, `GET /healthz`, `GET /openapi.json`.

use std::collections::BTreeMap;
use std::time::Instant;

use axum::Json;
use axum::body::{Body, Bytes};
use axum::extract::{Extension, Request, State};
use axum::http::{HeaderMap, header};
use axum::response::{IntoResponse, Response};
use http_body_util::{BodyExt, LengthLimitError, Limited};
use orcestra_interpreter::InterpretError;
use orcestra_plan::{IntentAction, VlmResponse};
use serde_json::json;
use tracing::{info, warn};

use crate::api::{BackendHealth, Health, PlanResponse};
use crate::error::{ApiError, ErrorCode};
use crate::image_prep::{self, ImageError};
use crate::input::{self, BodyKind, PlanInput};
use crate::server::{AppState, RequestId};
use crate::speech::SpeechError;
use crate::store;
use crate::vlm_client::VlmError;

/// Stage timings of one request, ms.
type Timings = BTreeMap<String, f64>;

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Plan a command: the headset view, the scene snapshot, the command text and/or audio in;
/// the typed response `R` and timings out.
#[utoipa::path(
    post,
    path = "/v1/plan",
    tag = "plan",
    request_body(
        description = "The headset view (JPEG or PNG), the scene snapshot, the command text and optional audio. \
            With audio, the transcript is the command (a typed command is then kept in diagnostics). \
            The image is required when a VLM backend is configured, optional for the embedded interpreter.",
        content(
            (crate::api::PlanMultipartForm = "multipart/form-data"),
            (crate::api::PlanRequestJson = "application/json"),
        )
    ),
    responses(
        (status = 200, description = "The typed response R", body = PlanResponse),
        (status = 400, description = "Malformed request: invalid_json, invalid_multipart, missing_part, unknown_part, duplicate_part, invalid_base64, invalid_scene (with line/column), invalid_image, invalid_command", body = crate::error::ErrorBody),
        (status = 401, description = "unauthorized: a token is configured and the request lacks `Authorization: Bearer TOKEN`", body = crate::error::ErrorBody),
        (status = 413, description = "payload_too_large: the body is over the limit (default 8 MiB)", body = crate::error::ErrorBody),
        (status = 415, description = "unsupported_media_type or unsupported_image_type", body = crate::error::ErrorBody),
        (status = 422, description = "not_understood, no_transcription_backend, empty_transcript, unusable_scene", body = crate::error::ErrorBody),
        (status = 502, description = "The VLM or transcription backend failed: vlm_unreachable, vlm_http_error, vlm_protocol_error, vlm_truncated, vlm_unparseable, vlm_schema_mismatch, vlm_implausible, transcription_*", body = crate::error::ErrorBody),
        (status = 503, description = "overloaded: too many requests in flight; see Retry-After", body = crate::error::ErrorBody,
            headers(("Retry-After" = u32, description = "Seconds to wait"))),
        (status = 504, description = "deadline_exceeded, vlm_timeout or transcription_timeout", body = crate::error::ErrorBody),
    ),
    security((), ("bearer" = []))
)]
pub(crate) async fn plan(
    State(state): State<AppState>,
    Extension(request_id): Extension<RequestId>,
    request: Request,
) -> Response {
    let started = Instant::now();
    let mut timings = Timings::new();
    let input = match read_input(&state, request).await {
        Ok(input) => input,
        Err(e) => return e.into_response(),
    };
    timings.insert("parse".to_owned(), ms_since(started));
    let result = plan_input(&state, &request_id, &input, &mut timings, started).await;
    if let Some(dir) = state.config().save_dir.clone() {
        store::save(dir, request_id.0.clone(), input, result.clone()).await;
    }
    match result {
        Ok(response) => Json(response).into_response(),
        Err(e) => e.into_response(),
    }
}

/// Reads the bounded body and parses it.
async fn read_input(state: &AppState, request: Request) -> Result<PlanInput, ApiError> {
    let kind = input::body_kind(request.headers())?;
    let limit = state.config().body_limit_bytes;
    if let Some(length) = content_length(request.headers())
        && length > limit as u64
    {
        return Err(too_large(limit));
    }
    let (parts, body) = request.into_parts();
    let bytes = read_limited(body, limit).await?;
    match kind {
        BodyKind::Json => input::parse_json(&bytes),
        BodyKind::Multipart => {
            input::parse_multipart(Request::from_parts(parts, Body::from(bytes))).await
        }
    }
}

fn content_length(headers: &HeaderMap) -> Option<u64> {
    headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim().parse().ok())
}

fn too_large(limit: usize) -> ApiError {
    ApiError::new(
        ErrorCode::PayloadTooLarge,
        format!("the request body is larger than the limit of {limit} bytes"),
    )
}

async fn read_limited(body: Body, limit: usize) -> Result<Bytes, ApiError> {
    match Limited::new(body, limit).collect().await {
        Ok(collected) => Ok(collected.to_bytes()),
        Err(e) if e.downcast_ref::<LengthLimitError>().is_some() => Err(too_large(limit)),
        Err(e) => Err(ApiError::new(
            ErrorCode::InvalidMultipart,
            format!("the request body could not be read: {e}"),
        )),
    }
}

/// Everything after parsing: transcription, the backend, diagnostics.
async fn plan_input(
    state: &AppState,
    request_id: &RequestId,
    input: &PlanInput,
    timings: &mut Timings,
    started: Instant,
) -> Result<PlanResponse, ApiError> {
    if input.audio.is_none() && input.command.is_none() {
        return Err(ApiError::new(
            ErrorCode::MissingPart,
            "the request has neither a `command` text nor `audio`",
        )
        .with_field("command"));
    }
    if state.vlm().is_some() && input.image.is_none() {
        return Err(ApiError::new(
            ErrorCode::MissingPart,
            "the VLM backend needs the headset view: send an `image` (JPEG or PNG)",
        )
        .with_field("image"));
    }
    let mut transcript = None;
    let command = match &input.audio {
        Some(audio) => {
            let speech = state.speech().ok_or_else(|| {
                ApiError::new(
                    ErrorCode::NoTranscriptionBackend,
                    "audio came but no transcription backend is configured (set ORCESTRA_ASR_URL to an OpenAI-compatible /v1/audio/transcriptions server, e.g. Whisper on vLLM), or send the command as text",
                )
                .with_field("audio")
            })?;
            let t = Instant::now();
            let text = speech
                .transcribe(audio.bytes.to_vec(), &audio.mime)
                .await
                .map_err(speech_error)?;
            timings.insert("transcription".to_owned(), ms_since(t));
            if text.is_empty() {
                return Err(ApiError::new(
                    ErrorCode::EmptyTranscript,
                    "the transcription of the audio is empty",
                )
                .with_field("audio"));
            }
            transcript = Some(text.clone());
            text
        }
        None => input.command.clone().unwrap_or_default(),
    };

    let mut response = match state.vlm() {
        Some(vlm) => {
            let image = input
                .image
                .clone()
                .ok_or_else(|| ApiError::new(ErrorCode::Internal, "image vanished"))?;
            let budget = vlm.config().max_image_pixels;
            let t = Instant::now();
            let plan = image_prep::plan(&image.bytes, image.format, budget).map_err(image_error)?;
            let prepared = if plan.needs_resize() {
                state
                    .run_cpu(move || image_prep::resize(&image.bytes, image.format, plan))
                    .await?
                    .map_err(image_error)?
            } else {
                image_prep::unchanged(image.bytes, image.format, plan)
            };
            timings.insert("image_prep".to_owned(), ms_since(t));
            let outcome = vlm
                .plan(&prepared, &input.scene, &command)
                .await
                .map_err(vlm_error)?;
            timings.insert("vlm".to_owned(), outcome.elapsed_ms);
            info!(
                attempts = outcome.attempts,
                resized = prepared.resized,
                sent_w = prepared.sent_size.0,
                sent_h = prepared.sent_size.1,
                "VLM answered"
            );
            let mut r = outcome.response;
            r.diagnostics
                .timings_ms
                .insert("image_prep".to_owned(), timings["image_prep"]);
            if r.intent.action == IntentAction::Unknown {
                return Err(ApiError::new(
                    ErrorCode::NotUnderstood,
                    format!(
                        "the VLM did not understand the command: {}",
                        r.diagnostics.text
                    ),
                )
                .with_details(json!({"command": command, "diagnostics": r.diagnostics})));
            }
            r
        }
        None => {
            let scene = input.scene.clone();
            let cmd = command.clone();
            let t = Instant::now();
            let result = state
                .run_cpu(move || orcestra_interpreter::interpret(&cmd, &scene))
                .await?;
            timings.insert("interpreter".to_owned(), ms_since(t));
            result.map_err(interpret_error)?
        }
    };
    finish_diagnostics(&mut response, transcript, input, timings, started);
    Ok(PlanResponse {
        response,
        command,
        timings_ms: timings.clone(),
        request_id: request_id.0.clone(),
    })
}

fn finish_diagnostics(
    response: &mut VlmResponse,
    transcript: Option<String>,
    input: &PlanInput,
    timings: &mut Timings,
    started: Instant,
) {
    let d = &mut response.diagnostics;
    if let (Some(_), Some(typed)) = (&transcript, &input.command) {
        if !d.text.is_empty() {
            d.text.push('\n');
        }
        d.text.push_str(&format!(
            "typed command ignored, the transcript wins: \"{typed}\""
        ));
    }
    if transcript.is_some() {
        d.transcript = transcript;
    }
    if let Some(&t) = timings.get("transcription") {
        d.timings_ms.insert("transcription".to_owned(), t);
    }
    let total = ms_since(started);
    timings.insert("total".to_owned(), total);
    d.timings_ms.insert("total".to_owned(), total);
}

fn image_error(e: ImageError) -> ApiError {
    ApiError::new(ErrorCode::InvalidImage, e.to_string()).with_field("image")
}

fn speech_error(e: SpeechError) -> ApiError {
    let code = match &e {
        SpeechError::Unreachable { .. } => ErrorCode::TranscriptionUnreachable,
        SpeechError::Timeout { .. } => ErrorCode::TranscriptionTimeout,
        SpeechError::Http { .. } => ErrorCode::TranscriptionHttpError,
        SpeechError::Protocol(_) => ErrorCode::TranscriptionProtocolError,
    };
    warn!(error = %e, "transcription failed");
    ApiError::new(code, e.to_string())
}

/// The API error of a VLM failure (502/504).
pub(crate) fn vlm_error(e: VlmError) -> ApiError {
    use crate::extract::ReplyError;
    warn!(error = %e, "VLM failed");
    let message = e.to_string();
    match e {
        VlmError::Unreachable { .. } => ApiError::new(ErrorCode::VlmUnreachable, message),
        VlmError::Timeout { .. } => ApiError::new(ErrorCode::VlmTimeout, message),
        VlmError::Http { status, excerpt } => ApiError::new(ErrorCode::VlmHttpError, message)
            .with_details(json!({"status": status, "body": excerpt})),
        VlmError::Protocol(_) => ApiError::new(ErrorCode::VlmProtocolError, message),
        VlmError::Truncated { .. } => ApiError::new(ErrorCode::VlmTruncated, message),
        VlmError::Reply { error, attempts } => {
            let details = json!({"attempts": attempts});
            match error {
                ReplyError::NoJson { .. } => {
                    ApiError::new(ErrorCode::VlmUnparseable, message).with_details(details)
                }
                ReplyError::Schema {
                    field,
                    line,
                    column,
                    ..
                } => {
                    let mut err =
                        ApiError::new(ErrorCode::VlmSchemaMismatch, message).with_details(details);
                    if let Some(f) = field {
                        err = err.with_field(f);
                    }
                    if let (Some(l), Some(c)) = (line, column) {
                        err = err.with_position(l, c);
                    }
                    err
                }
                ReplyError::Implausible { field, .. } => {
                    ApiError::new(ErrorCode::VlmImplausible, message)
                        .with_field(field)
                        .with_details(details)
                }
            }
        }
    }
}

fn interpret_error(e: InterpretError) -> ApiError {
    match e {
        InterpretError::NotUnderstood { command, reason } => ApiError::new(
            ErrorCode::NotUnderstood,
            format!("the command was not understood: {reason}"),
        )
        .with_details(json!({
            "command": command,
            "reason": reason,
            "source": "embedded_interpreter",
        })),
        InterpretError::InvalidScene { reason } => ApiError::new(
            ErrorCode::UnusableScene,
            format!("the scene is unusable: {reason}"),
        )
        .with_field("scene"),
    }
}

/// Liveness and which backends are configured.
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "meta",
    responses(
        (status = 200, description = "The gateway is up", body = Health),
        (status = 401, description = "unauthorized", body = crate::error::ErrorBody),
    ),
    security((), ("bearer" = []))
)]
pub(crate) async fn healthz(State(state): State<AppState>) -> Json<Health> {
    let vlm = state.vlm();
    let speech = state.speech();
    Json(Health {
        status: "ok".to_owned(),
        version: env!("CARGO_PKG_VERSION").to_owned(),
        vlm: BackendHealth {
            configured: vlm.is_some(),
            model: vlm.map(|v| v.model().to_owned()),
        },
        transcription: BackendHealth {
            configured: speech.is_some(),
            model: speech.map(|s| s.model().to_owned()),
        },
        plan_source: if vlm.is_some() {
            "vlm"
        } else {
            "embedded_interpreter"
        }
        .to_owned(),
    })
}

/// This API as an OpenAPI 3.1 document.
#[utoipa::path(
    get,
    path = "/openapi.json",
    tag = "meta",
    responses(
        (status = 200, description = "The OpenAPI document", content_type = "application/json", body = Object),
        (status = 401, description = "unauthorized", body = crate::error::ErrorBody),
    ),
    security((), ("bearer" = []))
)]
pub(crate) async fn openapi_json(State(state): State<AppState>) -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        state.openapi_bytes(),
    )
        .into_response()
}

/// 404 for unknown routes.
pub(crate) async fn not_found() -> ApiError {
    ApiError::new(
        ErrorCode::NotFound,
        "no such route: the gateway serves POST /v1/plan, GET /healthz and GET /openapi.json",
    )
}

/// 405 for known routes with another method.
pub(crate) async fn method_not_allowed() -> ApiError {
    ApiError::new(
        ErrorCode::MethodNotAllowed,
        "this route does not take that method",
    )
}
