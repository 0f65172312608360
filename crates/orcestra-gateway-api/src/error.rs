//! The error body: every failed request answers `{"error": {"code": "...", "message": "..."}}`
//! (plus `field`, `line`, `column` or `details` where they help) with the HTTP status of its
//! [`ErrorCode`].

use serde::{Deserialize, Serialize};

/// The machine-readable code of a failed request; each has one HTTP status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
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
    pub fn http_status(self) -> u16 {
        use ErrorCode::*;
        match self {
            Unauthorized => 401,
            NotFound => 404,
            MethodNotAllowed => 405,
            PayloadTooLarge => 413,
            UnsupportedMediaType | UnsupportedImageType => 415,
            InvalidJson | InvalidMultipart | MissingPart | UnknownPart | DuplicatePart
            | InvalidBase64 | InvalidScene | InvalidImage | InvalidCommand => 400,
            NoTranscriptionBackend | EmptyTranscript | NotUnderstood | UnusableScene => 422,
            VlmUnreachable
            | VlmHttpError
            | VlmProtocolError
            | VlmTruncated
            | VlmUnparseable
            | VlmSchemaMismatch
            | VlmImplausible
            | TranscriptionUnreachable
            | TranscriptionHttpError
            | TranscriptionProtocolError => 502,
            VlmTimeout | TranscriptionTimeout | DeadlineExceeded => 504,
            Overloaded => 503,
            Internal => 500,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ErrorBody {
    /// What went wrong.
    pub error: ErrorDetail,
}

/// What went wrong, machine- and human-readable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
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
    #[cfg_attr(feature = "openapi", schema(value_type = Option<Object>))]
    pub details: Option<serde_json::Value>,
}

/// An error with its sources (`error sending request: connection refused`): how both sides
/// of the wire put a transport failure into a message.
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let s_text = s.to_string();
        if !text.contains(&s_text) {
            text.push_str(": ");
            text.push_str(&s_text);
        }
        source = s.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_snake_case_with_their_statuses() {
        assert_eq!(ErrorCode::VlmTruncated.as_str(), "vlm_truncated");
        assert_eq!(ErrorCode::NoTranscriptionBackend.http_status(), 422);
        assert_eq!(ErrorCode::VlmTimeout.http_status(), 504);
        assert_eq!(ErrorCode::VlmHttpError.http_status(), 502);
        assert_eq!(ErrorCode::Overloaded.http_status(), 503);
    }

    #[test]
    fn an_error_body_round_trips_and_skips_absent_extras() {
        let text = r#"{"error":{"code":"invalid_scene","message":"bad","line":3,"column":7}}"#;
        let body: ErrorBody = serde_json::from_str(text).unwrap();
        assert_eq!(body.error.code, ErrorCode::InvalidScene);
        assert_eq!((body.error.line, body.error.column), (Some(3), Some(7)));
        assert_eq!(body.error.field, None);
        assert_eq!(serde_json::to_string(&body).unwrap(), text);
    }

    #[test]
    fn an_error_chain_names_each_source_once() {
        #[derive(Debug)]
        struct Outer(std::io::Error);
        impl std::fmt::Display for Outer {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("error sending request")
            }
        }
        impl std::error::Error for Outer {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.0)
            }
        }
        let refused = std::io::Error::new(std::io::ErrorKind::ConnectionRefused, "refused");
        assert_eq!(
            error_chain(&Outer(refused)),
            "error sending request: refused"
        );
    }
}
