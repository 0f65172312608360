//! The session log: every pipeline transition, in order, for review after the fact.

use serde::Serialize;

/// Identifies one plan through its life in a session (edits keep the id, bump the revision).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct PlanId {
    /// Sequence number of the proposal in the session.
    pub number: u64,
    /// Edit revision: 0 as proposed, +1 per edit.
    pub revision: u32,
}

impl std::fmt::Display for PlanId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plan {}.{}", self.number, self.revision)
    }
}

/// The pipeline stages a plan passes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Proposed by the operator or the language path.
    Proposed,
    /// Passed every condition of eq. (4); the preview is ready.
    Validated,
    /// Failed at least one condition.
    Rejected,
    /// Waypoints edited after validation: must be validated again.
    Edited,
    /// The operator confirmed the preview.
    Confirmed,
    /// Running on the twin.
    Executing,
    /// Ran to completion.
    Done,
    /// Stopped on the twin (collision, limit, instability).
    Aborted,
    /// Cancelled by the operator.
    Cancelled,
}

/// One line of the session log.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogEntry {
    /// Position in the log, from 0.
    pub sequence: u64,
    /// Milliseconds since the session started.
    pub at_ms: f64,
    /// The plan.
    pub plan: PlanId,
    /// Robot the plan is for.
    pub robot_id: String,
    /// The stage entered.
    pub stage: Stage,
    /// Human-readable detail (reasons, figures).
    pub detail: String,
}

/// An append-only record of the session's transitions.
#[derive(Debug, Clone)]
pub struct SessionLog {
    started: std::time::Instant,
    entries: Vec<LogEntry>,
}

impl Default for SessionLog {
    fn default() -> Self {
        Self {
            started: std::time::Instant::now(),
            entries: Vec::new(),
        }
    }
}

impl SessionLog {
    /// Appends an entry and emits it as a tracing event.
    pub fn record(
        &mut self,
        plan: PlanId,
        robot_id: &str,
        stage: Stage,
        detail: impl Into<String>,
    ) {
        let detail = detail.into();
        tracing::info!(%plan, robot = robot_id, ?stage, %detail, "pipeline transition");
        self.entries.push(LogEntry {
            sequence: self.entries.len() as u64,
            at_ms: self.started.elapsed().as_secs_f64() * 1e3,
            plan,
            robot_id: robot_id.to_owned(),
            stage,
            detail,
        });
    }

    /// All entries in order.
    pub fn entries(&self) -> &[LogEntry] {
        &self.entries
    }

    /// The stages one plan went through, in order (all revisions of its number).
    pub fn stages_of(&self, number: u64) -> Vec<Stage> {
        self.entries
            .iter()
            .filter(|e| e.plan.number == number)
            .map(|e| e.stage)
            .collect()
    }
}
