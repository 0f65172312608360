//! The wire types of the HTTP API (`orcestra-gateway-api`, re-exported), and the multipart
//! form's documentation type for the OpenAPI document.

use utoipa::ToSchema;

pub use orcestra_gateway_api::body::{BackendHealth, Health, PlanRequestJson, PlanResponse};

fn scene_ref() -> utoipa::openapi::Ref {
    utoipa::openapi::Ref::from_schema_name("Scene")
}

/// `POST /v1/plan` as `multipart/form-data` (documentation type: the parts).
#[derive(Debug, Clone, ToSchema)]
#[allow(dead_code)]
pub struct PlanMultipartForm {
    /// The headset view, a JPEG or PNG file part (optional offline, required with a VLM).
    #[schema(value_type = Option<String>, format = Binary)]
    pub image: Option<Vec<u8>>,
    /// The scene snapshot as JSON text (orcestra `Scene`).
    #[schema(schema_with = scene_ref)]
    pub scene: String,
    /// The command text (optional when audio comes; the transcript wins).
    pub command: Option<String>,
    /// The spoken command, an audio file part.
    #[schema(value_type = Option<String>, format = Binary)]
    pub audio: Option<Vec<u8>>,
}
