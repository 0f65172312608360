//! Why a request failed: on the client side, on the way, or refused by the gateway.

use orcestra_gateway_api::{ErrorCode, ErrorDetail};

/// Why a plan request failed on the client side or was refused by the gateway.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClientError {
    /// The gateway URL is not `http(s)://HOST[:PORT]`.
    #[error("not a gateway URL: `{0}` (expected http://HOST:PORT)")]
    InvalidUrl(String),
    /// An `https://` gateway, but this build has no TLS (the crate's `tls` feature).
    #[error("`{0}` needs TLS, which this build leaves out (orcestra-gateway-client feature `tls`)")]
    TlsNotBuilt(String),
    /// A blocking call was made from inside an async runtime (use [`crate::GatewayClient`]
    /// there).
    #[error("the blocking gateway client cannot run here: {0}")]
    InsideAsyncRuntime(String),
    /// The blocking client's own runtime could not start (the OS refused its resources).
    #[error("the blocking gateway client has no runtime: {0}")]
    Runtime(String),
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
