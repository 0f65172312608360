//! Errors: the typed error body every failed request answers with (its types are
//! `orcestra-gateway-api`'s, re-exported), and the server's own errors.
//!
//! Every failed request gets `{"error": {"code": "...", "message": "..."}}` (plus `field`,
//! `line`, `column` or `details` where they help) and the status of its [`ErrorCode`].

use std::net::SocketAddr;

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
pub use orcestra_gateway_api::error::{ErrorBody, ErrorCode, ErrorDetail};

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

/// The HTTP status of a code (every code's status is a valid one; 500 otherwise).
pub fn status_of(code: ErrorCode) -> StatusCode {
    StatusCode::from_u16(code.http_status()).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR)
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = status_of(self.detail.code);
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
    fn codes_answer_with_their_http_statuses() {
        assert_eq!(
            status_of(ErrorCode::NoTranscriptionBackend),
            StatusCode::UNPROCESSABLE_ENTITY
        );
        assert_eq!(
            status_of(ErrorCode::VlmTimeout),
            StatusCode::GATEWAY_TIMEOUT
        );
        assert_eq!(status_of(ErrorCode::VlmHttpError), StatusCode::BAD_GATEWAY);
        assert_eq!(
            status_of(ErrorCode::Internal),
            StatusCode::INTERNAL_SERVER_ERROR
        );
    }
}
