//! Grounding: the seed's eq. (3). An image-space reference from the VLM (or the embedded
//! interpreter) becomes a metric 3-D target in the world frame.
//!
//! The path is `ImageRef` (Qwen3-VL 0–1000 or pixels, point or bbox) → pixel ([`image`]) →
//! world ray `R_u(t) = o + t·d(u)` through the scene's pinhole camera ([`camera`]) → first hit
//! on the scene's colliders — robot links at their current joint state, labelled objects,
//! support surfaces — through a parry BVH ([`colliders`]) → the floor plane Π when nothing
//! is hit ([`ground`]). Labelled objects can also be grounded from their stored world pose
//! when the label or an alias matches ([`ground::ground_label`]);
//! [`ground::ground_grounding`] combines both and says which rule picked the target.
//! The same colliders answer validation's collision queries
//! ([`SceneColliders::first_overlap`], [`SceneColliders::deepest_containing`],
//! [`geometries_overlap`]).
//!
//! Frames: world is z up (REP-103); the camera's optical frame is z forward, x right, y down.
//! parry 0.31 speaks glam; every nalgebra ↔ glam conversion lives in the private `convert`
//! module, and the public API is nalgebra only.

pub mod camera;
pub mod colliders;
mod convert;
mod cylinder;
mod error;
pub mod ground;
pub mod image;
mod queries;

pub use camera::{WorldRay, check_camera, in_image, pixel_ray, project};
pub use colliders::{ColliderInfo, ColliderTag, RayHit, SceneColliders};
pub use error::GroundingError;
pub use ground::{
    GroundedPoint, GroundedTarget, Hit, TargetRule, ground_grounding, ground_label, ground_pixel,
    matching_objects,
};
pub use image::{
    GRASP_DEPTH_FRACTION, NORMALIZED_MAX, OUT_OF_RANGE_SLACK, PointPolicy, image_ref_pixel,
    normalized_to_pixel, pixel_to_normalized,
};
pub use queries::{QueryGeometry, geometries_overlap};
