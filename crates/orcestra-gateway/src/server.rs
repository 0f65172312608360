//! The axum server: state, middleware (request ids and tracing, bearer auth, admission with
//! the concurrency limit and the deadline), binding rules, `serve` and `spawn`.

use std::future::Future;
use std::net::{Ipv4Addr, SocketAddr};
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{HeaderValue, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use tokio::net::TcpListener;
use tokio::sync::{Semaphore, oneshot};
use tokio::task::JoinHandle;
use tracing::{Instrument, info, info_span, warn};

use crate::config::GatewayConfig;
use crate::error::{ApiError, ErrorCode, GatewayError};
use crate::routes;
use crate::speech::SpeechClient;
use crate::vlm_client::VlmClient;

/// The header carrying the request id (taken from the client when well-formed, else made).
pub const REQUEST_ID_HEADER: &str = "x-request-id";

/// The id of one request (in the request's extensions).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RequestId(pub String);

struct Inner {
    config: GatewayConfig,
    vlm: Option<VlmClient>,
    speech: Option<SpeechClient>,
    in_flight: Arc<Semaphore>,
    cpu: Arc<Semaphore>,
    openapi: Bytes,
}

/// Shared server state.
#[derive(Clone)]
pub(crate) struct AppState(Arc<Inner>);

impl AppState {
    pub(crate) fn config(&self) -> &GatewayConfig {
        &self.0.config
    }

    pub(crate) fn vlm(&self) -> Option<&VlmClient> {
        self.0.vlm.as_ref()
    }

    pub(crate) fn speech(&self) -> Option<&SpeechClient> {
        self.0.speech.as_ref()
    }

    pub(crate) fn openapi_bytes(&self) -> Bytes {
        self.0.openapi.clone()
    }

    /// Runs CPU work (image preparation, the interpreter) on the blocking pool, at most one
    /// job per core at a time. The slot is held until the job ends, even if the request is
    /// dropped at its deadline.
    pub(crate) async fn run_cpu<T: Send + 'static>(
        &self,
        job: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, ApiError> {
        let permit = self
            .0
            .cpu
            .clone()
            .acquire_owned()
            .await
            .map_err(|_| ApiError::new(ErrorCode::Internal, "the CPU pool is closed"))?;
        tokio::task::spawn_blocking(move || {
            let _permit = permit;
            job()
        })
        .await
        .map_err(|e| ApiError::new(ErrorCode::Internal, format!("a worker failed: {e}")))
    }
}

/// Checks the configuration's own consistency (token, limits, URLs).
pub fn validate_config(config: &GatewayConfig) -> Result<(), GatewayError> {
    let bad = |m: &str| Err(GatewayError::InvalidConfig(m.to_owned()));
    if let Some(token) = &config.token
        && (token.is_empty() || token.chars().any(|c| c.is_whitespace() || c.is_control()))
    {
        return bad("the bearer token must be non-empty without spaces");
    }
    if config.body_limit_bytes == 0 {
        return bad("body_limit_bytes must be positive");
    }
    if config.max_concurrency == 0 {
        return bad("max_concurrency must be positive");
    }
    if config.request_deadline.is_zero() {
        return bad("request_deadline must be positive");
    }
    let url_ok = |u: &str| u.starts_with("http://") || u.starts_with("https://");
    if let Some(v) = &config.vlm
        && !url_ok(&v.base_url)
    {
        return bad("the VLM URL must start with http:// or https://");
    }
    if let Some(t) = &config.transcription
        && !url_ok(&t.base_url)
    {
        return bad("the transcription URL must start with http:// or https://");
    }
    Ok(())
}

/// The binding rule: loopback addresses are always fine; any other address needs
/// `allow_non_loopback` (the explicit flag) and a bearer token.
pub fn check_bind(addr: SocketAddr, config: &GatewayConfig) -> Result<(), GatewayError> {
    if addr.ip().is_loopback() {
        return Ok(());
    }
    if !config.allow_non_loopback {
        return Err(GatewayError::NonLoopbackNotAllowed { addr });
    }
    if config.token.as_deref().is_none_or(str::is_empty) {
        return Err(GatewayError::NonLoopbackWithoutToken { addr });
    }
    Ok(())
}

/// The gateway's axum router for a configuration (checked with [`validate_config`]).
pub fn router(config: GatewayConfig) -> Result<Router, GatewayError> {
    validate_config(&config)?;
    let vlm = config.vlm.clone().map(VlmClient::new).transpose()?;
    let speech = config
        .transcription
        .clone()
        .map(SpeechClient::new)
        .transpose()?;
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let openapi = serde_json::to_vec(&crate::openapi::openapi_document())
        .map_err(|e| GatewayError::InvalidConfig(format!("OpenAPI document: {e}")))?;
    let state = AppState(Arc::new(Inner {
        in_flight: Arc::new(Semaphore::new(config.max_concurrency)),
        cpu: Arc::new(Semaphore::new(cores)),
        config,
        vlm,
        speech,
        openapi: Bytes::from(openapi),
    }));
    let plan = post(routes::plan).layer(middleware::from_fn_with_state(state.clone(), admission));
    Ok(Router::new()
        .route("/v1/plan", plan)
        .route("/healthz", get(routes::healthz))
        .route("/openapi.json", get(routes::openapi_json))
        .fallback(routes::not_found)
        .method_not_allowed_fallback(routes::method_not_allowed)
        .layer(middleware::from_fn_with_state(state.clone(), auth))
        .layer(middleware::from_fn(request_context))
        // The plan handler bounds the body itself (413 with a JSON body).
        .layer(DefaultBodyLimit::disable())
        .with_state(state))
}

/// Whether a client-sent request id is safe to echo and to use as a folder name.
fn acceptable_request_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 128
        && !id.starts_with('.')
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-' | b':'))
}

/// Request ids, a tracing span per request, and a log line when it ends.
async fn request_context(mut request: Request, next: Next) -> Response {
    let id = request
        .headers()
        .get(REQUEST_ID_HEADER)
        .and_then(|v| v.to_str().ok())
        .filter(|v| acceptable_request_id(v))
        .map(str::to_owned)
        .unwrap_or_else(|| uuid::Uuid::new_v4().to_string());
    request.extensions_mut().insert(RequestId(id.clone()));
    let span = info_span!(
        "request",
        request_id = %id,
        method = %request.method(),
        path = %request.uri().path()
    );
    let started = Instant::now();
    async move {
        let mut response = next.run(request).await;
        if let Ok(value) = HeaderValue::from_str(&id) {
            response.headers_mut().insert(REQUEST_ID_HEADER, value);
        }
        let status = response.status().as_u16();
        let latency_ms = started.elapsed().as_secs_f64() * 1e3;
        if status >= 500 {
            warn!(status, latency_ms, "request failed");
        } else {
            info!(status, latency_ms, "request done");
        }
        response
    }
    .instrument(span)
    .await
}

/// Bearer auth on every route when a token is configured.
async fn auth(State(state): State<AppState>, request: Request, next: Next) -> Response {
    if let Some(token) = &state.config().token {
        let given = request
            .headers()
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| {
                let (scheme, rest) = v.trim().split_once(' ')?;
                scheme.eq_ignore_ascii_case("bearer").then(|| rest.trim())
            });
        let ok = given.is_some_and(|g| constant_time_eq(g.as_bytes(), token.as_bytes()));
        if !ok {
            let message = if given.is_some() {
                "wrong bearer token"
            } else {
                "this gateway needs `Authorization: Bearer TOKEN`"
            };
            return ApiError::new(ErrorCode::Unauthorized, message).into_response();
        }
    }
    next.run(request).await
}

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// The concurrency limit (503 + `Retry-After` past it) and the per-request deadline (504).
async fn admission(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let config = state.config();
    let Ok(_permit) = state.0.in_flight.clone().try_acquire_owned() else {
        let mut e = ApiError::new(
            ErrorCode::Overloaded,
            format!(
                "{} plan requests are in flight; retry in {} s",
                config.max_concurrency, config.retry_after_secs
            ),
        );
        e.retry_after_secs = Some(config.retry_after_secs);
        return e.into_response();
    };
    let deadline = config.request_deadline;
    match tokio::time::timeout(deadline, next.run(request)).await {
        Ok(response) => response,
        Err(_) => ApiError::new(
            ErrorCode::DeadlineExceeded,
            format!(
                "the request took longer than the gateway's deadline of {} ms",
                deadline.as_millis()
            ),
        )
        .into_response(),
    }
}

/// Serves the gateway on `listener` until the process ends. Refuses a non-loopback
/// listener without the explicit permission and a token ([`check_bind`]).
pub async fn serve(config: GatewayConfig, listener: TcpListener) -> Result<(), GatewayError> {
    serve_with_shutdown(config, listener, std::future::pending::<()>()).await
}

/// As [`serve`], stopping gracefully when `shutdown` completes.
pub async fn serve_with_shutdown(
    config: GatewayConfig,
    listener: TcpListener,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), GatewayError> {
    let addr = listener.local_addr().map_err(|source| GatewayError::Io {
        addr: "listener".to_owned(),
        source,
    })?;
    check_bind(addr, &config)?;
    let backend = config.vlm.as_ref().map_or_else(
        || "embedded interpreter (no VLM configured)".to_owned(),
        |v| format!("VLM {} at {}", v.model, v.base_url),
    );
    let app = router(config)?;
    info!(%addr, %backend, "orcestra gateway listening");
    axum::serve(listener, app)
        .with_graceful_shutdown(shutdown)
        .await
        .map_err(|source| GatewayError::Io {
            addr: addr.to_string(),
            source,
        })
}

/// A gateway running in a task: its address and a way to stop it. Dropping it stops the
/// server too.
#[derive(Debug)]
pub struct GatewayHandle {
    addr: SocketAddr,
    shutdown: Option<oneshot::Sender<()>>,
    task: Option<JoinHandle<Result<(), GatewayError>>>,
}

impl GatewayHandle {
    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// `http://ADDR`.
    pub fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// Stops the server gracefully (in-flight requests finish; at most 10 s).
    pub async fn shutdown(mut self) -> Result<(), GatewayError> {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
        let Some(task) = self.task.take() else {
            return Ok(());
        };
        let abort = task.abort_handle();
        match tokio::time::timeout(Duration::from_secs(10), task).await {
            Ok(Ok(result)) => result,
            Ok(Err(e)) => Err(GatewayError::Task(e.to_string())),
            Err(_) => {
                abort.abort();
                Ok(())
            }
        }
    }
}

impl Drop for GatewayHandle {
    fn drop(&mut self) {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
    }
}

/// Binds `config.bind` (after [`check_bind`]) and serves in a new task.
pub async fn spawn(config: GatewayConfig) -> Result<GatewayHandle, GatewayError> {
    check_bind(config.bind, &config)?;
    validate_config(&config)?;
    let listener = TcpListener::bind(config.bind)
        .await
        .map_err(|source| GatewayError::Io {
            addr: config.bind.to_string(),
            source,
        })?;
    spawn_on(config, listener)
}

/// Binds `127.0.0.1:0` (a free loopback port) and serves in a new task: for tests and
/// embedding. `config.bind` is ignored.
pub async fn spawn_ephemeral(config: GatewayConfig) -> Result<GatewayHandle, GatewayError> {
    let bind = SocketAddr::from((Ipv4Addr::LOCALHOST, 0));
    spawn(config.with_bind(bind)).await
}

fn spawn_on(config: GatewayConfig, listener: TcpListener) -> Result<GatewayHandle, GatewayError> {
    let addr = listener.local_addr().map_err(|source| GatewayError::Io {
        addr: config.bind.to_string(),
        source,
    })?;
    let (tx, rx) = oneshot::channel::<()>();
    let task = tokio::spawn(serve_with_shutdown(config, listener, async move {
        let _ = rx.await;
    }));
    Ok(GatewayHandle {
        addr,
        shutdown: Some(tx),
        task: Some(task),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_loopback_needs_the_flag_and_a_token() {
        let remote: SocketAddr = "0.0.0.0:8787".parse().unwrap();
        let config = GatewayConfig::default();
        assert!(check_bind("127.0.0.1:1".parse().unwrap(), &config).is_ok());
        assert!(check_bind("[::1]:1".parse().unwrap(), &config).is_ok());
        assert!(matches!(
            check_bind(remote, &config),
            Err(GatewayError::NonLoopbackNotAllowed { .. })
        ));
        let allowed = config.with_allow_non_loopback(true);
        assert!(matches!(
            check_bind(remote, &allowed),
            Err(GatewayError::NonLoopbackWithoutToken { .. })
        ));
        assert!(check_bind(remote, &allowed.with_token(Some("s3cret".into()))).is_ok());
    }

    #[test]
    fn request_ids_are_checked_before_use() {
        assert!(acceptable_request_id("abc-123_x.y:z"));
        assert!(!acceptable_request_id("../etc"));
        assert!(!acceptable_request_id(".hidden"));
        assert!(!acceptable_request_id(""));
        assert!(!acceptable_request_id(&"a".repeat(129)));
        assert!(constant_time_eq(b"abc", b"abc"));
        assert!(!constant_time_eq(b"abc", b"abd"));
    }
}
