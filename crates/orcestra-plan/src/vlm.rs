//! The VLM's typed answer, the seed's eq. (2): `R = (I, {g_j}, P_AI, D)`.
//!
//! The VLM only proposes: groundings are image-space references and the plan names targets by
//! grounding, label or metric coordinates. Metric grounding and validation happen after.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use crate::Hand;

/// A VLM (or embedded interpreter) response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VlmResponse {
    /// Format version, [`VlmResponse::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `I`: the parsed intent.
    pub intent: Intent,
    /// `{g_j}`: visual groundings of the objects the command refers to.
    #[serde(default)]
    pub groundings: Vec<Grounding>,
    /// `P_AI`: the proposed plan.
    pub plan: PlanProposal,
    /// `D`: diagnostics.
    #[serde(default)]
    pub diagnostics: Diagnostics,
}

impl VlmResponse {
    /// Current format version.
    pub const SCHEMA_VERSION: u32 = 1;

    /// The grounding with this id.
    pub fn grounding(&self, id: &str) -> Option<&Grounding> {
        self.groundings.iter().find(|g| g.id == id)
    }
}

/// `I`: what the operator asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Intent {
    /// The action family.
    pub action: IntentAction,
    /// One-line restatement of the command.
    pub summary: String,
}

/// Command families orcestra plans for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum IntentAction {
    /// Move an arm's tool through one or more targets.
    MoveTo,
    /// Carry an object from one place to another: grasp it, carry it, put it down.
    Relocate,
    /// Grasp an object and lift it (the arm then holds it).
    Pick,
    /// Put down the object an arm holds.
    Place,
    /// Drive a mobile base to a target.
    DriveTo,
    /// Raise a humanoid's hand to a target.
    Reach,
    /// The command was not understood.
    Unknown,
}

/// `g_j`: one visual grounding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Grounding {
    /// Id that plan waypoints refer to (`g1`, `g2`, ...).
    pub id: String,
    /// Object label as the model understood it.
    pub label: String,
    /// `κ`: confidence in [0, 1]. A VLM's self-reported confidence is a hint, not a
    /// calibrated probability.
    pub confidence: f64,
    /// Where in the image.
    pub image_ref: ImageRef,
    /// Coordinate convention of `image_ref`.
    pub coordinates: ImageCoordinates,
}

/// An image-space reference, in the convention named by [`ImageCoordinates`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ImageRef {
    /// Bounding box `[x1, y1, x2, y2]` (Qwen3-VL `bbox_2d`).
    Bbox([f64; 4]),
    /// Preferred point `[x, y]` (Qwen3-VL `point_2d`).
    Point([f64; 2]),
}

/// Image coordinate conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ImageCoordinates {
    /// Qwen3-VL: 0..1000 of the image width and height (values slightly past 1000 clamp).
    Normalized1000,
    /// Absolute pixels of the image as sent.
    Pixels,
}

/// `P_AI`: the plan the model proposes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanProposal {
    /// `k`: plan kind; must suit the target robot's embodiment.
    pub kind: PlanKind,
    /// `r`: id of the robot to move.
    pub target_robot: String,
    /// Which hand, for humanoid reach plans.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<Hand>,
    /// `{w_j}`: ordered targets.
    pub waypoints: Vec<ProposedWaypoint>,
    /// `α`: whether the plan asks to touch or push things. Orcestra rejects such plans.
    #[serde(default)]
    pub contact_allowed: bool,
}

/// Plan kinds, one per embodiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlanKind {
    /// TCP path of a manipulator.
    ArmTcpPath,
    /// Floor route of a mobile base.
    BaseRoute,
    /// Hand reach of a humanoid.
    HumanoidReach,
}

impl PlanKind {
    /// The embodiment this plan kind is for.
    pub fn embodiment(self) -> crate::Embodiment {
        match self {
            PlanKind::ArmTcpPath => crate::Embodiment::Manipulator,
            PlanKind::BaseRoute => crate::Embodiment::MobileBase,
            PlanKind::HumanoidReach => crate::Embodiment::Humanoid,
        }
    }
}

/// One proposed target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProposedWaypoint {
    /// What the waypoint points at.
    pub target: WaypointTarget,
    /// Offset added to the grounded point in the world frame, m (e.g. `[0, 0, 0.1]` to hover
    /// 10 cm above an object).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<[f64; 3]>,
    /// What the gripper does here: `grasp` the object this waypoint points at, or
    /// `release` what it holds (the target is then where the object is put down).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<crate::GripperAction>,
}

/// What a proposed waypoint points at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum WaypointTarget {
    /// A grounding of this response, by id.
    Grounding(String),
    /// A labelled scene object, by label or alias.
    Object(String),
    /// Metric world coordinates `[x, y, z]`, m.
    Metric([f64; 3]),
    /// A support surface by id (`table_b`): a release there puts the object down on a
    /// free spot of it.
    Surface(String),
    /// A placement relative to another object ("left of the cup", "on the black box").
    Relation(crate::RelationTarget),
}

/// `D`: diagnostics of how the response came to be.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Diagnostics {
    /// Free text: the model's reasoning summary, or why it did not understand.
    #[serde(default)]
    pub text: String,
    /// Model that answered (`Qwen/Qwen3-VL-8B-Instruct`, `orcestra-interpreter`).
    #[serde(default)]
    pub model: String,
    /// Which backend produced the response.
    #[serde(default)]
    pub source: ResponseSource,
    /// Transcript of the spoken command, when audio was sent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transcript: Option<String>,
    /// Stage timings, ms (`vlm`, `transcription`, `interpreter`, `total`).
    #[serde(default)]
    pub timings_ms: BTreeMap<String, f64>,
}

/// Which backend produced a response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ResponseSource {
    /// A vision-language model over an OpenAI-compatible API.
    Vlm,
    /// Orcestra's embedded offline command interpreter.
    #[default]
    EmbeddedInterpreter,
}
