//! The wire types of the orcestra VLM gateway, shared by the server (`orcestra-gateway`) and
//! its clients (`orcestra-gateway-client`, the desktop, the headset).
//!
//! * [`PlanResponse`], [`PlanRequestJson`], [`Health`], [`BackendHealth`]: the bodies of
//!   `POST /v1/plan` and `GET /healthz`.
//! * [`ErrorBody`], [`ErrorDetail`], [`ErrorCode`]: every failed request answers
//!   `{"error": {"code", "message", ...}}`, each code with one HTTP status.
//! * [`image_size`]: the size the gateway sends an image to the VLM at, so a client can
//!   render or encode its view at that size and skip the gateway's resampling.
//! * [`media`]: file extensions of the MIME types the API takes.
//!
//! Plain serde types on top of `orcestra-plan`: nothing here does I/O, so the crate builds
//! for the headset (aarch64-linux-android). The `openapi` feature adds utoipa `ToSchema`
//! derives for the server's OpenAPI document.

pub mod body;
pub mod error;
pub mod image_size;
pub mod media;

pub use body::{BackendHealth, Health, PlanRequestJson, PlanResponse};
pub use error::{ErrorBody, ErrorCode, ErrorDetail, error_chain};
pub use image_size::{DEFAULT_MAX_IMAGE_PIXELS, PATCH, target_size};
