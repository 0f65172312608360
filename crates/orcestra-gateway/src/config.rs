//! Gateway configuration: defaults, environment variables and builder-style setters.
//!
//! | variable | meaning | default |
//! |---|---|---|
//! | `ORCESTRA_GATEWAY_BIND` | listen address | `127.0.0.1:8787` |
//! | `ORCESTRA_GATEWAY_TOKEN` | bearer token every request must carry | none |
//! | `ORCESTRA_GATEWAY_ALLOW_REMOTE` | `1`/`true`: allow a non-loopback bind (needs the token too) | off |
//! | `ORCESTRA_GATEWAY_BODY_LIMIT_BYTES` | request body limit | 8 MiB |
//! | `ORCESTRA_GATEWAY_MAX_CONCURRENCY` | plan requests in flight before 503 | 64 |
//! | `ORCESTRA_GATEWAY_DEADLINE` | per-request deadline (`45s`, `500ms`) | 45 s |
//! | `ORCESTRA_GATEWAY_SAVE_DIR` | folder that keeps every request and answer | none (nothing written) |
//! | `ORCESTRA_VLM_URL` | OpenAI-compatible base URL (`http://host:8000` or `.../v1`); unset: offline interpreter | none |
//! | `ORCESTRA_VLM_MODEL` | served model name | `Qwen/Qwen3-VL-8B-Instruct` |
//! | `ORCESTRA_VLM_API_KEY` | bearer key for the VLM server | none |
//! | `ORCESTRA_VLM_CONNECT_TIMEOUT` | TCP/TLS connect timeout | 3 s |
//! | `ORCESTRA_VLM_READ_TIMEOUT` | time for one whole completion reply | 30 s |
//! | `ORCESTRA_VLM_MAX_IMAGE_PIXELS` | pixel budget of the image sent | 1 638 400 (1280×1280) |
//! | `ORCESTRA_VLM_MAX_TOKENS` | `max_tokens` of a completion | 1024 |
//! | `ORCESTRA_ASR_URL` | OpenAI-compatible base URL serving `/v1/audio/transcriptions` | none |
//! | `ORCESTRA_ASR_MODEL` | transcription model | `openai/whisper-large-v3-turbo` |
//! | `ORCESTRA_ASR_API_KEY` | bearer key for the transcription server | none |
//! | `ORCESTRA_ASR_LANGUAGE` | spoken language (ISO 639-1) | `en` |
//! | `ORCESTRA_ASR_TIMEOUT` | time for one transcription | 30 s |
//!
//! Durations are written `250ms`, `30s` or `2m`; a bare number means seconds.

use std::net::{Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::Duration;

/// Default listen address: loopback only.
pub const DEFAULT_BIND: SocketAddr =
    SocketAddr::new(std::net::IpAddr::V4(Ipv4Addr::LOCALHOST), 8787);
/// Default request body limit, bytes (8 MiB).
pub const DEFAULT_BODY_LIMIT_BYTES: usize = 8 * 1024 * 1024;
/// Default number of plan requests in flight.
pub const DEFAULT_MAX_CONCURRENCY: usize = 64;
/// Default per-request deadline.
pub const DEFAULT_REQUEST_DEADLINE: Duration = Duration::from_secs(45);
/// Default VLM model name (as vLLM/SGLang serve it).
pub const DEFAULT_VLM_MODEL: &str = "Qwen/Qwen3-VL-8B-Instruct";
/// Default pixel budget of the image sent to the VLM (1280 × 1280).
pub use orcestra_gateway_api::image_size::DEFAULT_MAX_IMAGE_PIXELS;
/// Default transcription model.
pub const DEFAULT_ASR_MODEL: &str = "openai/whisper-large-v3-turbo";

/// Why a configuration value was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    /// A variable or flag holds a value that does not parse.
    #[error("{name}: cannot use `{value}`: {expected}")]
    Invalid {
        /// Variable or flag name.
        name: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
}

/// The OpenAI-compatible VLM backend (Qwen3-VL on vLLM or SGLang).
#[derive(Debug, Clone, PartialEq)]
pub struct VlmConfig {
    /// Base URL: `http://host:8000` or `http://host:8000/v1` (`/v1/chat/completions` is
    /// appended as needed).
    pub base_url: String,
    /// Model name as served (`--served-model-name`, default the HF id).
    pub model: String,
    /// Bearer key, when the server wants one (`vllm serve --api-key`).
    pub api_key: Option<String>,
    /// TCP connect timeout.
    pub connect_timeout: Duration,
    /// Time allowed for one whole completion reply (per attempt).
    pub read_timeout: Duration,
    /// Pixel budget of the image sent; both sides are multiples of 32.
    pub max_image_pixels: u64,
    /// `max_tokens` of each completion.
    pub max_tokens: u32,
}

impl VlmConfig {
    /// A backend at `base_url` with default model, timeouts and budget.
    pub fn new(base_url: impl Into<String>) -> Self {
        VlmConfig {
            base_url: base_url.into(),
            model: DEFAULT_VLM_MODEL.to_owned(),
            api_key: None,
            connect_timeout: Duration::from_secs(3),
            read_timeout: Duration::from_secs(30),
            max_image_pixels: DEFAULT_MAX_IMAGE_PIXELS,
            max_tokens: 1024,
        }
    }

    /// Sets the model name.
    pub fn with_model(mut self, model: impl Into<String>) -> Self {
        self.model = model.into();
        self
    }

    /// Sets the API key.
    pub fn with_api_key(mut self, key: Option<String>) -> Self {
        self.api_key = key;
        self
    }

    /// Sets the connect timeout.
    pub fn with_connect_timeout(mut self, timeout: Duration) -> Self {
        self.connect_timeout = timeout;
        self
    }

    /// Sets the reply (read) timeout.
    pub fn with_read_timeout(mut self, timeout: Duration) -> Self {
        self.read_timeout = timeout;
        self
    }

    /// Sets the pixel budget of the image sent.
    pub fn with_max_image_pixels(mut self, pixels: u64) -> Self {
        self.max_image_pixels = pixels;
        self
    }

    /// The chat completions endpoint.
    pub fn chat_completions_url(&self) -> String {
        endpoint(&self.base_url, "chat/completions")
    }
}

/// The OpenAI-compatible transcription backend (Whisper on vLLM).
#[derive(Debug, Clone, PartialEq)]
pub struct TranscriptionConfig {
    /// Base URL: `http://host:8001` or `http://host:8001/v1`.
    pub base_url: String,
    /// Model name as served.
    pub model: String,
    /// Bearer key, when the server wants one.
    pub api_key: Option<String>,
    /// Spoken language (ISO 639-1), sent as `language`.
    pub language: Option<String>,
    /// Time allowed for one transcription, connect included.
    pub timeout: Duration,
}

impl TranscriptionConfig {
    /// A backend at `base_url` with the default model, English, 30 s.
    pub fn new(base_url: impl Into<String>) -> Self {
        TranscriptionConfig {
            base_url: base_url.into(),
            model: DEFAULT_ASR_MODEL.to_owned(),
            api_key: None,
            language: Some("en".to_owned()),
            timeout: Duration::from_secs(30),
        }
    }

    /// Sets the model name.
    pub fn with_model(mut self, model: impl Into<String>) -> Self {
        self.model = model.into();
        self
    }

    /// Sets the timeout.
    pub fn with_timeout(mut self, timeout: Duration) -> Self {
        self.timeout = timeout;
        self
    }

    /// The transcriptions endpoint.
    pub fn transcriptions_url(&self) -> String {
        endpoint(&self.base_url, "audio/transcriptions")
    }
}

/// `base` + `/v1/` + `path`, accepting a base with or without `/v1` and trailing slashes.
fn endpoint(base: &str, path: &str) -> String {
    let base = base.trim_end_matches('/');
    if base.ends_with("/v1") {
        format!("{base}/{path}")
    } else {
        format!("{base}/v1/{path}")
    }
}

/// Everything the gateway server needs.
#[derive(Debug, Clone, PartialEq)]
pub struct GatewayConfig {
    /// Listen address ([`DEFAULT_BIND`], loopback).
    pub bind: SocketAddr,
    /// Allow a non-loopback address (the explicit flag); a token is required as well.
    pub allow_non_loopback: bool,
    /// Bearer token; when set every request needs `Authorization: Bearer TOKEN`.
    pub token: Option<String>,
    /// Request body limit, bytes; larger bodies get 413.
    pub body_limit_bytes: usize,
    /// Plan requests in flight; one more gets 503 with `Retry-After`.
    pub max_concurrency: usize,
    /// Seconds a refused client is told to wait (`Retry-After`).
    pub retry_after_secs: u32,
    /// Whole-request deadline (body upload included); past it: 504.
    pub request_deadline: Duration,
    /// The VLM backend; `None`: the embedded interpreter answers.
    pub vlm: Option<VlmConfig>,
    /// The transcription backend; `None`: audio is refused with 422.
    pub transcription: Option<TranscriptionConfig>,
    /// Folder that keeps each request's inputs and answer; `None`: nothing is written.
    pub save_dir: Option<PathBuf>,
}

impl Default for GatewayConfig {
    fn default() -> Self {
        GatewayConfig {
            bind: DEFAULT_BIND,
            allow_non_loopback: false,
            token: None,
            body_limit_bytes: DEFAULT_BODY_LIMIT_BYTES,
            max_concurrency: DEFAULT_MAX_CONCURRENCY,
            retry_after_secs: 1,
            request_deadline: DEFAULT_REQUEST_DEADLINE,
            vlm: None,
            transcription: None,
            save_dir: None,
        }
    }
}

impl GatewayConfig {
    /// The defaults overridden by the `ORCESTRA_*` environment variables (module docs).
    pub fn from_env() -> Result<Self, ConfigError> {
        Self::from_lookup(|name| std::env::var(name).ok())
    }

    /// As [`GatewayConfig::from_env`], reading variables through `lookup` (for tests).
    /// Empty values count as unset.
    pub fn from_lookup(lookup: impl Fn(&str) -> Option<String>) -> Result<Self, ConfigError> {
        let get = |name: &str| lookup(name).filter(|v| !v.trim().is_empty());
        let mut config = GatewayConfig::default();
        if let Some(v) = get("ORCESTRA_GATEWAY_BIND") {
            config.bind = parse_value(
                "ORCESTRA_GATEWAY_BIND",
                &v,
                "an address like 127.0.0.1:8787",
            )?;
        }
        config.token = get("ORCESTRA_GATEWAY_TOKEN");
        if let Some(v) = get("ORCESTRA_GATEWAY_ALLOW_REMOTE") {
            config.allow_non_loopback = parse_bool("ORCESTRA_GATEWAY_ALLOW_REMOTE", &v)?;
        }
        if let Some(v) = get("ORCESTRA_GATEWAY_BODY_LIMIT_BYTES") {
            config.body_limit_bytes =
                parse_positive("ORCESTRA_GATEWAY_BODY_LIMIT_BYTES", &v)? as usize;
        }
        if let Some(v) = get("ORCESTRA_GATEWAY_MAX_CONCURRENCY") {
            config.max_concurrency =
                parse_positive("ORCESTRA_GATEWAY_MAX_CONCURRENCY", &v)? as usize;
        }
        if let Some(v) = get("ORCESTRA_GATEWAY_DEADLINE") {
            config.request_deadline = parse_duration_named("ORCESTRA_GATEWAY_DEADLINE", &v)?;
        }
        config.save_dir = get("ORCESTRA_GATEWAY_SAVE_DIR").map(PathBuf::from);

        if let Some(url) = get("ORCESTRA_VLM_URL") {
            let mut vlm = VlmConfig::new(url.trim());
            if let Some(m) = get("ORCESTRA_VLM_MODEL") {
                vlm.model = m;
            }
            vlm.api_key = get("ORCESTRA_VLM_API_KEY");
            if let Some(v) = get("ORCESTRA_VLM_CONNECT_TIMEOUT") {
                vlm.connect_timeout = parse_duration_named("ORCESTRA_VLM_CONNECT_TIMEOUT", &v)?;
            }
            if let Some(v) = get("ORCESTRA_VLM_READ_TIMEOUT") {
                vlm.read_timeout = parse_duration_named("ORCESTRA_VLM_READ_TIMEOUT", &v)?;
            }
            if let Some(v) = get("ORCESTRA_VLM_MAX_IMAGE_PIXELS") {
                vlm.max_image_pixels = parse_positive("ORCESTRA_VLM_MAX_IMAGE_PIXELS", &v)?;
            }
            if let Some(v) = get("ORCESTRA_VLM_MAX_TOKENS") {
                let n = parse_positive("ORCESTRA_VLM_MAX_TOKENS", &v)?;
                vlm.max_tokens = u32::try_from(n).map_err(|_| {
                    invalid("ORCESTRA_VLM_MAX_TOKENS", &v, "a positive 32-bit integer")
                })?;
            }
            config.vlm = Some(vlm);
        }
        if let Some(url) = get("ORCESTRA_ASR_URL") {
            let mut asr = TranscriptionConfig::new(url.trim());
            if let Some(m) = get("ORCESTRA_ASR_MODEL") {
                asr.model = m;
            }
            asr.api_key = get("ORCESTRA_ASR_API_KEY");
            if let Some(l) = get("ORCESTRA_ASR_LANGUAGE") {
                asr.language = Some(l);
            }
            if let Some(v) = get("ORCESTRA_ASR_TIMEOUT") {
                asr.timeout = parse_duration_named("ORCESTRA_ASR_TIMEOUT", &v)?;
            }
            config.transcription = Some(asr);
        }
        Ok(config)
    }

    /// Sets the listen address.
    pub fn with_bind(mut self, bind: SocketAddr) -> Self {
        self.bind = bind;
        self
    }

    /// Allows (or forbids) a non-loopback listen address; a token is required as well.
    pub fn with_allow_non_loopback(mut self, allow: bool) -> Self {
        self.allow_non_loopback = allow;
        self
    }

    /// Sets the bearer token.
    pub fn with_token(mut self, token: Option<String>) -> Self {
        self.token = token;
        self
    }

    /// Sets the request body limit, bytes.
    pub fn with_body_limit_bytes(mut self, bytes: usize) -> Self {
        self.body_limit_bytes = bytes;
        self
    }

    /// Sets the number of plan requests in flight.
    pub fn with_max_concurrency(mut self, n: usize) -> Self {
        self.max_concurrency = n.max(1);
        self
    }

    /// Sets the per-request deadline.
    pub fn with_request_deadline(mut self, deadline: Duration) -> Self {
        self.request_deadline = deadline;
        self
    }

    /// Sets (or clears) the VLM backend.
    pub fn with_vlm(mut self, vlm: Option<VlmConfig>) -> Self {
        self.vlm = vlm;
        self
    }

    /// Sets (or clears) the transcription backend.
    pub fn with_transcription(mut self, transcription: Option<TranscriptionConfig>) -> Self {
        self.transcription = transcription;
        self
    }

    /// Sets (or clears) the folder that keeps requests and answers.
    pub fn with_save_dir(mut self, dir: Option<PathBuf>) -> Self {
        self.save_dir = dir;
        self
    }
}

/// Parses a duration: `250ms`, `30s`, `2m`; a bare number is seconds (fractions allowed).
pub fn parse_duration(text: &str) -> Option<Duration> {
    let t = text.trim();
    let (number, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 60.0)
    } else {
        (t, 1.0)
    };
    let value: f64 = number.trim().parse().ok()?;
    let secs = value * scale;
    (secs.is_finite() && secs > 0.0 && secs < 1e9).then(|| Duration::from_secs_f64(secs))
}

fn invalid(name: &str, value: &str, expected: &'static str) -> ConfigError {
    ConfigError::Invalid {
        name: name.to_owned(),
        value: value.to_owned(),
        expected,
    }
}

fn parse_duration_named(name: &str, value: &str) -> Result<Duration, ConfigError> {
    parse_duration(value).ok_or_else(|| {
        invalid(
            name,
            value,
            "a positive duration like 250ms, 30s or 2m (bare numbers are seconds)",
        )
    })
}

fn parse_positive(name: &str, value: &str) -> Result<u64, ConfigError> {
    match value.trim().parse::<u64>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(invalid(name, value, "a positive integer")),
    }
}

fn parse_bool(name: &str, value: &str) -> Result<bool, ConfigError> {
    match value.trim().to_ascii_lowercase().as_str() {
        "1" | "true" | "yes" | "on" => Ok(true),
        "0" | "false" | "no" | "off" => Ok(false),
        _ => Err(invalid(name, value, "true or false")),
    }
}

fn parse_value<T: std::str::FromStr>(
    name: &str,
    value: &str,
    expected: &'static str,
) -> Result<T, ConfigError> {
    value
        .trim()
        .parse()
        .map_err(|_| invalid(name, value, expected))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn endpoints_accept_bases_with_and_without_v1() {
        assert_eq!(
            VlmConfig::new("http://h:8000").chat_completions_url(),
            "http://h:8000/v1/chat/completions"
        );
        assert_eq!(
            VlmConfig::new("http://h:8000/v1/").chat_completions_url(),
            "http://h:8000/v1/chat/completions"
        );
        assert_eq!(
            TranscriptionConfig::new("http://h:8001/").transcriptions_url(),
            "http://h:8001/v1/audio/transcriptions"
        );
    }

    #[test]
    fn durations_parse_with_units() {
        assert_eq!(parse_duration("250ms"), Some(Duration::from_millis(250)));
        assert_eq!(parse_duration("30s"), Some(Duration::from_secs(30)));
        assert_eq!(parse_duration("2m"), Some(Duration::from_secs(120)));
        assert_eq!(parse_duration("1.5"), Some(Duration::from_millis(1500)));
        assert_eq!(parse_duration("-1s"), None);
        assert_eq!(parse_duration("soon"), None);
    }

    #[test]
    fn environment_overrides_defaults_and_bad_values_are_named() {
        let vars: HashMap<&str, &str> = [
            ("ORCESTRA_VLM_URL", "http://127.0.0.1:8000/v1"),
            ("ORCESTRA_VLM_MODEL", "Qwen/Qwen3-VL-4B-Instruct"),
            ("ORCESTRA_VLM_READ_TIMEOUT", "12s"),
            ("ORCESTRA_ASR_URL", "http://127.0.0.1:8001"),
            ("ORCESTRA_GATEWAY_MAX_CONCURRENCY", "8"),
            ("ORCESTRA_GATEWAY_TOKEN", ""),
        ]
        .into();
        let config = GatewayConfig::from_lookup(|k| vars.get(k).map(|v| (*v).to_owned())).unwrap();
        let vlm = config.vlm.unwrap();
        assert_eq!(vlm.model, "Qwen/Qwen3-VL-4B-Instruct");
        assert_eq!(vlm.read_timeout, Duration::from_secs(12));
        assert_eq!(config.max_concurrency, 8);
        assert_eq!(config.token, None);
        assert!(config.transcription.is_some());
        assert_eq!(config.bind, DEFAULT_BIND);

        let bad = GatewayConfig::from_lookup(|k| {
            (k == "ORCESTRA_GATEWAY_DEADLINE").then(|| "soon".to_owned())
        });
        assert!(
            matches!(bad, Err(ConfigError::Invalid { name, .. }) if name == "ORCESTRA_GATEWAY_DEADLINE")
        );
    }
}
