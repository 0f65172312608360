//! Errors: the typed codes every failed request answers with, and the server's own errors.
//!
//! Every failed request gets `{"error": {"code": "...", "message": "..."}}` (plus `field`,
//! `line`, `column` or `details` where they help) and the status of its [`ErrorCode`].

use std::net::SocketAddr;

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// The machine-readable code of a failed request; each has one HTTP status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ErrorCode {
    /// 401: no or wrong `Authorization: Bearer` token.
    Unauthorized,
    /// 404: no such route.
    NotFound,
    /// 405: the route exists with another method.
    MethodNotAllowed,
    /// 413: the body is over the limit.
    PayloadTooLarge,
    /// 415: the body is neither `multipart/form-data` nor `application/json`.
    UnsupportedMediaType,
    /// 415: the image is neither JPEG nor PNG.
    UnsupportedImageType,
    /// 400: the JSON body does not parse or has the wrong shape.
    InvalidJson,
    /// 400: the multipart body does not parse.
    InvalidMultipart,
    /// 400: a required part or field is missing.
    MissingPart,
    /// 400: a multipart part this API does not know.
    UnknownPart,
    /// 400: a part came twice.
    DuplicatePart,
    /// 400: a base64 field does not decode.
    InvalidBase64,
    /// 400: the scene snapshot does not parse (line and column given).
    InvalidScene,
    /// 400: the image does not decode.
    InvalidImage,
    /// 400: the command text is unusable (not UTF-8, too long).
    InvalidCommand,
    /// 422: audio came but no transcription backend is configured.
    NoTranscriptionBackend,
    /// 422: the transcription came back empty.
    EmptyTranscript,
    /// 422: the command was not understood (interpreter or VLM `intent: unknown`).
    NotUnderstood,
    /// 422: the scene holds numbers the interpreter cannot use.
    UnusableScene,
    /// 502: the VLM server refused the connection or could not be reached.
    VlmUnreachable,
    /// 502: the VLM server answered with an HTTP error status.
    VlmHttpError,
    /// 502: the VLM reply is not an OpenAI chat completion.
    VlmProtocolError,
    /// 502: the VLM stopped at `max_tokens` (`finish_reason: "length"`).
    VlmTruncated,
    /// 502: no JSON object in the VLM reply, even after the retry.
    VlmUnparseable,
    /// 502: the VLM's JSON is not a valid response `R`, even after the retry.
    VlmSchemaMismatch,
    /// 502: the VLM's `R` is schema-valid nonsense (the field is named).
    VlmImplausible,
    /// 504: the VLM did not answer within its read timeout.
    VlmTimeout,
    /// 502: the transcription server could not be reached.
    TranscriptionUnreachable,
    /// 502: the transcription server answered with an HTTP error status.
    TranscriptionHttpError,
    /// 502: the transcription reply has no `text`.
    TranscriptionProtocolError,
    /// 504: the transcription server did not answer in time.
    TranscriptionTimeout,
    /// 503: too many requests in flight; retry after `Retry-After` seconds.
    Overloaded,
    /// 504: the request took longer than the gateway's deadline.
    DeadlineExceeded,
    /// 500: a bug in the gateway.
    Internal,
}

impl ErrorCode {
    /// The HTTP status this code is answered with.
    pub fn status(self) -> StatusCode {
        use ErrorCode::*;
        match self {
            Unauthorized => StatusCode::UNAUTHORIZED,
            NotFound => StatusCode::NOT_FOUND,
            MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            PayloadTooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            UnsupportedMediaType | UnsupportedImageType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            InvalidJson | InvalidMultipart | MissingPart | UnknownPart | DuplicatePart
            | InvalidBase64 | InvalidScene | InvalidImage | InvalidCommand => {
                StatusCode::BAD_REQUEST
            }
            NoTranscriptionBackend | EmptyTranscript | NotUnderstood | UnusableScene => {
                StatusCode::UNPROCESSABLE_ENTITY
            }
            VlmUnreachable
            | VlmHttpError
            | VlmProtocolError
            | VlmTruncated
            | VlmUnparseable
            | VlmSchemaMismatch
            | VlmImplausible
            | TranscriptionUnreachable
            | TranscriptionHttpError
            | TranscriptionProtocolError => StatusCode::BAD_GATEWAY,
            VlmTimeout | TranscriptionTimeout | DeadlineExceeded => StatusCode::GATEWAY_TIMEOUT,
            Overloaded => StatusCode::SERVICE_UNAVAILABLE,
            Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The code as written in JSON (`vlm_truncated`).
    pub fn as_str(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default()
    }
}

impl std::fmt::Display for ErrorCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.as_str())
    }
}

/// The body of every failed request: `{"error": {...}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ErrorBody {
    /// What went wrong.
    pub error: ErrorDetail,
}

/// What went wrong, machine- and human-readable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ErrorDetail {
    /// Typed code; decides the HTTP status.
    pub code: ErrorCode,
    /// One or two sentences for a person.
    pub message: String,
    /// The offending field or part (`scene`, `groundings[0].confidence`), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// 1-based line in the offending JSON, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// 1-based column in the offending JSON, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<usize>,
    /// More context: the interpreter's reason, the transcript, the model's diagnostics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>)]
    pub details: Option<serde_json::Value>,
}

/// A failed request on its way out: code, message and the optional extras.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// The body (boxed: errors travel in `Result`s).
    pub detail: Box<ErrorDetail>,
    /// `Retry-After` seconds (503 only).
    pub retry_after_secs: Option<u32>,
}

impl ApiError {
    /// An error with a code and message.
    pub fn new(code: ErrorCode, message: impl Into<String>) -> Self {
        ApiError {
            detail: Box::new(ErrorDetail {
                code,
                message: message.into(),
                field: None,
                line: None,
                column: None,
                details: None,
            }),
            retry_after_secs: None,
        }
    }

    /// Names the offending field.
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.detail.field = Some(field.into());
        self
    }

    /// Gives the line and column in the offending JSON.
    pub fn with_position(mut self, line: usize, column: usize) -> Self {
        self.detail.line = Some(line);
        self.detail.column = Some(column);
        self
    }

    /// Attaches more context.
    pub fn with_details(mut self, details: serde_json::Value) -> Self {
        self.detail.details = Some(details);
        self
    }

    /// The code.
    pub fn code(&self) -> ErrorCode {
        self.detail.code
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.detail.code, self.detail.message)
    }
}

impl std::error::Error for ApiError {}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.detail.code.status();
        let body = ErrorBody {
            error: *self.detail,
        };
        let mut response = (status, axum::Json(body)).into_response();
        let headers = response.headers_mut();
        if let Some(secs) = self.retry_after_secs {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(secs));
        }
        if status == StatusCode::UNAUTHORIZED {
            headers.insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

/// Why the gateway server could not start or stopped.
#[derive(Debug, thiserror::Error)]
pub enum GatewayError {
    /// A non-loopback address was asked for without the explicit permission.
    #[error(
        "refusing to listen on {addr}: not a loopback address; allow it explicitly (allow_non_loopback / --allow-remote) and set a bearer token"
    )]
    NonLoopbackNotAllowed {
        /// The address.
        addr: SocketAddr,
    },
    /// A non-loopback address was allowed but no bearer token is set.
    #[error(
        "refusing to listen on {addr} without a bearer token: set a token (ORCESTRA_GATEWAY_TOKEN / --token)"
    )]
    NonLoopbackWithoutToken {
        /// The address.
        addr: SocketAddr,
    },
    /// The configuration is unusable (an empty token, a zero limit).
    #[error("invalid gateway configuration: {0}")]
    InvalidConfig(String),
    /// The listen socket could not be opened or served.
    #[error("gateway socket {addr}: {source}")]
    Io {
        /// The address.
        addr: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// An HTTP client for a backend could not be built.
    #[error("cannot build the HTTP client: {0}")]
    HttpClient(String),
    /// The server task ended abnormally.
    #[error("gateway task failed: {0}")]
    Task(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_snake_case_with_their_statuses() {
        assert_eq!(ErrorCode::VlmTruncated.as_str(), "vlm_truncated");
        assert_eq!(
            ErrorCode::NoTranscriptionBackend.status(),
            StatusCode::UNPROCESSABLE_ENTITY
        );
        assert_eq!(ErrorCode::VlmTimeout.status(), StatusCode::GATEWAY_TIMEOUT);
        assert_eq!(ErrorCode::VlmHttpError.status(), StatusCode::BAD_GATEWAY);
    }
}
