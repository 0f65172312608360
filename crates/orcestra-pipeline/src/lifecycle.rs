//! The plan lifecycle as types: Proposed → Validated (with its preview) or Rejected →
//! edited back to Proposed → Confirmed → executed to Done or Aborted; cancel at every step.
//!
//! Each stage is its own type with private fields, and each transition consumes the value it
//! starts from. Only [`Confirmed`] can be executed, only [`Pipeline::confirm`](crate::Pipeline::confirm) makes one, and
//! it takes a [`Validated`] — so executing a plan that is unconfirmed, rejected, or edited
//! since validation (an edit turns a `Validated` back into a [`Proposal`]) does not compile.
//! The one path that does compile:
//!
//! ```no_run
//! # fn f(pipeline: &mut orcestra_pipeline::Pipeline, twin: &mut orcestra_physics::TwinWorld,
//! #      validated: orcestra_pipeline::Validated) {
//! let confirmed = pipeline.confirm(validated);
//! let _ = pipeline.execute(confirmed, twin);
//! # }
//! ```
//!
//! and the ones that must not (each with the same setup as above):
//!
//! ```compile_fail
//! # fn f(pipeline: &mut orcestra_pipeline::Pipeline, twin: &mut orcestra_physics::TwinWorld,
//! #      proposal: orcestra_pipeline::Proposal) {
//! pipeline.execute(proposal, twin); // a Proposal is not Confirmed
//! # }
//! ```
//!
//! ```compile_fail
//! # fn f(pipeline: &mut orcestra_pipeline::Pipeline, twin: &mut orcestra_physics::TwinWorld,
//! #      validated: orcestra_pipeline::Validated) {
//! pipeline.execute(validated, twin); // validated but not confirmed
//! # }
//! ```
//!
//! ```compile_fail
//! # fn f(pipeline: &mut orcestra_pipeline::Pipeline, rejected: orcestra_pipeline::Rejected) {
//! pipeline.confirm(rejected); // a rejected plan cannot be confirmed
//! # }
//! ```
//!
//! ```compile_fail
//! # use orcestra_pipeline::{Pipeline, Validated, WaypointEdit};
//! # fn f(pipeline: &mut Pipeline, twin: &mut orcestra_physics::TwinWorld, validated: Validated,
//! #      edit: WaypointEdit) {
//! let edited = pipeline.edit(validated, edit); // back to a Proposal
//! pipeline.execute(pipeline.confirm(edited), twin); // must be validated again first
//! # }
//! ```
//!
//! ```compile_fail
//! # fn f() {
//! // Stages cannot be built outside the pipeline: their fields are private.
//! let forged = orcestra_pipeline::Confirmed { validated: todo!() };
//! # }
//! ```

use orcestra_plan::{MetricPlan, ValidationReport, VlmResponse};
use serde::Serialize;

use crate::log::PlanId;
use crate::preview::Preview;

/// What the language path adds to a plan: the response it came from and how each of its
/// references was grounded (validation checks `grounded_τ` on it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LanguageEvidence {
    /// The command as given (or transcribed).
    pub command: String,
    /// The response `R`.
    pub response: VlmResponse,
    /// One entry per waypoint of `P_AI`: what it was grounded to, or why it was not.
    pub waypoint_grounding: Vec<WaypointGrounding>,
}

/// How one proposed waypoint became a metric target.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WaypointGrounding {
    /// Waypoint index in `P_AI`.
    pub index: usize,
    /// The grounding id it used, if any.
    pub grounding_id: Option<String>,
    /// Label of the object it points at, if any.
    pub label: Option<String>,
    /// What the ray or the label lookup hit (`object:orange cube`, `floor`, `known object`).
    pub hit: String,
    /// Metric world target (before the waypoint's offset), m; `None` when not grounded.
    pub world_point: Option<[f64; 3]>,
    /// Why it could not be grounded.
    pub problem: Option<orcestra_plan::RejectionReason>,
}

/// A plan as proposed (or as edited): not yet validated, so it can only be validated,
/// edited or cancelled.
#[derive(Debug, Clone)]
pub struct Proposal {
    pub(crate) id: PlanId,
    pub(crate) plan: MetricPlan,
    pub(crate) language: Option<LanguageEvidence>,
    /// Joints an arm moves to first, rest to rest, before the path (an episode's `q0`).
    pub(crate) start_joints: Option<Vec<f64>>,
}

impl Proposal {
    /// The joints the arm moves to before the path (an episode replay's `q0`), if any.
    pub fn start_joints(&self) -> Option<&[f64]> {
        self.start_joints.as_deref()
    }

    /// Its id in the session.
    pub fn id(&self) -> PlanId {
        self.id
    }
    /// The metric plan.
    pub fn plan(&self) -> &MetricPlan {
        &self.plan
    }
    /// The language evidence, for language plans.
    pub fn language(&self) -> Option<&LanguageEvidence> {
        self.language.as_ref()
    }
}

/// A plan that passed every condition of eq. (4), with the exact motion that will run.
#[derive(Debug, Clone)]
pub struct Validated {
    pub(crate) proposal: Proposal,
    pub(crate) report: ValidationReport,
    pub(crate) preview: Box<Preview>,
}

impl Validated {
    /// Its id in the session.
    pub fn id(&self) -> PlanId {
        self.proposal.id
    }
    /// The metric plan.
    pub fn plan(&self) -> &MetricPlan {
        &self.proposal.plan
    }
    /// The validation report (all conditions passed).
    pub fn report(&self) -> &ValidationReport {
        &self.report
    }
    /// What will run if confirmed.
    pub fn preview(&self) -> &Preview {
        &self.preview
    }
    /// The language evidence, for language plans.
    pub fn language(&self) -> Option<&LanguageEvidence> {
        self.proposal.language.as_ref()
    }
}

/// A plan that failed validation: the report says every reason. It can be edited (back to
/// a proposal) or cancelled, never confirmed.
#[derive(Debug, Clone)]
pub struct Rejected {
    pub(crate) proposal: Proposal,
    pub(crate) report: ValidationReport,
}

impl Rejected {
    /// Its id in the session.
    pub fn id(&self) -> PlanId {
        self.proposal.id
    }
    /// The metric plan.
    pub fn plan(&self) -> &MetricPlan {
        &self.proposal.plan
    }
    /// The validation report with the reasons.
    pub fn report(&self) -> &ValidationReport {
        &self.report
    }
    /// The language evidence, for language plans.
    pub fn language(&self) -> Option<&LanguageEvidence> {
        self.proposal.language.as_ref()
    }
}

/// A validated plan the operator confirmed: the only stage that can execute.
#[derive(Debug, Clone)]
pub struct Confirmed {
    pub(crate) validated: Validated,
}

impl Confirmed {
    /// Its id in the session.
    pub fn id(&self) -> PlanId {
        self.validated.id()
    }
    /// What will run.
    pub fn preview(&self) -> &Preview {
        &self.validated.preview
    }
}

/// The result of validation: one of two stages.
#[derive(Debug, Clone)]
pub enum Validation {
    /// Every condition holds.
    Valid(Validated),
    /// At least one condition fails.
    Invalid(Rejected),
}

impl Validation {
    /// The report either way.
    pub fn report(&self) -> &ValidationReport {
        match self {
            Validation::Valid(v) => &v.report,
            Validation::Invalid(r) => &r.report,
        }
    }
}

/// An edit of a plan's waypoints in the preview (indices into the plan's waypoint list;
/// coordinates in the world frame, m). Applying one to a validated plan voids the validation.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "edit", rename_all = "snake_case")]
pub enum WaypointEdit {
    /// Move waypoint `index` to `position` (`z` ignored for base routes).
    Move {
        /// Waypoint index.
        index: usize,
        /// New position.
        position: [f64; 3],
    },
    /// Insert a waypoint before `index` (`index == len` appends).
    Insert {
        /// Where.
        index: usize,
        /// Position.
        position: [f64; 3],
    },
    /// Remove waypoint `index`.
    Remove {
        /// Waypoint index.
        index: usize,
    },
}
