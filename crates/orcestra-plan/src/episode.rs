//! Robot-relative episodes, the seed's eq. (1): `E = (r, e, T0, q0, {p_i}, ρ)`.
//!
//! Waypoints live in the record-time base frame, so an episode moves with its twin: on load
//! the robot returns to `q0` and replays relative to its *current* base pose.

use nalgebra::Isometry3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::{Embodiment, Hand, RobotModel};

/// A saved, robot-relative behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Episode {
    /// Format version, [`Episode::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Episode name.
    pub name: String,
    /// `r`: id of the robot it was recorded on.
    pub robot_id: String,
    /// Model of that robot; replay refuses another model.
    pub model: RobotModel,
    /// `e`: embodiment; must match the model's and the waypoint kind.
    pub embodiment: Embodiment,
    /// `T0`: base pose in the world at record time.
    #[serde(with = "crate::pose::serde_pose")]
    #[schemars(with = "crate::pose::PoseJson")]
    pub world_from_base_at_record: Isometry3<f64>,
    /// `q0`: start configuration in the model's movable-joint order (empty for the mobile
    /// base).
    pub q0: Vec<f64>,
    /// `{p_i}`: waypoints in the record-time base frame.
    pub waypoints: EpisodeWaypoints,
    /// `ρ`: playback rate in (0, 1], the fraction of the fastest motion the robot's limits
    /// allow (time scales by 1/ρ, joint speed by ρ, acceleration by ρ²).
    pub playback_rate: f64,
    /// Creation time, RFC 3339 UTC.
    pub created: String,
    /// How an arm's path was driven when it was validated: the taught TCP path, or joint
    /// space target to target (version 2; version-1 files are Cartesian).
    #[serde(default, skip_serializing_if = "crate::ArmPath::is_cartesian")]
    pub arm_path: crate::ArmPath,
    /// The tool on the flange when it was recorded (version 3): waypoints are the tool's
    /// centre point, so a replay needs the same tool.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<crate::ToolModel>,
}

impl Episode {
    /// Current format version.
    pub const SCHEMA_VERSION: u32 = 3;

    /// Number of waypoints.
    pub fn waypoint_count(&self) -> usize {
        match &self.waypoints {
            EpisodeWaypoints::Tcp(w) => w.len(),
            EpisodeWaypoints::Floor(w) => w.len(),
            EpisodeWaypoints::Hand { targets, .. } => targets.len(),
        }
    }

    /// The embodiment the waypoint kind belongs to.
    pub fn waypoint_embodiment(&self) -> Embodiment {
        match self.waypoints {
            EpisodeWaypoints::Tcp(_) => Embodiment::Manipulator,
            EpisodeWaypoints::Floor(_) => Embodiment::MobileBase,
            EpisodeWaypoints::Hand { .. } => Embodiment::Humanoid,
        }
    }
}

/// The waypoints of an episode, one kind per embodiment, all in the record-time base frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeWaypoints {
    /// Arm TCP targets.
    Tcp(Vec<TcpWaypoint>),
    /// Mobile-base route points on the floor, `[x, y]` in the base frame, m.
    Floor(Vec<[f64; 2]>),
    /// Humanoid hand targets.
    Hand {
        /// Which hand reaches.
        hand: Hand,
        /// Hand positions in the base (pelvis) frame, m.
        targets: Vec<[f64; 3]>,
    },
}

/// An arm TCP target in the base frame: a position, with an orientation when one was taught
/// or chosen at validation (position-only targets of a Cartesian path keep the start
/// orientation of the tool), and the configuration validation chose there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TcpWaypoint {
    /// TCP position in the base frame, m.
    pub position: [f64; 3],
    /// TCP orientation in the base frame `[x, y, z, w]`, when taught.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<[f64; 4]>,
    /// The joint configuration chosen at this target when the episode was validated (the
    /// IK branch), in the arm's joint order; a replay drives it when it still reaches the
    /// target and is free (version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<Vec<f64>>,
    /// What the gripper does once the tool is here (version 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<crate::GripperAction>,
}
