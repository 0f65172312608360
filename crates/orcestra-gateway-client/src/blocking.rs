//! The blocking client: [`GatewayClient`]'s requests from a plain thread, on a current-thread
//! tokio runtime the client owns (no runtime for the caller to build or share).

use std::time::Duration;

use orcestra_gateway_api::{Health, PlanResponse};

use crate::client::{DEFAULT_CLIENT_TIMEOUT, GatewayClient};
use crate::error::ClientError;
use crate::request::PlanRequest;

/// A reusable blocking client for one gateway: one connection pool, one runtime. Each call
/// blocks the calling thread until the gateway answers or the timeout passes; call it from a
/// worker thread, not from a UI frame or an async task.
#[derive(Debug)]
pub struct BlockingGatewayClient {
    client: GatewayClient,
    runtime: tokio::runtime::Runtime,
}

impl BlockingGatewayClient {
    /// A client for the gateway at `url` (`http://127.0.0.1:8787`), with an optional token.
    pub fn new(url: &str, token: Option<&str>) -> Result<Self, ClientError> {
        Self::with_timeout(url, token, DEFAULT_CLIENT_TIMEOUT)
    }

    /// As [`BlockingGatewayClient::new`] with a request timeout.
    pub fn with_timeout(
        url: &str,
        token: Option<&str>,
        timeout: Duration,
    ) -> Result<Self, ClientError> {
        refuse_inside_a_runtime()?;
        let client = GatewayClient::with_timeout(url, token, timeout)?;
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| ClientError::Runtime(e.to_string()))?;
        Ok(BlockingGatewayClient { client, runtime })
    }

    /// Sends a plan request (multipart) and waits for the answer.
    pub fn plan(&self, request: &PlanRequest) -> Result<PlanResponse, ClientError> {
        refuse_inside_a_runtime()?;
        self.runtime.block_on(self.client.plan(request))
    }

    /// `GET /healthz`.
    pub fn health(&self) -> Result<Health, ClientError> {
        refuse_inside_a_runtime()?;
        self.runtime.block_on(self.client.health())
    }
}

/// Blocking inside an async task would stall (or, in tokio, panic): refuse it with an error.
fn refuse_inside_a_runtime() -> Result<(), ClientError> {
    match tokio::runtime::Handle::try_current() {
        Ok(_) => Err(ClientError::InsideAsyncRuntime(
            "called from inside an async runtime; use GatewayClient there".into(),
        )),
        Err(_) => Ok(()),
    }
}
