//! End-of-arm tools: which gripper a placed arm carries, and what the gripper does at a
//! waypoint. The tools' geometry and limits live with the robot model
//! (`orcestra_robot_model::tool`); plan types only name them.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A tool from orcestra's catalogue, mounted on an arm's flange (`tool0`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ToolModel {
    /// Parallel-jaw gripper of the Robotiq 2F-85 class: 85 mm stroke, force-limited jaws.
    /// For the UR3 (and any arm whose payload carries its 0.9 kg).
    #[serde(rename = "parallel_gripper_85")]
    ParallelGripper85,
    /// Vacuum plate for heavy arms (the KR 600): a 0.4 m × 0.4 m foam-sealed plate with
    /// vacuum cups, for boxes, crates, sheets and drums with a flat top; no stroke limit.
    #[serde(rename = "vacuum_plate_600")]
    VacuumPlate600,
}

impl ToolModel {
    /// Every catalogue tool, in catalogue order.
    pub const BUILTIN: [ToolModel; 2] = [ToolModel::ParallelGripper85, ToolModel::VacuumPlate600];

    /// Catalogue key as written in JSON and on the command line.
    pub fn key(&self) -> &'static str {
        match self {
            ToolModel::ParallelGripper85 => "parallel_gripper_85",
            ToolModel::VacuumPlate600 => "vacuum_plate_600",
        }
    }

    /// Parses a catalogue key.
    pub fn from_key(key: &str) -> Option<ToolModel> {
        Self::BUILTIN.into_iter().find(|t| t.key() == key)
    }

    /// Human-readable name.
    pub fn display_name(&self) -> &'static str {
        match self {
            ToolModel::ParallelGripper85 => "parallel gripper (85 mm stroke)",
            ToolModel::VacuumPlate600 => "vacuum plate (heavy payload)",
        }
    }
}

impl std::fmt::Display for ToolModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.key())
    }
}

/// What the gripper does once the tool has arrived at a waypoint; the arm holds still
/// while it happens.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "action", rename_all = "snake_case", deny_unknown_fields)]
pub enum GripperAction {
    /// Close on (or apply vacuum to) the named object and hold it from here on.
    Grasp {
        /// Label of the object grasped.
        object: String,
    },
    /// Open and let go of the object held.
    Release,
}

impl GripperAction {
    /// `grasp` or `release`.
    pub fn name(&self) -> &'static str {
        match self {
            GripperAction::Grasp { .. } => "grasp",
            GripperAction::Release => "release",
        }
    }
}

/// A gripper action inside a joint trajectory: at `time_from_start` the arm stands still
/// for `dwell_s` (the trajectory holds its position) while the gripper acts. The twin
/// executes it at exactly that time; a grasp not established by the end of the dwell aborts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GripperEvent {
    /// Start of the action, s from the start of the trajectory.
    pub time_from_start: f64,
    /// How long the arm holds still for it, s.
    pub dwell_s: f64,
    /// The action.
    pub action: GripperAction,
}

/// A spatial relation of a placement to a reference object, as the operator says it
/// ("left of the cup", "10 cm from the box", "in the black box").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SpatialRelation {
    /// On the reference's top face (also "in" a box: orcestra's boxes are solid).
    On,
    /// To the viewer's left of the reference.
    LeftOf,
    /// To the viewer's right of the reference.
    RightOf,
    /// Between the reference and the viewer.
    InFrontOf,
    /// On the far side of the reference from the viewer.
    Behind,
    /// Beside the reference, on the side facing the robot.
    NextTo,
}

impl SpatialRelation {
    /// Every relation.
    pub const ALL: [SpatialRelation; 6] = [
        SpatialRelation::On,
        SpatialRelation::LeftOf,
        SpatialRelation::RightOf,
        SpatialRelation::InFrontOf,
        SpatialRelation::Behind,
        SpatialRelation::NextTo,
    ];

    /// The snake-case name.
    pub fn name(&self) -> &'static str {
        match self {
            SpatialRelation::On => "on",
            SpatialRelation::LeftOf => "left_of",
            SpatialRelation::RightOf => "right_of",
            SpatialRelation::InFrontOf => "in_front_of",
            SpatialRelation::Behind => "behind",
            SpatialRelation::NextTo => "next_to",
        }
    }
}

/// A placement relative to a reference object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RelationTarget {
    /// The relation.
    pub relation: SpatialRelation,
    /// The reference: a grounding id of the response, or an object label or alias.
    pub reference: String,
    /// Clear gap between the placed object and the reference, m (default 5 cm; ignored
    /// for `on`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<f64>,
}

/// Default clear gap of a relation placement, m.
pub const DEFAULT_RELATION_GAP_M: f64 = 0.05;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tool_keys_are_their_json_names() {
        for tool in ToolModel::BUILTIN {
            let json = serde_json::to_string(&tool).unwrap();
            assert_eq!(json, format!("\"{}\"", tool.key()));
            assert_eq!(ToolModel::from_key(tool.key()), Some(tool));
        }
    }
}
