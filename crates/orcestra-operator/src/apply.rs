//! [`Operator::apply`]: the one entry point of every operator action, and what each step
//! did ([`StepOutcome`]).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Point3};
use orcestra_pipeline::ExecutionReport;
use orcestra_plan::{OperatorStep, RejectionReason, RobotModel, ToolModel, ValidationReport};

use crate::error::OperatorError;
use crate::state::{Level, Operator, Placement};

/// How long [`OperatorStep::WaitExecution`] waits, wall clock.
pub const EXECUTION_TIMEOUT: Duration = Duration::from_secs(300);

/// How an execution on the twin ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ExecutionResult {
    /// Ran to completion (its episode can be saved).
    Done(Box<ExecutionReport>),
    /// The twin stopped it; the report says why.
    Aborted(Box<ExecutionReport>),
    /// The twin refused or failed it (the status line says why).
    Failed,
}

/// One finished execution.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecutionEnd {
    /// The robot that moved.
    pub robot: String,
    /// How it ended.
    pub result: ExecutionResult,
}

/// What an operator step did.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// A placement ghost appears (or the moved robot's ghost).
    PlacementStarted(Placement),
    /// The ghost moved; `problem` says why it could not be placed there.
    PlacementAimed(Placement),
    /// A robot stands in the scene (new or moved) and is selected.
    Placed {
        /// Its id.
        robot: String,
        /// Where it stands.
        world_from_base: Isometry3<f64>,
        /// The support surface under it (`None`: the floor).
        surface: Option<String>,
    },
    /// The ghost is gone.
    PlacementCancelled,
    /// This robot is selected.
    Selected(String),
    /// A joint jog: the robot stands at these joints.
    JointJogged {
        /// The robot.
        robot: String,
        /// Its joints now.
        joint_positions: Vec<f64>,
    },
    /// A TCP jog: the tool stands at `world_from_tcp`.
    TcpJogged {
        /// The robot.
        robot: String,
        /// Its joints now.
        joint_positions: Vec<f64>,
        /// Its tool's pose now.
        world_from_tcp: Isometry3<f64>,
    },
    /// A reach volume is shown or hidden.
    ReachShown {
        /// The robot.
        robot: String,
        /// Shown or hidden.
        shown: bool,
    },
    /// A waypoint is taught (index among the accepted ones).
    WaypointAdded {
        /// Index in the plan, 0-based.
        index: usize,
        /// Position, world, m.
        world: Point3<f64>,
    },
    /// A waypoint is refused: kept on screen with its reason, left out of the plan.
    WaypointRefused {
        /// Position, world, m.
        world: Point3<f64>,
        /// Why.
        reason: RejectionReason,
    },
    /// A waypoint is removed.
    WaypointRemoved(usize),
    /// Every waypoint is removed.
    WaypointsCleared,
    /// The plan is valid: its preview is on screen (confirm or cancel).
    Validated {
        /// The plan's robot.
        robot: String,
        /// Preview duration, s.
        duration_s: f64,
    },
    /// The plan is rejected: the report says why (edit or cancel).
    Rejected {
        /// The plan's robot.
        robot: String,
        /// Every condition with its reasons.
        report: Box<ValidationReport>,
    },
    /// The confirmed plan runs on the twin.
    ExecutionStarted {
        /// The robot.
        robot: String,
    },
    /// The plan is cancelled.
    Cancelled,
    /// The command waits for the gateway (see [`crate::language`]).
    CommandPending {
        /// The command.
        command: String,
    },
    /// The gateway could not answer the command: nothing is proposed.
    CommandFailed {
        /// The command.
        command: String,
    },
    /// The execution ended.
    Executed(ExecutionEnd),
    /// The last executed plan is saved as an episode.
    EpisodeSaved(PathBuf),
    /// An episode is exported for a real controller: the files written.
    EpisodeExported {
        /// The files and folders written.
        files: Vec<PathBuf>,
    },
    /// An episode is loaded for a replay.
    EpisodeLoaded {
        /// Its name.
        name: String,
        /// Its robot.
        robot: String,
        /// Its waypoint count.
        waypoints: usize,
    },
    /// Image-space boxes of the last gateway answer are dropped (the view moved).
    ViewUpdated,
    /// The front end should point its camera (a script's camera step).
    CameraRequested {
        /// Eye, world, m.
        eye: [f64; 3],
        /// Target, world, m.
        target: [f64; 3],
    },
    /// The front end should write a screenshot here (a script's screenshot step).
    ScreenshotRequested(PathBuf),
    /// The arm carries this tool now (`None`: none).
    ToolSet {
        /// The robot.
        robot: String,
        /// Its tool.
        tool: Option<ToolModel>,
    },
}

impl StepOutcome {
    /// A stable snake_case name of the variant (what scripts' expected outcomes name).
    pub fn kind(&self) -> &'static str {
        use StepOutcome as O;
        match self {
            O::PlacementStarted(_) => "placement_started",
            O::PlacementAimed(_) => "placement_aimed",
            O::Placed { .. } => "placed",
            O::PlacementCancelled => "placement_cancelled",
            O::Selected(_) => "selected",
            O::JointJogged { .. } => "joint_jogged",
            O::TcpJogged { .. } => "tcp_jogged",
            O::ReachShown { .. } => "reach_shown",
            O::WaypointAdded { .. } => "waypoint_added",
            O::WaypointRefused { .. } => "waypoint_refused",
            O::WaypointRemoved(_) => "waypoint_removed",
            O::WaypointsCleared => "waypoints_cleared",
            O::Validated { .. } => "validated",
            O::Rejected { .. } => "rejected",
            O::ExecutionStarted { .. } => "execution_started",
            O::Cancelled => "cancelled",
            O::CommandPending { .. } => "command_pending",
            O::CommandFailed { .. } => "command_failed",
            O::Executed(end) => match end.result {
                ExecutionResult::Done(_) => "executed",
                ExecutionResult::Aborted(_) => "execution_aborted",
                ExecutionResult::Failed => "execution_failed",
            },
            O::EpisodeSaved(_) => "episode_saved",
            O::EpisodeLoaded { .. } => "episode_loaded",
            O::EpisodeExported { .. } => "episode_exported",
            O::ViewUpdated => "view_updated",
            O::CameraRequested { .. } => "camera_requested",
            O::ScreenshotRequested(_) => "screenshot_requested",
            O::ToolSet { .. } => "tool_set",
        }
    }
}

fn model_of(key: &str) -> Result<RobotModel, OperatorError> {
    RobotModel::from_key(key).ok_or_else(|| OperatorError::UnknownModel(key.to_owned()))
}

impl Operator {
    /// Performs one operator step. A refusal (the twin is busy, a jog into the table, a
    /// placement on another robot) is an error that changes nothing; a rejected plan is an
    /// outcome ([`StepOutcome::Rejected`]), on screen for editing.
    pub fn apply(&mut self, step: OperatorStep) -> Result<StepOutcome, OperatorError> {
        use OperatorStep as S;
        let result = match step {
            S::Place { model, x, y, yaw } => {
                self.begin_placement(model_of(&model)?)?;
                self.place_at(x, y, yaw)
            }
            S::Move { robot, x, y, yaw } => {
                self.begin_move(&robot)?;
                self.place_at(x, y, yaw)
            }
            S::StartPlacement { model } => {
                self.begin_placement(model_of(&model)?)?;
                Ok(StepOutcome::PlacementStarted(self.ghost()?))
            }
            S::StartMove(robot) => {
                self.begin_move(&robot)?;
                Ok(StepOutcome::PlacementStarted(self.ghost()?))
            }
            S::AimPlacement { x, y, yaw } => Ok(StepOutcome::PlacementAimed(
                self.update_placement(x, y, yaw)?.clone(),
            )),
            S::ConfirmPlacement => self.placed(),
            S::CancelPlacement => {
                self.placement = None;
                Ok(StepOutcome::PlacementCancelled)
            }
            S::Select(id) => self.select(&id).map(|()| StepOutcome::Selected(id)),
            S::SetJoint {
                robot,
                index,
                value,
            } => self.jog_joint(&robot, index, value).map(|joint_positions| {
                StepOutcome::JointJogged {
                    robot,
                    joint_positions,
                }
            }),
            S::JogTcp { delta, rotation } => {
                self.jog_tcp(delta, rotation)
                    .map(
                        |(robot, joint_positions, world_from_tcp)| StepOutcome::TcpJogged {
                            robot,
                            joint_positions,
                            world_from_tcp,
                        },
                    )
            }
            S::ShowReach(robot) => self.show_reach(robot, true),
            S::HideReach(robot) => self.show_reach(robot, false),
            S::AddWaypoint(p) => self.add_waypoint(Point3::from(p)),
            S::EditWaypoint { index, position } => self.edit_waypoint(index, position),
            S::RemoveWaypoint(index) => self
                .remove_waypoint(index)
                .map(|()| StepOutcome::WaypointRemoved(index)),
            S::ClearWaypoints => self
                .clear_waypoints()
                .map(|()| StepOutcome::WaypointsCleared),
            S::Preview => self.preview(),
            S::Confirm => self
                .confirm()
                .map(|robot| StepOutcome::ExecutionStarted { robot }),
            S::Cancel => self.ensure_idle().map(|()| {
                self.cancel();
                StepOutcome::Cancelled
            }),
            S::WaitExecution => self.wait_execution(EXECUTION_TIMEOUT),
            S::Command(text) => self.command(&text),
            S::AcceptResponse {
                command,
                response,
                camera,
            } => self.accept_response(&command, &response, camera.map(|c| *c)),
            S::GatewayFailed(why) => Ok(self.gateway_failed(&why)),
            S::ViewMoved => {
                self.image_boxes.clear();
                Ok(StepOutcome::ViewUpdated)
            }
            S::SaveEpisode(path) => {
                let path = PathBuf::from(path);
                self.save_episode(&path)
                    .map(|()| StepOutcome::EpisodeSaved(path))
            }
            S::LoadEpisode(path) => {
                self.load_episode(std::path::Path::new(&path))
                    .map(|e| StepOutcome::EpisodeLoaded {
                        name: e.name.clone(),
                        robot: e.robot_id.clone(),
                        waypoints: e.waypoint_count(),
                    })
            }
            S::Replay => self.replay_episode(),
            S::ExportEpisode { format, path } => {
                self.export_episode(&format, std::path::Path::new(&path))
            }
            S::Camera { eye, target } => Ok(StepOutcome::CameraRequested { eye, target }),
            S::Screenshot(path) => Ok(StepOutcome::ScreenshotRequested(PathBuf::from(path))),
            S::SetTool { robot, tool } => self.set_tool(&robot, tool),
        };
        if let Err(e) = &result {
            tracing::debug!(kind = e.kind(), "operator step refused: {}", e.chain());
        }
        result
    }

    fn ghost(&self) -> Result<Placement, OperatorError> {
        self.placement.clone().ok_or(OperatorError::NotPlacing)
    }

    /// Aims the ghost at `(x, y, yaw)` and places it; a refused placement leaves no ghost.
    fn place_at(&mut self, x: f64, y: f64, yaw: f64) -> Result<StepOutcome, OperatorError> {
        self.update_placement(x, y, yaw)?;
        let placed = self.placed();
        if placed.is_err() {
            self.placement = None;
        }
        placed
    }

    fn placed(&mut self) -> Result<StepOutcome, OperatorError> {
        let (robot, p) = self.confirm_placement()?;
        Ok(StepOutcome::Placed {
            robot,
            world_from_base: p.world_from_base(),
            surface: p.surface,
        })
    }

    fn show_reach(&mut self, robot: String, shown: bool) -> Result<StepOutcome, OperatorError> {
        if self.scene.robot(&robot).is_none() {
            return Err(OperatorError::UnknownRobot(robot));
        }
        if shown {
            self.reach_shown.insert(robot.clone());
        } else {
            self.reach_shown.remove(&robot);
        }
        Ok(StepOutcome::ReachShown { robot, shown })
    }

    /// Waits (polling the twin) until the running execution ends, up to `timeout`; with
    /// none running, the last one's end. Refused when nothing was ever executed.
    pub(crate) fn wait_execution(
        &mut self,
        timeout: Duration,
    ) -> Result<StepOutcome, OperatorError> {
        let start = Instant::now();
        while self.executing() {
            if let Some(end) = self.poll() {
                return Ok(StepOutcome::Executed(end));
            }
            if start.elapsed() > timeout {
                self.say(Level::Error, "the execution did not finish in time");
                return Err(OperatorError::ExecutionTimeout(timeout));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        self.last_execution
            .clone()
            .map(StepOutcome::Executed)
            .ok_or(OperatorError::NothingExecuted)
    }
}
