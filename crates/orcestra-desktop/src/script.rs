//! Script mode: an operator script ([`orcestra_plan::OperatorScript`]) performed in the
//! window, one step per frame (or waiting), for tests under Xvfb and for demos.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use nalgebra::Point3;
use orcestra_plan::{OperatorScript, OperatorStep as Step, RobotModel};

use crate::DesktopError;
use crate::orbit::OrbitCamera;
use orcestra_operator::AppState;

/// How long `wait_execution` waits, wall clock.
pub const EXECUTION_TIMEOUT: Duration = Duration::from_secs(300);

/// Reads a script file (the operator_script schema), strictly: a typo in a step is an error
/// with its line and column.
pub fn load_script(path: &Path) -> Result<Vec<Step>, DesktopError> {
    orcestra_plan::io::load::<OperatorScript>(path)
        .map(|script| script.steps)
        .map_err(|e| DesktopError::Script {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// What the window must do after a script step.
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptAction {
    /// Keep going next frame.
    Continue,
    /// Take a screenshot after drawing this frame.
    Screenshot(PathBuf),
    /// All steps done.
    Done,
    /// A step failed.
    Failed(String),
}

/// Performs a script, one step per frame.
#[derive(Debug)]
pub struct ScriptRunner {
    steps: Vec<Step>,
    next: usize,
    waiting_since: Option<Instant>,
    gateway_since: Option<Instant>,
    frames: u32,
}

impl ScriptRunner {
    /// A runner over `steps`.
    pub fn new(steps: Vec<Step>) -> Self {
        ScriptRunner {
            steps,
            next: 0,
            waiting_since: None,
            gateway_since: None,
            frames: 0,
        }
    }

    /// Advances by at most one step.
    pub fn advance(&mut self, state: &mut AppState, camera: &mut OrbitCamera) -> ScriptAction {
        self.frames += 1;
        if self.frames < 3 {
            // Let the window show a first frame.
            return ScriptAction::Continue;
        }
        if state.pending_command.is_some() {
            // A language command is with the gateway: its answer comes first.
            let since = *self.gateway_since.get_or_insert_with(Instant::now);
            if since.elapsed() > EXECUTION_TIMEOUT {
                return ScriptAction::Failed("the gateway did not answer in time".into());
            }
            return ScriptAction::Continue;
        }
        self.gateway_since = None;
        let Some(step) = self.steps.get(self.next).cloned() else {
            return ScriptAction::Done;
        };
        let result = match &step {
            Step::WaitExecution => {
                let since = *self.waiting_since.get_or_insert_with(Instant::now);
                if state.executing() {
                    if since.elapsed() > EXECUTION_TIMEOUT {
                        return ScriptAction::Failed("execution did not finish in time".into());
                    }
                    return ScriptAction::Continue;
                }
                self.waiting_since = None;
                if state.executions_done == 0 {
                    Err("nothing was executed".to_owned())
                } else {
                    Ok(None)
                }
            }
            other => run_step(other, state, camera),
        };
        let n = self.next + 1;
        match result {
            Ok(action) => {
                tracing::info!(step = n, ?step, "script step done");
                self.next += 1;
                action.map_or(ScriptAction::Continue, ScriptAction::Screenshot)
            }
            Err(e) => ScriptAction::Failed(format!("step {n} {step:?}: {e}")),
        }
    }
}

fn model_of(key: &str) -> Result<RobotModel, String> {
    RobotModel::from_key(key)
        .ok_or_else(|| format!("unknown model `{key}` (ur3, kr600_fortec, scout_v2, g1)"))
}

fn run_step(
    step: &Step,
    s: &mut AppState,
    camera: &mut OrbitCamera,
) -> Result<Option<PathBuf>, String> {
    match step {
        Step::Place { model, x, y, yaw } => {
            s.begin_placement(model_of(model)?);
            s.update_placement(*x, *y, *yaw);
            s.confirm_placement()?;
        }
        Step::Move { robot, x, y, yaw } => {
            s.begin_move(robot)?;
            s.update_placement(*x, *y, *yaw);
            s.confirm_placement()?;
        }
        Step::Select(id) => s.select(id)?,
        Step::AddWaypoint(p) => s.add_waypoint(Point3::from(*p))?,
        Step::EditWaypoint { index, position } => s.edit_waypoint(*index, *position)?,
        Step::SetJoint {
            robot,
            index,
            value,
        } => s.set_joint(robot, *index, *value)?,
        Step::Preview => s.preview()?,
        Step::Confirm => s.confirm()?,
        Step::Cancel => s.cancel(),
        Step::WaitExecution => {}
        Step::Command(text) => s.request_command(text)?,
        Step::ShowReach(id) => {
            s.reach_shown.insert(id.clone());
        }
        Step::JogTcp { delta, rotation } => s.jog_tcp(*delta, *rotation)?,
        Step::SaveEpisode(p) => s.save_episode(Path::new(p))?,
        Step::LoadEpisode(p) => s.load_episode(Path::new(p))?,
        Step::Replay => s.replay_episode()?,
        Step::Camera { eye, target } => {
            *camera = OrbitCamera::looking(Point3::from(*eye), Point3::from(*target));
        }
        Step::Screenshot(p) => return Ok(Some(PathBuf::from(p))),
    }
    Ok(None)
}
