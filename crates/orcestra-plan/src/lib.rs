//! Plan types: the one vocabulary every part of orcestra speaks.
//!
//! World frame is right-handed, z up, metres and radians (REP-103). Frames are spelled in
//! field names: `world_from_base` maps base-frame coordinates into the world frame.
//! Every document (scene, episode, VLM response, metric plan, validation report, operator
//! script) is
//! versioned JSON with a generated JSON Schema. This crate depends on no other crate of
//! orcestra.

pub mod default_scene;
pub mod episode;
pub mod image;
pub mod io;
pub mod plan;
pub mod pose;
pub mod robot;
pub mod scene;
pub mod schema;
pub mod script;
pub mod tool;
pub mod trajectory;
pub mod validation;
pub mod vlm;

pub use default_scene::{default_scene, pick_place_scene};
pub use episode::{Episode, EpisodeWaypoints, TcpWaypoint};
pub use io::{Document, DocumentError};
pub use plan::{ArmPath, MetricPlan, PlanMotion, PlanSource, WorldTcpTarget};
pub use pose::{PoseJson, planar_pose, yaw_of};
pub use robot::{Embodiment, Hand, RobotModel};
pub use scene::{
    Camera, Colour, Floor, ImageSize, LabelledObject, ObjectCategory, ObjectShape,
    PinholeIntrinsics, PlacedRobot, Scene, SceneError, SceneProblem, SupportSurface,
};
pub use script::{OperatorScript, OperatorStep};
pub use tool::{
    DEFAULT_RELATION_GAP_M, GripperAction, GripperEvent, RelationTarget, SpatialRelation, ToolModel,
};
pub use trajectory::{BaseRoute, JointTrajectory, JointTrajectoryPoint};
pub use validation::{Condition, ConditionResult, RejectionReason, ValidationReport};
pub use vlm::{
    Diagnostics, Grounding, ImageCoordinates, ImageRef, Intent, IntentAction, PlanKind,
    PlanProposal, ProposedWaypoint, ResponseSource, VlmResponse, WaypointTarget,
};
