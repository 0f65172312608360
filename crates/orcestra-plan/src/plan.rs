//! The metric plan: the one typed plan both modalities produce, in the world frame.
//!
//! Manual teaching builds it straight from controller input; the language path builds it by
//! grounding a [`crate::VlmResponse`]. Coordinates are plain arrays so a non-finite value can
//! be carried to validation and rejected there with its index, rather than lost in parsing.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::{Hand, PlanKind};

/// A plan for one robot, in metric world coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MetricPlan {
    /// Format version, [`MetricPlan::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Id of the robot to move.
    pub robot_id: String,
    /// Where the plan came from.
    pub source: PlanSource,
    /// What to do.
    pub motion: PlanMotion,
    /// `α`: the plan asks for contact (touching, pushing). Rejected by validation.
    #[serde(default)]
    pub contact_allowed: bool,
    /// Playback rate ρ in (0, 1] for execution and the saved episode.
    #[serde(default = "default_rate")]
    pub playback_rate: f64,
    /// How an arm plan's path is driven (ignored by other embodiments): language plans go
    /// target to target in joint space, taught plans follow the TCP spline.
    #[serde(default, skip_serializing_if = "ArmPath::is_cartesian")]
    pub arm_path: ArmPath,
}

/// How an arm moves between its targets.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ArmPath {
    /// The tool follows the smooth TCP path through the targets (taught paths). When no IK
    /// branch makes it feasible, validation offers the joint-space path through the same
    /// targets instead, labelled as such in the preview.
    #[default]
    Cartesian,
    /// Target to target in joint space: IK over all branches and the orientations the tool
    /// allows, a straight joint segment where it is free, else a sampled route.
    JointSpace,
}

impl ArmPath {
    /// Whether this is [`ArmPath::Cartesian`] (the default, left out of files).
    pub fn is_cartesian(&self) -> bool {
        *self == ArmPath::Cartesian
    }
}

fn default_rate() -> f64 {
    0.5
}

impl MetricPlan {
    /// Current format version.
    pub const SCHEMA_VERSION: u32 = 1;

    /// Most waypoints one plan may have: far more than anyone teaches, few enough that
    /// validating a VLM's runaway list stays quick.
    pub const MAX_WAYPOINTS: usize = 1000;

    /// A manual arm plan of `robot_id` through position-only world targets (tool
    /// orientation held along a Cartesian path, free in joint space), at the default rate.
    pub fn arm_through(robot_id: &str, world_positions: &[[f64; 3]], arm_path: ArmPath) -> Self {
        MetricPlan {
            schema_version: Self::SCHEMA_VERSION,
            robot_id: robot_id.to_owned(),
            source: PlanSource::Manual,
            motion: PlanMotion::ArmTcpPath {
                world_tcp_targets: world_positions
                    .iter()
                    .map(|&p| WorldTcpTarget::at(p))
                    .collect(),
            },
            contact_allowed: false,
            playback_rate: default_rate(),
            arm_path,
        }
    }

    /// The plan kind of the motion.
    pub fn kind(&self) -> PlanKind {
        match self.motion {
            PlanMotion::ArmTcpPath { .. } => PlanKind::ArmTcpPath,
            PlanMotion::BaseRoute { .. } => PlanKind::BaseRoute,
            PlanMotion::HumanoidReach { .. } => PlanKind::HumanoidReach,
        }
    }

    /// Every waypoint's coordinates, in order, as flat slices (for finiteness checks).
    pub fn waypoint_coordinates(&self) -> Vec<Vec<f64>> {
        match &self.motion {
            PlanMotion::ArmTcpPath { world_tcp_targets } => world_tcp_targets
                .iter()
                .map(|t| {
                    let mut v = t.position.to_vec();
                    if let Some(q) = t.orientation {
                        v.extend(q);
                    }
                    v
                })
                .collect(),
            PlanMotion::BaseRoute { world_route_points } => {
                world_route_points.iter().map(|p| p.to_vec()).collect()
            }
            PlanMotion::HumanoidReach {
                world_hand_targets, ..
            } => world_hand_targets.iter().map(|p| p.to_vec()).collect(),
        }
    }

    /// Number of waypoints.
    pub fn waypoint_count(&self) -> usize {
        match &self.motion {
            PlanMotion::ArmTcpPath { world_tcp_targets } => world_tcp_targets.len(),
            PlanMotion::BaseRoute { world_route_points } => world_route_points.len(),
            PlanMotion::HumanoidReach {
                world_hand_targets, ..
            } => world_hand_targets.len(),
        }
    }
}

/// The motion of a metric plan, one variant per embodiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlanMotion {
    /// Manipulator: TCP targets in the world frame, passed through by a spline.
    ArmTcpPath {
        /// Targets in order.
        world_tcp_targets: Vec<WorldTcpTarget>,
    },
    /// Mobile base: route points on the floor, world `[x, y]`.
    BaseRoute {
        /// Route points in order.
        world_route_points: Vec<[f64; 2]>,
    },
    /// Humanoid: hand targets in the world frame.
    HumanoidReach {
        /// Which hand.
        hand: Hand,
        /// Hand positions in order, world `[x, y, z]`.
        world_hand_targets: Vec<[f64; 3]>,
    },
}

/// An arm TCP target in the world frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorldTcpTarget {
    /// TCP position, world frame, m.
    pub position: [f64; 3],
    /// TCP orientation `[x, y, z, w]` in the world frame, when required (position-only
    /// otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<[f64; 4]>,
    /// What the target came from (`grounding g1: orange cube`, `taught`).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
    /// A joint configuration to reach the target in (an episode's recorded IK branch), in
    /// the arm's joint order; used when it reaches the target and is free.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<f64>>,
    /// What the gripper does once the tool is here (grasp or release), if anything.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<crate::GripperAction>,
}

impl WorldTcpTarget {
    /// A position-only target with no note and no recorded configuration.
    pub fn at(position: [f64; 3]) -> Self {
        WorldTcpTarget {
            position,
            orientation: None,
            note: String::new(),
            joints: None,
            gripper: None,
        }
    }
}

/// Where a plan came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlanSource {
    /// Taught by the operator (no-code teaching, or a replayed episode).
    Manual,
    /// Proposed on the language path.
    Language {
        /// The command.
        command: String,
        /// Who interpreted it (VLM model name or the embedded interpreter).
        interpreter: String,
    },
}
