//! The client of the orcestra VLM gateway: sends the headset view, the scene snapshot and a
//! command to `POST /v1/plan` and returns the gateway's [`PlanResponse`] or its typed error
//! ([`ClientError::Api`] carries the [`ErrorCode`]).
//!
//! * [`GatewayClient`]: async (reqwest), for callers that already run a tokio runtime (the
//!   bench, tests).
//! * [`BlockingGatewayClient`]: the same requests from plain threads (the CLI, the desktop's
//!   request thread, the headset's operator loop), on a current-thread runtime of its own.
//!   Front ends need no runtime of their own, and a blocking call from inside an async task is
//!   a typed error ([`ClientError::InsideAsyncRuntime`]), never a panic.
//!
//! No server here: the crate pulls no axum and no tokio server features, and builds for the
//! headset (aarch64-linux-android; `cargo xtask check-android` type-checks it).
//!
//! **TLS** is the `tls` feature (rustls with ring), off by default: ring's build script
//! compiles C and assembly for the target even under `cargo check`, so with it an Android
//! build needs a C toolchain (the NDK, or the environment of
//! `/work/shared/android/setup.sh --env`). Without it the client speaks plain HTTP only and
//! refuses an `https://` URL up front ([`ClientError::TlsNotBuilt`]). The CLI and the desktop
//! enable it.
//!
//! ```no_run
//! # fn demo(scene: orcestra_plan::Scene) -> Result<(), orcestra_gateway_client::ClientError> {
//! use orcestra_gateway_client::{BlockingGatewayClient, PlanRequest};
//! let client = BlockingGatewayClient::new("http://127.0.0.1:8787", None)?;
//! let answer = client.plan(&PlanRequest::new(scene, "move the gripper to the orange cube"))?;
//! println!("{:?}", answer.response.plan);
//! # Ok(()) }
//! ```

mod blocking;
mod client;
mod error;
mod job;
mod request;

pub use blocking::BlockingGatewayClient;
pub use client::{DEFAULT_CLIENT_TIMEOUT, GatewayClient, request_plan};
pub use error::ClientError;
pub use job::{FRONT_END_TIMEOUT, GatewayJob, JobError};
pub use orcestra_gateway_api::{
    BackendHealth, DEFAULT_MAX_IMAGE_PIXELS, ErrorBody, ErrorCode, ErrorDetail, Health,
    PlanResponse, target_size,
};
pub use request::{FileData, PlanRequest};
