//! Operator scripts: a versioned list of operator steps (place a twin, teach, preview,
//! confirm, wait for the execution, screenshot, ...) that a front end performs as if the
//! operator did them (`orcestra_operator::Operator::apply` performs each). `orcestra desktop
//! --script FILE` runs one under Xvfb in the tests; the operator crate's workflow tests are
//! scripts too.
//!
//! ```json
//! {"schema_version": 1, "steps": [
//!   {"place": {"model": "ur3", "x": 0.45, "y": -0.25, "yaw": 0.0}},
//!   {"add_waypoint": [0.6, -0.35, 0.95]},
//!   "preview", "confirm", "wait_execution",
//!   {"screenshot": "out.png"}
//! ]}
//! ```

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A script of operator steps, performed in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OperatorScript {
    /// Format version, [`OperatorScript::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The steps.
    pub steps: Vec<OperatorStep>,
}

impl OperatorScript {
    /// Current format version.
    pub const SCHEMA_VERSION: u32 = 1;
}

/// One operator step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum OperatorStep {
    /// Place a new robot of a catalogue model at `(x, y)` with `yaw` (it lands on the
    /// support there) and select it.
    Place {
        /// Catalogue key: `ur3`, `kr600_fortec`, `scout_v2`, `g1`.
        model: String,
        /// World x, m.
        x: f64,
        /// World y, m.
        y: f64,
        /// Yaw, rad.
        #[serde(default)]
        yaw: f64,
    },
    /// Move an existing robot (reposition).
    Move {
        /// Robot id.
        robot: String,
        /// World x, m.
        x: f64,
        /// World y, m.
        y: f64,
        /// Yaw, rad.
        #[serde(default)]
        yaw: f64,
    },
    /// Start placing a new robot of a catalogue model: its ghost appears (at the origin
    /// until [`OperatorStep::AimPlacement`] moves it).
    StartPlacement {
        /// Catalogue key: `ur3`, `kr600_fortec`, `scout_v2`, `g1`.
        model: String,
    },
    /// Start moving an existing robot (reposition): its ghost appears where it stands.
    StartMove(String),
    /// Move the placement ghost to `(x, y)` with `yaw` (the pointer moved, or a fine-tune):
    /// it lands on the support there.
    AimPlacement {
        /// World x, m.
        x: f64,
        /// World y, m.
        y: f64,
        /// Yaw, rad.
        #[serde(default)]
        yaw: f64,
    },
    /// Place the ghost where it is (refused where it may not stand).
    ConfirmPlacement,
    /// Drop the placement ghost.
    CancelPlacement,
    /// Select a robot by id.
    Select(String),
    /// Teach a waypoint `[x, y, z]` (world, m) for the selected robot (a route point on the
    /// floor for a mobile base: `z` is ignored).
    AddWaypoint([f64; 3]),
    /// Move waypoint `index` (0-based) of the previewed plan: the plan is validated again.
    EditWaypoint {
        /// Waypoint index, 0-based.
        index: usize,
        /// New position, world, m.
        position: [f64; 3],
    },
    /// Remove taught waypoint `index` (0-based, refused ones counted): a plan on screen is
    /// cancelled (preview again).
    RemoveWaypoint(usize),
    /// Remove every taught waypoint and any plan.
    ClearWaypoints,
    /// Jog one joint of a robot to a value (rad or m), within its limits.
    SetJoint {
        /// Robot id.
        robot: String,
        /// Joint index in the model's joint order.
        index: usize,
        /// Joint value, rad (m for prismatic joints).
        value: f64,
    },
    /// Validate and preview the taught plan.
    Preview,
    /// Confirm the previewed plan (starts the execution).
    Confirm,
    /// Cancel the plan.
    Cancel,
    /// Wait until the execution has finished.
    WaitExecution,
    /// Run a language command (the embedded interpreter, or the gateway when one is set).
    Command(String),
    /// Show the reach volume of a robot.
    ShowReach(String),
    /// Hide the reach volume of a robot.
    HideReach(String),
    /// A gateway's answer `R` to the pending command: grounded (through `camera`, the camera
    /// of the view that was sent, when given), validated and previewed.
    AcceptResponse {
        /// The command it answers.
        command: String,
        /// The response.
        response: Box<crate::VlmResponse>,
        /// The camera of the image sent with the command.
        #[serde(default)]
        camera: Option<Box<crate::Camera>>,
    },
    /// The gateway could not answer the pending command (why): nothing is proposed.
    GatewayFailed(String),
    /// The front end's view moved: boxes drawn over the image sent with the last command no
    /// longer line up and are dropped.
    ViewMoved,
    /// TCP jog of the selected arm.
    JogTcp {
        /// Translation, world, m.
        delta: [f64; 3],
        /// Rotation (roll, pitch, yaw), rad.
        #[serde(default)]
        rotation: [f64; 3],
    },
    /// Save the last executed plan as an episode.
    SaveEpisode(String),
    /// Load an episode.
    LoadEpisode(String),
    /// Replay the loaded episode (preview; confirm to run).
    Replay,
    /// Export the loaded (else the last) episode for a real controller, validated where its
    /// robot stands now (nothing moves): `format` is `urscript`, `krl`, `ros2`, `unitree` or
    /// `csv`; `path` names the file (KRL: the `.src`; unitree: the rosbag2 folder).
    ExportEpisode {
        /// The controller format.
        format: String,
        /// The file to write.
        path: String,
    },
    /// Point the camera.
    Camera {
        /// Eye, world, m.
        eye: [f64; 3],
        /// Target, world, m.
        target: [f64; 3],
    },
    /// Write a screenshot (the window's picture, rendered to a texture and read back).
    Screenshot(String),
    /// Mount a catalogue tool on a placed arm's flange (`null`: take it off). Refused for a
    /// robot that is not an arm, a tool beyond the arm's payload, while the robot holds an
    /// object, or while a plan is previewed or executing.
    SetTool {
        /// Robot id.
        robot: String,
        /// The tool (`parallel_gripper_85`, `vacuum_plate_600`), `null`: none.
        #[serde(default)]
        tool: Option<crate::ToolModel>,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documented_script_parses_and_typos_are_refused() {
        let text = r#"{"schema_version": 1, "steps": [
            {"place": {"model": "ur3", "x": 0.45, "y": -0.25, "yaw": 0.0}},
            {"add_waypoint": [0.6, -0.35, 0.95]},
            "preview", "confirm", "wait_execution",
            {"camera": {"eye": [1, -1, 1.5], "target": [0, 0, 0.8]}},
            {"screenshot": "out.png"}
        ]}"#;
        let script: OperatorScript = crate::io::from_json_str(text, "<test>").unwrap();
        assert_eq!(script.steps.len(), 7);
        assert_eq!(script.steps[2], OperatorStep::Preview);
        let typo = r#"{"schema_version": 1, "steps": ["explode"]}"#;
        let e = crate::io::from_json_str::<OperatorScript>(typo, "<test>").unwrap_err();
        assert!(e.to_string().contains("1:"), "{e}");
        let future = r#"{"schema_version": 9, "steps": []}"#;
        assert!(crate::io::from_json_str::<OperatorScript>(future, "<test>").is_err());
    }
}
