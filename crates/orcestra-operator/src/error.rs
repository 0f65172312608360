//! Why an operator step was refused or failed: typed, so that a front end (or a test) can
//! tell a refusal the operator expects (a waypoint out of reach, a jog into the table) from a
//! broken session.

use std::path::PathBuf;
use std::time::Duration;

use orcestra_pipeline::{InterpretError, PipelineError};
use orcestra_plan::{DocumentError, RejectionReason};

/// Why a robot cannot be placed where its ghost stands.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlacementProblem {
    /// The position is not a finite number.
    #[error("position is not finite")]
    NotFinite,
    /// Off the floor's area.
    #[error("outside the floor")]
    OutsideFloor,
    /// Too close to another robot.
    #[error("too close to robot `{0}`")]
    NearRobot(String),
    /// On top of a labelled object.
    #[error("on top of `{0}`")]
    OnObject(String),
}

/// Why an operator step was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum OperatorError {
    /// The twin is executing: the scene and the plan are not edited under it.
    #[error("wait for the execution to finish")]
    Busy,
    /// The step needs a selected robot.
    #[error("select a robot first")]
    NoRobotSelected,
    /// No robot with this id.
    #[error("no robot `{0}` in the scene")]
    UnknownRobot(String),
    /// Not a catalogue key.
    #[error("unknown model `{0}` (ur3, kr600_fortec, scout_v2, g1)")]
    UnknownModel(String),
    /// A placement step without a ghost.
    #[error("nothing is being placed")]
    NotPlacing,
    /// The ghost stands where a robot may not.
    #[error("cannot place here: {0}")]
    PlacementRefused(PlacementProblem),
    /// A joint index the robot does not have.
    #[error("robot `{robot}` has no joint {index}")]
    NoSuchJoint {
        /// The robot.
        robot: String,
        /// The index asked for.
        index: usize,
    },
    /// A joint value or jog that is not a finite number.
    #[error("the jog is not a finite number")]
    NotFinite,
    /// The joint jog would hit the scene or the robot itself.
    #[error("joint jog refused: {0}")]
    JointJogRefused(RejectionReason),
    /// A TCP jog or a tool for a robot that is not an arm.
    #[error("TCP jogs and tools are for arms; `{0}` is not one")]
    NotAnArm(String),
    /// The tool does not fit the arm (beyond its payload, or it cannot be loaded).
    #[error("`{tool}` does not fit `{robot}`")]
    ToolDoesNotFit {
        /// The robot.
        robot: String,
        /// The tool's key.
        tool: String,
        /// Why (from the robot-model registry).
        #[source]
        source: Box<orcestra_robot_model::ModelError>,
    },
    /// The tool cannot change while the robot holds an object.
    #[error("`{robot}` holds `{object}`: put it down before changing the tool")]
    HoldingObject {
        /// The robot.
        robot: String,
        /// What it holds.
        object: String,
    },
    /// The tool cannot change under a previewed or rejected plan (cancel it first).
    #[error("a plan is on screen: cancel it before changing the tool")]
    PlanOnScreen,
    /// The TCP jog has no safe solution (no IK, another branch, a collision on the way).
    #[error("TCP jog refused: {0}")]
    TcpJogRefused(RejectionReason),
    /// Preview without a reachable taught waypoint.
    #[error("teach at least one reachable waypoint first")]
    NoWaypoints,
    /// A waypoint index that is not there.
    #[error("no waypoint {0}")]
    NoSuchWaypoint(usize),
    /// Confirm without a validated plan.
    #[error("nothing validated to confirm")]
    NothingToConfirm,
    /// A waypoint edit without a plan on screen.
    #[error("no previewed plan to edit")]
    NoPlanToEdit,
    /// The edit does not fit the plan (the plan is validated again unchanged).
    #[error("edit refused")]
    EditRefused(#[source] PipelineError),
    /// The embedded interpreter did not understand the command.
    #[error("command not understood")]
    NotUnderstood(#[source] InterpretError),
    /// A command while the gateway has not answered the last one.
    #[error("still waiting for the gateway on \"{0}\"")]
    GatewayPending(String),
    /// The gateway did not answer in time.
    #[error("the gateway did not answer within {0:?}")]
    GatewayTimeout(Duration),
    /// Save without an executed plan.
    #[error("no executed plan to save yet")]
    NothingToSave,
    /// Replay without an episode.
    #[error("no episode loaded")]
    NoEpisode,
    /// An export format that does not exist.
    #[error("unknown export format `{0}` (urscript, krl, ros2, unitree, csv)")]
    UnknownExportFormat(String),
    /// The episode's replay does not validate where its robot stands: not exported.
    #[error("not exported: the episode does not validate where `{robot}` stands: {reasons}")]
    ExportRejected {
        /// The robot.
        robot: String,
        /// Why, one reason after the other.
        reasons: String,
    },
    /// The exporter refused (a format that does not fit, a limit, a name, a path).
    #[error("export refused")]
    Export(#[source] orcestra_export::ExportError),
    /// No robot of the episode's model in the scene.
    #[error("no `{0}` robot to replay on")]
    NoRobotForEpisode(String),
    /// An episode or script file cannot be read or written.
    #[error("`{path}`")]
    File {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: Box<DocumentError>,
    },
    /// The execution thread could not be started (the session is rebuilt from the scene).
    #[error("the execution thread could not start")]
    ThreadNotStarted,
    /// Waiting for an execution when none was started.
    #[error("nothing was executed")]
    NothingExecuted,
    /// The execution did not end in time.
    #[error("the execution did not finish within {0:?}")]
    ExecutionTimeout(Duration),
    /// The session or the twin is with the execution thread.
    #[error("the session is busy")]
    SessionBusy,
    /// The pipeline session or the twin failed.
    #[error("pipeline")]
    Pipeline(#[from] PipelineError),
    /// Detected surfaces would make the scene unusable.
    #[error("the detected surfaces do not fit the scene: {0}")]
    Surfaces(#[source] orcestra_plan::SceneError),
}

impl OperatorError {
    /// A stable snake_case name of the variant (what scripts' expected outcomes name).
    pub fn kind(&self) -> &'static str {
        use OperatorError as E;
        match self {
            E::Busy => "busy",
            E::NoRobotSelected => "no_robot_selected",
            E::UnknownRobot(_) => "unknown_robot",
            E::UnknownModel(_) => "unknown_model",
            E::NotPlacing => "not_placing",
            E::PlacementRefused(_) => "placement_refused",
            E::NoSuchJoint { .. } => "no_such_joint",
            E::NotFinite => "not_finite",
            E::JointJogRefused(_) => "joint_jog_refused",
            E::NotAnArm(_) => "not_an_arm",
            E::ToolDoesNotFit { .. } => "tool_does_not_fit",
            E::HoldingObject { .. } => "holding_object",
            E::PlanOnScreen => "plan_on_screen",
            E::TcpJogRefused(_) => "tcp_jog_refused",
            E::NoWaypoints => "no_waypoints",
            E::NoSuchWaypoint(_) => "no_such_waypoint",
            E::NothingToConfirm => "nothing_to_confirm",
            E::NoPlanToEdit => "no_plan_to_edit",
            E::EditRefused(_) => "edit_refused",
            E::NotUnderstood(_) => "not_understood",
            E::GatewayPending(_) => "gateway_pending",
            E::GatewayTimeout(_) => "gateway_timeout",
            E::NothingToSave => "nothing_to_save",
            E::NoEpisode => "no_episode",
            E::NoRobotForEpisode(_) => "no_robot_for_episode",
            E::UnknownExportFormat(_) => "unknown_export_format",
            E::ExportRejected { .. } => "export_rejected",
            E::Export(_) => "export",
            E::File { .. } => "file",
            E::ThreadNotStarted => "thread_not_started",
            E::NothingExecuted => "nothing_executed",
            E::ExecutionTimeout(_) => "execution_timeout",
            E::SessionBusy => "session_busy",
            E::Pipeline(_) => "pipeline",
            E::Surfaces(_) => "surfaces",
        }
    }

    /// The rejection reason a refused jog carries.
    pub fn reason(&self) -> Option<&RejectionReason> {
        match self {
            OperatorError::JointJogRefused(r) | OperatorError::TcpJogRefused(r) => Some(r),
            _ => None,
        }
    }

    /// The error and its causes as one line (`a: b: c`), for status lines and logs.
    pub fn chain(&self) -> String {
        let mut text = self.to_string();
        let mut source = std::error::Error::source(self);
        while let Some(s) = source {
            text.push_str(": ");
            text.push_str(&s.to_string());
            source = s.source();
        }
        text
    }
}
