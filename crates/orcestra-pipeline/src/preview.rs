//! The preview: exactly what will run if the operator confirms, ready to render.

use orcestra_plan::{ArmPath, BaseRoute, Hand, JointTrajectory};
use serde::Serialize;

/// The motion a validated plan will execute, sample for sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Preview {
    /// A manipulator's pre-solved joint trajectory.
    Arm {
        /// Robot id.
        robot_id: String,
        /// The joint trajectory the drives will track (starts at the robot's current joints).
        joint_trajectory: JointTrajectory,
        /// Index of the point where the motion proper starts: where the move to an
        /// episode's `q0` ends (0 when the plan starts where the robot stands). An export
        /// to a real controller starts here, after its own move to these joints.
        path_start: usize,
        /// World TCP position of every trajectory point, m.
        world_tcp_path: Vec<[f64; 3]>,
        /// The plan's waypoints, world, m.
        world_targets: Vec<[f64; 3]>,
        /// Duration at the plan's rate, s.
        duration_s: f64,
        /// Largest joint speed, rad/s.
        peak_joint_speed_rad_s: f64,
        /// How the path is driven: the taught TCP path, or joint space target to target
        /// (the TCP then moves on the curve `world_tcp_path` shows).
        path: ArmPath,
        /// Why the driven path differs from the one asked for, when it does (a taught path
        /// replaced by the joint-space path through the same waypoints): shown with the
        /// preview, for the operator to confirm or cancel.
        path_note: Option<String>,
        /// The joint configuration chosen at each target (the IK branch).
        target_joints: Vec<Vec<f64>>,
        /// The tool orientation chosen at each target, world `[x, y, z, w]`.
        world_target_orientations: Vec<[f64; 4]>,
        /// The gripper action at each target (grasp or release), if any.
        #[serde(skip_serializing_if = "Vec::is_empty")]
        world_target_actions: Vec<Option<orcestra_plan::GripperAction>>,
        /// The plan's grasps: what is taken how, and where it is put down.
        #[serde(skip_serializing_if = "Vec::is_empty")]
        grasps: Vec<crate::feasible::grasping::PlannedGrasp>,
    },
    /// A mobile base's route and the predicted path of the go-to-goal controller.
    Base {
        /// Robot id.
        robot_id: String,
        /// The route the controller drives.
        route: BaseRoute,
        /// Predicted base poses `[x, y, yaw]` along the way.
        predicted_path: Vec<[f64; 3]>,
        /// Predicted duration, s.
        duration_s: f64,
    },
    /// A humanoid hand reach: the full-body joint trajectory (arm joints move, the rest hold).
    Humanoid {
        /// Robot id.
        robot_id: String,
        /// Which hand.
        hand: Hand,
        /// The joint trajectory over all of the humanoid's joints, in model order.
        joint_trajectory: JointTrajectory,
        /// World hand position of every trajectory point, m.
        world_hand_path: Vec<[f64; 3]>,
        /// The plan's targets, world, m.
        world_targets: Vec<[f64; 3]>,
        /// Smallest balance margin along the reach (CoM inside the support polygon), m.
        min_balance_margin_m: f64,
        /// Duration, s.
        duration_s: f64,
    },
}

impl Preview {
    /// The robot the preview moves.
    pub fn robot_id(&self) -> &str {
        match self {
            Preview::Arm { robot_id, .. }
            | Preview::Base { robot_id, .. }
            | Preview::Humanoid { robot_id, .. } => robot_id,
        }
    }

    /// Why the driven path differs from the one asked for (an arm's labelled joint-space
    /// fallback), for the operator to read before confirming.
    pub fn path_note(&self) -> Option<&str> {
        match self {
            Preview::Arm { path_note, .. } => path_note.as_deref(),
            _ => None,
        }
    }

    /// Duration of the motion, s.
    pub fn duration_s(&self) -> f64 {
        match self {
            Preview::Arm { duration_s, .. }
            | Preview::Base { duration_s, .. }
            | Preview::Humanoid { duration_s, .. } => *duration_s,
        }
    }
}

/// An object an execution moved, with where the preview planned to put it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MovedObject {
    /// The object's label.
    pub label: String,
    /// Where it ended, world m (the twin's simulated pose).
    pub final_position: [f64; 3],
    /// Where the preview planned it to come to rest; `None` for an object the plan did not
    /// put down (one still held, or one pushed).
    pub planned_position: Option<[f64; 3]>,
}

impl Preview {
    /// Every object `report`'s execution of this preview moved, with its planned rest
    /// position.
    pub fn moved_objects(&self, report: &orcestra_physics::ExecutionReport) -> Vec<MovedObject> {
        let planned = |label: &str| match self {
            Preview::Arm { grasps, .. } => grasps
                .iter()
                .rev()
                .find(|g| g.object == label)
                .and_then(|g| g.planned_position),
            _ => None,
        };
        report
            .objects_moved
            .iter()
            .map(|m| MovedObject {
                label: m.label.clone(),
                final_position: m.final_position,
                planned_position: planned(&m.label),
            })
            .collect()
    }
}
