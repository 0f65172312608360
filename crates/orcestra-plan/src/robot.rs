//! The robot catalogue: which robot a twin is, and what kind of body it has.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which robot model a twin is. The four built-in models ship with orcestra's own URDFs;
/// `custom` names any other URDF together with its embodiment and end-effector link.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// Universal Robots UR3 (CB3), 6-DOF manipulator.
    Ur3,
    /// KUKA KR 600 R2830 (FORTEC family), 6-DOF heavy-payload manipulator.
    Kr600Fortec,
    /// AgileX Scout V2, four-wheel skid-steer mobile base.
    ScoutV2,
    /// Unitree G1 humanoid, 29 DoF.
    G1,
    /// Any other robot described by a URDF file.
    Custom {
        /// Path of the URDF file (relative paths resolve against the document's folder).
        urdf: String,
        /// What kind of body it is.
        embodiment: Embodiment,
        /// End-effector link for manipulators (e.g. `tool0`); ignored otherwise.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tip_link: Option<String>,
    },
}

impl RobotModel {
    /// The four built-in models, in catalogue order.
    pub const BUILTIN: [RobotModel; 4] = [
        RobotModel::Ur3,
        RobotModel::Kr600Fortec,
        RobotModel::ScoutV2,
        RobotModel::G1,
    ];

    /// The kind of body of this model.
    pub fn embodiment(&self) -> Embodiment {
        match self {
            RobotModel::Ur3 | RobotModel::Kr600Fortec => Embodiment::Manipulator,
            RobotModel::ScoutV2 => Embodiment::MobileBase,
            RobotModel::G1 => Embodiment::Humanoid,
            RobotModel::Custom { embodiment, .. } => *embodiment,
        }
    }

    /// Catalogue key as written in JSON and on the command line (`ur3`, `kr600_fortec`, ...);
    /// `custom` for a custom URDF.
    pub fn key(&self) -> &'static str {
        match self {
            RobotModel::Ur3 => "ur3",
            RobotModel::Kr600Fortec => "kr600_fortec",
            RobotModel::ScoutV2 => "scout_v2",
            RobotModel::G1 => "g1",
            RobotModel::Custom { .. } => "custom",
        }
    }

    /// Parses a built-in catalogue key (`ur3`, `kr600_fortec`, `scout_v2`, `g1`).
    pub fn from_key(key: &str) -> Option<RobotModel> {
        Self::BUILTIN.into_iter().find(|m| m.key() == key)
    }

    /// Human-readable product name.
    pub fn display_name(&self) -> &str {
        match self {
            RobotModel::Ur3 => "Universal Robots UR3",
            RobotModel::Kr600Fortec => "KUKA KR 600 R2830 FORTEC",
            RobotModel::ScoutV2 => "AgileX Scout V2",
            RobotModel::G1 => "Unitree G1",
            RobotModel::Custom { urdf, .. } => urdf,
        }
    }
}

impl std::fmt::Display for RobotModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RobotModel::Custom { urdf, .. } => write!(f, "custom:{urdf}"),
            other => f.write_str(other.key()),
        }
    }
}

/// The kind of body of a robot: decides which plans suit it and how it is controlled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Embodiment {
    /// Fixed-base arm: TCP paths, joint drives.
    Manipulator,
    /// Wheeled base: floor routes, wheel drives.
    MobileBase,
    /// Legged humanoid: hand reach targets, balance.
    Humanoid,
}

/// Which hand of a humanoid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Hand {
    /// The robot's left hand.
    Left,
    /// The robot's right hand.
    Right,
}

impl std::fmt::Display for Embodiment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Embodiment::Manipulator => "manipulator",
            Embodiment::MobileBase => "mobile_base",
            Embodiment::Humanoid => "humanoid",
        })
    }
}
