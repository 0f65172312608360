//! The validation report: every condition of the seed's eq. (4),
//! `VALID(P) = placed(r) ∧ kind(k,e) ∧ grounded_τ({g_j}) ∧ finite({w_j}) ∧ feasible_e(P) ∧ ¬α`,
//! each with pass/fail and typed reasons. Every condition is evaluated, not only the first
//! failing one, so the operator sees everything that is wrong at once.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::{Embodiment, PlanKind};

/// The conditions of eq. (4), in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Condition {
    /// `placed(r)`: the robot exists in the scene, once.
    Placed,
    /// `kind(k, e)`: the plan kind suits the robot's embodiment.
    Kind,
    /// `grounded_τ`: every visual reference grounded with confidence ≥ τ.
    Grounded,
    /// `finite`: every waypoint coordinate is finite.
    Finite,
    /// `feasible_e`: realisable by this embodiment (reach, IK, limits, collisions, route, balance).
    Feasible,
    /// `¬α`: no contact requested.
    NoContact,
}

impl Condition {
    /// All conditions in report order.
    pub const ALL: [Condition; 6] = [
        Condition::Placed,
        Condition::Kind,
        Condition::Grounded,
        Condition::Finite,
        Condition::Feasible,
        Condition::NoContact,
    ];
}

/// Outcome of one condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConditionResult {
    /// Which condition.
    pub condition: Condition,
    /// Whether it holds.
    pub passed: bool,
    /// Why not (empty when passed). `skipped` when an earlier failure makes it undecidable.
    #[serde(default)]
    pub reasons: Vec<RejectionReason>,
}

/// A typed reason for rejecting a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "reason", rename_all = "snake_case", deny_unknown_fields)]
pub enum RejectionReason {
    /// No robot with this id in the scene.
    NotPlaced {
        /// The id.
        robot_id: String,
    },
    /// The scene has this robot id more than once.
    DuplicateRobotId {
        /// The id.
        robot_id: String,
    },
    /// The plan kind does not suit the robot.
    KindMismatch {
        /// Plan kind.
        plan_kind: PlanKind,
        /// Robot's embodiment.
        embodiment: Embodiment,
    },
    /// A language plan without any grounding or known object.
    NoGroundings,
    /// A waypoint refers to a grounding id the response does not have.
    MissingGrounding {
        /// Waypoint index.
        index: usize,
        /// The id it names.
        grounding_id: String,
    },
    /// A waypoint names an object label the scene does not have.
    UnknownObject {
        /// Waypoint index.
        index: usize,
        /// The label.
        label: String,
    },
    /// A grounding's confidence is below τ.
    LowConfidence {
        /// Its label.
        label: String,
        /// κ.
        kappa: f64,
        /// τ.
        tau: f64,
    },
    /// A grounding is malformed (confidence outside [0, 1], degenerate or non-finite box).
    InvalidGrounding {
        /// Its id.
        grounding_id: String,
        /// What is wrong.
        detail: String,
    },
    /// The image reference could not be lifted to 3-D (no camera, ray misses the floor).
    NotGrounded {
        /// Grounding id.
        grounding_id: String,
        /// Why.
        detail: String,
    },
    /// The plan has no waypoints.
    EmptyPlan,
    /// A waypoint has a NaN or infinite coordinate.
    NonFinite {
        /// Waypoint index.
        index: usize,
    },
    /// A target lies outside the robot's workspace.
    Unreachable {
        /// Waypoint index.
        index: usize,
        /// Distance outside the workspace, m.
        distance: f64,
    },
    /// IK found no solution for a waypoint or a path sample.
    IkFailed {
        /// Waypoint index (the segment's target for path samples).
        index: usize,
        /// Solver message.
        detail: String,
    },
    /// The pre-solved path jumps in joint space (branch flip, singularity).
    Discontinuity {
        /// Path sample.
        sample: usize,
        /// Joint name.
        joint: String,
        /// Jump, rad.
        jump: f64,
    },
    /// A joint would leave its limits.
    JointLimit {
        /// Joint name.
        joint: String,
        /// Value, rad.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The robot would collide with the scene or itself.
    Collision {
        /// Path sample (time-ordered) where it first happens.
        sample: usize,
        /// Robot link.
        link: String,
        /// What it hits: another link, a table id or an object label.
        with: String,
    },
    /// A target lies inside an obstacle (a table, an object).
    InsideObstacle {
        /// Waypoint index.
        index: usize,
        /// The obstacle.
        obstacle: String,
    },
    /// The mobile base's footprint would hit an obstacle along the route.
    RouteBlocked {
        /// Route segment index (from point `segment` to `segment + 1`; 0 starts at the base).
        segment: usize,
        /// The obstacle.
        obstacle: String,
        /// Where, world `[x, y]`.
        at: [f64; 2],
    },
    /// A route point lies off the usable floor area.
    OffFloor {
        /// Waypoint index.
        index: usize,
    },
    /// The humanoid would lose balance (centre of mass outside the support polygon).
    Unbalanced {
        /// Waypoint index.
        index: usize,
        /// Distance of the projected CoM outside the support polygon, m.
        margin: f64,
    },
    /// The playback rate ρ is not in (0, 1] (a faster-than-limits or frozen motion).
    InvalidRate {
        /// The rate given (`null` when not a number).
        rate: f64,
    },
    /// More waypoints than one plan may have ([`crate::MetricPlan::MAX_WAYPOINTS`]).
    TooManyWaypoints {
        /// Waypoints in the plan.
        count: usize,
        /// The most allowed.
        max: usize,
    },
    /// A TCP orientation is not a unit quaternion `[x, y, z, w]` (norm off 1 by more than
    /// 1e-3, or zero).
    NonUnitOrientation {
        /// Waypoint index.
        index: usize,
        /// Its norm.
        norm: f64,
    },
    /// The response's intent and its plan disagree: an `unknown` intent (never executable),
    /// a relocation without a pick and a place target.
    IntentMismatch {
        /// The intent.
        intent: crate::IntentAction,
        /// What is missing or contradictory.
        detail: String,
    },
    /// The arm already collides where it stands, so no motion starts from there.
    StartInCollision {
        /// Robot link.
        link: String,
        /// What it touches.
        with: String,
    },
    /// Every IK solution at a target collides (every branch and allowed orientation).
    TargetBlocked {
        /// Waypoint index.
        index: usize,
        /// What the shortest solution hits, `link` on `with`.
        link: String,
        /// The obstacle.
        with: String,
    },
    /// No collision-free route to a target was found: the straight joint-space segment is
    /// blocked and the sampling planner found no way around within its samples.
    NoPath {
        /// Waypoint index.
        index: usize,
        /// What blocks the straight segment, `link` on `with`.
        link: String,
        /// The obstacle.
        with: String,
    },
    /// The planner's time budget ran out before a route to a target was found.
    PlannerTimeout {
        /// Waypoint index.
        index: usize,
        /// The budget, ms.
        budget_ms: u64,
        /// What blocks the straight segment (`link` on `with`), when known.
        blocked_by: String,
    },
    /// The plan grasps or releases but the arm carries no gripper (or not one that can).
    NoGripper {
        /// The robot.
        robot_id: String,
        /// Why (`no tool mounted`, `the G1's hands are not modelled for grasping`).
        detail: String,
    },
    /// The object is wider than the gripper's stroke (or too small for the vacuum plate's
    /// seal) across every grasp the planner tried.
    ObjectTooWide {
        /// The object.
        label: String,
        /// Its narrowest graspable width, m.
        width_m: f64,
        /// The gripper's stroke, m.
        stroke_m: f64,
    },
    /// The object is heavier than the arm can carry with its tool.
    ObjectTooHeavy {
        /// The object.
        label: String,
        /// Its mass, kg.
        mass_kg: f64,
        /// The arm's payload minus the tool's mass (or the vacuum's holding capacity), kg.
        capacity_kg: f64,
    },
    /// No grasp of this object's shape with this tool (a ball under a vacuum plate, an
    /// object with no mass or fixed in the scene).
    NoGrasp {
        /// The object.
        label: String,
        /// Why.
        detail: String,
    },
    /// Gripper actions out of order: a release without a grasp, a grasp while holding.
    GripperSequence {
        /// Waypoint index.
        index: usize,
        /// What is wrong.
        detail: String,
    },
    /// The placement is not supported: in the air, off the surface's edge, on a ball.
    PlacementUnsupported {
        /// The object placed.
        label: String,
        /// Where its centre would be, world m.
        position: [f64; 3],
        /// Why.
        detail: String,
    },
    /// The placement would intersect another object.
    PlacementBlocked {
        /// The object placed.
        label: String,
        /// What is in the way.
        blocked_by: String,
    },
    /// The carried object would hit something between grasp and release.
    CarriedObjectCollision {
        /// The object carried.
        label: String,
        /// Trajectory sample index.
        sample: usize,
        /// What it would hit.
        with: String,
    },
    /// The plan asks for contact (α = true).
    ContactRequested,
    /// Not evaluated because an earlier condition makes it undecidable (e.g. no robot).
    Skipped {
        /// Why.
        because: String,
    },
}

/// The full report of [`Condition::ALL`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ValidationReport {
    /// Format version, [`ValidationReport::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Conjunction of all conditions.
    pub valid: bool,
    /// τ used for `grounded`.
    pub tau: f64,
    /// Every condition with its outcome, in [`Condition::ALL`] order.
    pub conditions: Vec<ConditionResult>,
}

impl ValidationReport {
    /// Current format version.
    pub const SCHEMA_VERSION: u32 = 1;

    /// Builds a report from per-condition reasons (a condition passes when it has none).
    pub fn from_reasons(tau: f64, reasons: [(Condition, Vec<RejectionReason>); 6]) -> Self {
        let conditions: Vec<ConditionResult> = reasons
            .into_iter()
            .map(|(condition, reasons)| ConditionResult {
                condition,
                passed: reasons.is_empty(),
                reasons,
            })
            .collect();
        ValidationReport {
            schema_version: Self::SCHEMA_VERSION,
            valid: conditions.iter().all(|c| c.passed),
            tau,
            conditions,
        }
    }

    /// All reasons of failed conditions, in order.
    pub fn reasons(&self) -> impl Iterator<Item = &RejectionReason> {
        self.conditions.iter().flat_map(|c| c.reasons.iter())
    }

    /// The result of one condition.
    pub fn condition(&self, condition: Condition) -> Option<&ConditionResult> {
        self.conditions.iter().find(|c| c.condition == condition)
    }
}

impl RejectionReason {
    /// The waypoint this reason is about, when it names one (0-based).
    pub fn waypoint_index(&self) -> Option<usize> {
        use RejectionReason as R;
        match self {
            R::MissingGrounding { index, .. }
            | R::UnknownObject { index, .. }
            | R::NonFinite { index }
            | R::NonUnitOrientation { index, .. }
            | R::Unreachable { index, .. }
            | R::TargetBlocked { index, .. }
            | R::NoPath { index, .. }
            | R::PlannerTimeout { index, .. }
            | R::IkFailed { index, .. }
            | R::InsideObstacle { index, .. }
            | R::OffFloor { index }
            | R::Unbalanced { index, .. } => Some(*index),
            // A blocked segment ends at route point `segment` (0 starts at the base).
            R::RouteBlocked { segment, .. } => Some(*segment),
            _ => None,
        }
    }
}

/// The operator-facing sentence of a reason (waypoints numbered from 1, as on screen).
impl std::fmt::Display for RejectionReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use RejectionReason as R;
        match self {
            R::NotPlaced { robot_id } => write!(f, "robot `{robot_id}` is not in the scene"),
            R::DuplicateRobotId { robot_id } => {
                write!(f, "robot id `{robot_id}` is in the scene more than once")
            }
            R::KindMismatch {
                plan_kind,
                embodiment,
            } => write!(f, "a {plan_kind:?} plan does not suit a {embodiment:?}"),
            R::NoGroundings => write!(f, "the language plan has no grounding or known object"),
            R::MissingGrounding {
                index,
                grounding_id,
            } => write!(
                f,
                "waypoint {} refers to grounding `{grounding_id}`, which the response lacks",
                index + 1
            ),
            R::UnknownObject { index, label } => write!(
                f,
                "waypoint {} names `{label}`, which is not in the scene",
                index + 1
            ),
            R::LowConfidence { label, kappa, tau } => write!(
                f,
                "`{label}` grounded with confidence {kappa:.2}, below τ = {tau:.2}"
            ),
            R::InvalidGrounding {
                grounding_id,
                detail,
            } => write!(f, "grounding `{grounding_id}` is malformed: {detail}"),
            R::NotGrounded {
                grounding_id,
                detail,
            } => write!(
                f,
                "grounding `{grounding_id}` cannot be placed in 3-D: {detail}"
            ),
            R::EmptyPlan => write!(f, "the plan has no waypoints"),
            R::NonFinite { index } => {
                write!(f, "waypoint {} has a NaN or infinite coordinate", index + 1)
            }
            R::Unreachable { index, distance } if *distance < 0.0005 => write!(
                f,
                "waypoint {} is at the edge of the workspace (less than 1 mm outside)",
                index + 1
            ),
            R::Unreachable { index, distance } => write!(
                f,
                "waypoint {} is {:.0} mm outside the workspace",
                index + 1,
                distance * 1000.0
            ),
            R::IkFailed { index, detail } => {
                write!(f, "no IK solution towards waypoint {}: {detail}", index + 1)
            }
            R::Discontinuity {
                sample,
                joint,
                jump,
            } => write!(
                f,
                "the path jumps {jump:.2} rad in joint `{joint}` at sample {sample}"
            ),
            R::JointLimit {
                joint,
                value,
                lower,
                upper,
            } => write!(
                f,
                "joint `{joint}` would reach {value:.3} rad, outside [{lower:.3}, {upper:.3}]"
            ),
            R::Collision { sample, link, with } => {
                write!(f, "link `{link}` would hit `{with}` (path sample {sample})")
            }
            R::InsideObstacle { index, obstacle } => {
                write!(f, "waypoint {} lies inside `{obstacle}`", index + 1)
            }
            R::RouteBlocked {
                segment,
                obstacle,
                at,
            } => write!(
                f,
                "the route to point {} is blocked by `{obstacle}` at ({:.2}, {:.2})",
                segment + 1,
                at[0],
                at[1]
            ),
            R::OffFloor { index } => write!(f, "route point {} is off the floor", index + 1),
            R::Unbalanced { index, margin } => write!(
                f,
                "reaching waypoint {} would tip the robot: CoM {:.0} mm outside its support",
                index + 1,
                margin * 1000.0
            ),
            R::InvalidRate { rate } => {
                write!(f, "playback rate {rate} is not in (0, 1]")
            }
            R::TooManyWaypoints { count, max } => {
                write!(
                    f,
                    "{count} waypoints, more than the {max} one plan may have"
                )
            }
            R::NonUnitOrientation { index, norm } => write!(
                f,
                "waypoint {} has an orientation of norm {norm:.4}, not a unit quaternion",
                index + 1
            ),
            R::IntentMismatch { intent, detail } => {
                write!(f, "the intent `{intent:?}` does not fit the plan: {detail}")
            }
            R::StartInCollision { link, with } => write!(
                f,
                "the arm already touches `{with}` with link `{link}` where it stands: move it free first"
            ),
            R::TargetBlocked { index, link, with } => write!(
                f,
                "waypoint {} cannot be reached without a collision: in every IK branch and tool orientation a link hits something (the shortest: `{link}` on `{with}`)",
                index + 1
            ),
            R::NoPath { index, link, with } => write!(
                f,
                "no collision-free path to waypoint {}: the direct move is blocked (`{link}` on `{with}`) and the planner found no way around",
                index + 1
            ),
            R::PlannerTimeout {
                index,
                budget_ms,
                blocked_by,
            } => write!(
                f,
                "the planner ran out of its {budget_ms} ms budget before finding a path to waypoint {} (the direct move is blocked by {blocked_by})",
                index + 1
            ),
            R::NoGripper { robot_id, detail } => {
                write!(f, "`{robot_id}` cannot grasp: {detail}")
            }
            R::ObjectTooWide {
                label,
                width_m,
                stroke_m,
            } => write!(
                f,
                "`{label}` is {:.0} mm across at its narrowest grasp, more than the gripper's {:.0} mm stroke",
                width_m * 1000.0,
                stroke_m * 1000.0
            ),
            R::ObjectTooHeavy {
                label,
                mass_kg,
                capacity_kg,
            } => write!(
                f,
                "`{label}` weighs {mass_kg} kg, more than the {capacity_kg:.2} kg the arm can carry with its tool"
            ),
            R::NoGrasp { label, detail } => write!(f, "no grasp of `{label}`: {detail}"),
            R::GripperSequence { index, detail } => {
                write!(f, "waypoint {}: {detail}", index + 1)
            }
            R::PlacementUnsupported {
                label,
                position,
                detail,
            } => write!(
                f,
                "`{label}` cannot be put down at ({:.3}, {:.3}, {:.3}): {detail}",
                position[0], position[1], position[2]
            ),
            R::PlacementBlocked { label, blocked_by } => {
                write!(f, "`{label}` would be put down inside `{blocked_by}`")
            }
            R::CarriedObjectCollision {
                label,
                sample,
                with,
            } => write!(
                f,
                "the carried `{label}` would hit `{with}` (trajectory sample {sample})"
            ),
            R::ContactRequested => write!(f, "the plan asks for contact (α), which is refused"),
            R::Skipped { because } => write!(f, "not checked: {because}"),
        }
    }
}
