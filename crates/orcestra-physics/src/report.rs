//! What an execution on the twin reports: outcome, tracking figures, clamped targets, the
//! final base pose. Plain serde data, so the CLI prints it as JSON and tests compare it.

use serde::Serialize;

/// A base pose on the floor: world `x`, `y` (m) and `yaw` about +z (rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanarPose {
    /// World x, m.
    pub x: f64,
    /// World y, m.
    pub y: f64,
    /// Yaw about +z, rad, in (−π, π].
    pub yaw: f64,
}

/// How an execution ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// The motion ran to its end (joint trajectory finished, last route point reached).
    Completed,
    /// The twin stopped it; the robot holds where it stopped.
    Aborted {
        /// Why.
        reason: AbortReason,
    },
}

impl Outcome {
    /// Whether the motion completed.
    pub fn is_completed(&self) -> bool {
        matches!(self, Outcome::Completed)
    }
}

/// Why the twin stopped a motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AbortReason {
    /// A link touched something it must not touch.
    Collision {
        /// The robot's link (URDF name).
        link: String,
        /// What it touched: `floor`, `surface:ID`, `object:LABEL`, `robot:ID/LINK`.
        with: String,
    },
    /// A joint went past its position limit (beyond the tolerance), or a target past the
    /// limit was refused ([`crate::LimitPolicy::Abort`]).
    JointLimit {
        /// Joint name.
        joint: String,
        /// The offending value, rad (m).
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The state left the plausible range (a joint far from its target, a tipped base).
    Unstable {
        /// What was seen.
        what: String,
    },
    /// A NaN or infinite number in the input or in the simulated state.
    NonFinite {
        /// Where.
        what: String,
    },
    /// No joint configuration reaches the target (humanoid hand reaches).
    Unreachable {
        /// Which target and what the IK said.
        what: String,
    },
    /// A gripper event's grasp was not established by the end of its dwell.
    GraspFailed {
        /// The object the event names.
        object: String,
        /// What was seen (nothing between the jaws, only one pad touches, too little force,
        /// no seal, a tilted seal).
        detail: String,
    },
    /// A held object touched something other than its robot's tool and the supports.
    CarriedObjectCollision {
        /// The held object.
        object: String,
        /// What it touched: `object:LABEL`, `robot:ID/LINK`.
        with: String,
    },
    /// A held object was lost before its release (the pads stopped pressing).
    ObjectDropped {
        /// The object.
        object: String,
    },
    /// The motion did not finish in the time allowed.
    Timeout {
        /// Simulated seconds allowed.
        after_s: f64,
    },
}

/// Tracking error of joint drives against their commanded trajectory, and at the TCP (FK of
/// commanded vs FK of simulated joints, m). Joint vectors are in the trajectory's joint order.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TrackingFigures {
    /// RMS TCP position error, m (0 when the robot has no tool chain).
    pub tcp_rms_m: f64,
    /// Largest TCP position error, m.
    pub tcp_max_m: f64,
    /// Joint names, in the order of the vectors below.
    pub joint_names: Vec<String>,
    /// RMS error per joint, rad (m).
    pub joint_rms_rad: Vec<f64>,
    /// Largest error per joint, rad (m).
    pub joint_max_rad: Vec<f64>,
    /// Number of physics steps measured.
    pub samples: u64,
}

/// A joint target the trajectory asked for beyond the joint's limits: it was clamped to the
/// limit (or refused, [`crate::LimitPolicy::Abort`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClampedTarget {
    /// Joint name.
    pub joint: String,
    /// Trajectory points beyond the limit.
    pub points: usize,
    /// Time of the first such point, s from the trajectory start.
    pub first_time_s: f64,
    /// Largest excess over the limit, rad (m).
    pub max_excess: f64,
    /// The limit it was clamped to (lower or upper of the worst point).
    pub clamped_to: f64,
}

/// One sample of an execution, for animating it ([`crate::ExecutionOptions::sample_every`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutionSample {
    /// World time, s.
    pub time_s: f64,
    /// Simulated joint positions (model order).
    pub joint_positions: Vec<f64>,
    /// Base pose on the floor (mobile bases; the placed pose otherwise).
    pub base: PlanarPose,
    /// Simulated tool joint positions (the jaws; empty without a tool or for one without
    /// joints), the tool's joint order.
    pub tool_joint_positions: Vec<f64>,
}

/// The result of one joint trajectory or route on one robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutionReport {
    /// Robot id.
    pub robot_id: String,
    /// How it ended.
    pub outcome: Outcome,
    /// Drive tracking figures (joint drives; empty for a route).
    pub tracking: TrackingFigures,
    /// Targets beyond the joint limits (never silently clamped).
    pub clamped_targets: Vec<ClampedTarget>,
    /// Simulated seconds this execution took.
    pub simulated_s: f64,
    /// Physics steps it took.
    pub steps: u64,
    /// Joint positions at the end (model order).
    pub final_joint_positions: Vec<f64>,
    /// Base pose on the floor at the end.
    pub final_base_pose: PlanarPose,
    /// Distance from the base to the route's last point at the end, m (routes only).
    pub final_goal_distance_m: Option<f64>,
    /// Samples for animation (empty unless asked for).
    pub samples: Vec<ExecutionSample>,
    /// Grasps of this execution (and a grasp held from before it), in order.
    pub grasps: Vec<GraspRecord>,
    /// Dynamic objects that moved more than [`OBJECT_MOVED_M`] between the execution's start
    /// and the report, in scene order.
    pub objects_moved: Vec<ObjectMoved>,
}

/// Displacement above which an object counts as moved in [`ExecutionReport::objects_moved`], m.
pub const OBJECT_MOVED_M: f64 = 1e-3;

/// One grasp: when it was established and released, and how far the object slipped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspRecord {
    /// The object's label.
    pub object: String,
    /// World time the grasp was established, s.
    pub grasped_at_s: f64,
    /// World time it was released, s (`None`: still held at the report).
    pub released_at_s: Option<f64>,
    /// Largest displacement of the object's frame relative to the TCP between grasp and
    /// release (or the report), m.
    pub max_slip_m: f64,
}

/// A dynamic object that moved during an execution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectMoved {
    /// The object's label.
    pub label: String,
    /// Its world position when the execution started, m.
    pub start_position: [f64; 3],
    /// Its world position at the report, m.
    pub final_position: [f64; 3],
}

impl std::fmt::Display for AbortReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AbortReason::Collision { link, with } => write!(f, "link `{link}` touched {with}"),
            AbortReason::JointLimit {
                joint,
                value,
                lower,
                upper,
            } => write!(
                f,
                "joint `{joint}` at {value:.4} left its limits [{lower:.4}, {upper:.4}]"
            ),
            AbortReason::Unstable { what } => write!(f, "implausible state: {what}"),
            AbortReason::NonFinite { what } => write!(f, "non-finite state: {what}"),
            AbortReason::Unreachable { what } => write!(f, "unreachable: {what}"),
            AbortReason::GraspFailed { object, detail } => {
                write!(f, "the grasp of `{object}` failed: {detail}")
            }
            AbortReason::CarriedObjectCollision { object, with } => {
                write!(f, "the carried `{object}` touched {with}")
            }
            AbortReason::ObjectDropped { object } => write!(f, "`{object}` was dropped"),
            AbortReason::Timeout { after_s } => write!(f, "timed out after {after_s:.1} s"),
        }
    }
}
