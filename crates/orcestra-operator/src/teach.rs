//! Teaching, preview, confirm, execution and episodes — all through the pipeline session.

use nalgebra::Point3;
use orcestra_pipeline::{Execution, Proposal, Validation, WaypointEdit};
use orcestra_plan::{
    Embodiment, Episode, Hand, MetricPlan, PlacedRobot, PlanMotion, PlanSource, RejectionReason,
    WorldTcpTarget,
};
use orcestra_render::RobotState;

use crate::apply::{ExecutionEnd, ExecutionResult, StepOutcome};
use crate::error::OperatorError;
use crate::exec::ExecutionJob;
use crate::state::{Level, Operator, PlanStage, TaughtPoint};

/// Playback rate of taught plans.
pub const TAUGHT_RATE: f64 = 0.5;

/// A waypoint problem that refuses the waypoint itself (not just the path through it).
fn refuses(reason: &RejectionReason, index: usize) -> bool {
    use RejectionReason as R;
    matches!(reason,
        R::Unreachable { index: i, .. }
        | R::IkFailed { index: i, .. }
        | R::InsideObstacle { index: i, .. }
        | R::OffFloor { index: i }
        | R::NonFinite { index: i }
        | R::Unbalanced { index: i, .. } if *i == index)
}

fn plan_for(robot: &PlacedRobot, points: &[Point3<f64>]) -> MetricPlan {
    let motion = match robot.model.embodiment() {
        Embodiment::Manipulator => PlanMotion::ArmTcpPath {
            world_tcp_targets: points
                .iter()
                .map(|p| WorldTcpTarget {
                    gripper: None,
                    position: [p.x, p.y, p.z],
                    orientation: None,
                    note: "taught".into(),
                    joints: None,
                })
                .collect(),
        },
        Embodiment::MobileBase => PlanMotion::BaseRoute {
            world_route_points: points.iter().map(|p| [p.x, p.y]).collect(),
        },
        Embodiment::Humanoid => PlanMotion::HumanoidReach {
            hand: Hand::Right,
            world_hand_targets: points.iter().map(|p| [p.x, p.y, p.z]).collect(),
        },
    };
    MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: robot.id.clone(),
        source: PlanSource::Manual,
        motion,
        contact_allowed: false,
        playback_rate: TAUGHT_RATE,
        arm_path: orcestra_plan::ArmPath::Cartesian,
    }
}

impl Operator {
    /// A plan's waypoints as taught points (floor route points at floor height).
    pub(crate) fn taught_points_of(&self, plan: &MetricPlan) -> Vec<TaughtPoint> {
        plan.waypoint_coordinates()
            .into_iter()
            .filter(|c| c.len() >= 2)
            .map(|c| TaughtPoint {
                world: Point3::new(
                    c[0],
                    c[1],
                    c.get(2).copied().unwrap_or(self.scene.floor.height),
                ),
                refused: None,
            })
            .collect()
    }

    fn accepted_points(&self) -> Vec<Point3<f64>> {
        self.waypoints
            .iter()
            .filter(|w| w.refused.is_none())
            .map(|w| w.world)
            .collect()
    }

    /// Adds a taught waypoint for the selected robot. One that cannot be reached is kept on
    /// screen, refused (red, with its reason) and left out of the plan. For a mobile base
    /// the point is put on the floor.
    pub(crate) fn add_waypoint(
        &mut self,
        world: Point3<f64>,
    ) -> Result<StepOutcome, OperatorError> {
        let robot = self.idle_selected_robot()?;
        if self.waypoints_executed {
            // The executed plan's waypoints stay on screen until teaching starts again.
            self.waypoints.clear();
            self.waypoints_executed = false;
        }
        let world = if robot.model.embodiment() == Embodiment::MobileBase {
            Point3::new(world.x, world.y, self.scene.floor.height)
        } else {
            world
        };
        let mut points = self.accepted_points();
        points.push(world);
        let index = points.len() - 1;
        self.drop_plan();
        let pipeline = self.pipeline_mut()?;
        let proposal = pipeline.propose(plan_for(&robot, &points));
        let validation = pipeline.validate(proposal);
        let refusal = validation
            .report()
            .reasons()
            .find(|r| refuses(r, index))
            .cloned();
        match validation {
            Validation::Valid(v) => pipeline.cancel(v),
            Validation::Invalid(r) => pipeline.cancel(r),
        }
        let at = format!("({:.2}, {:.2}, {:.2})", world.x, world.y, world.z);
        self.waypoints.push(TaughtPoint {
            world,
            refused: refusal.clone(),
        });
        Ok(match refusal {
            Some(reason) => {
                self.say(Level::Warn, format!("waypoint {at} refused: {reason}"));
                StepOutcome::WaypointRefused { world, reason }
            }
            None => {
                self.say(Level::Info, format!("waypoint {} at {at}", index + 1));
                StepOutcome::WaypointAdded { index, world }
            }
        })
    }

    /// Removes taught waypoint `index` (refused ones counted); a plan on screen goes.
    pub(crate) fn remove_waypoint(&mut self, index: usize) -> Result<(), OperatorError> {
        self.ensure_idle()?;
        if index >= self.waypoints.len() {
            return Err(OperatorError::NoSuchWaypoint(index));
        }
        self.waypoints.remove(index);
        self.drop_plan();
        Ok(())
    }

    /// Removes all taught waypoints and any plan.
    pub(crate) fn clear_waypoints(&mut self) -> Result<(), OperatorError> {
        self.ensure_idle()?;
        self.waypoints.clear();
        self.drop_plan();
        Ok(())
    }

    /// Validates the taught plan and shows its preview (spline, pre-solved trajectory).
    pub(crate) fn preview(&mut self) -> Result<StepOutcome, OperatorError> {
        let robot = self.idle_selected_robot()?;
        let points = self.accepted_points();
        if points.is_empty() {
            return Err(OperatorError::NoWaypoints);
        }
        let proposal = self.pipeline_mut()?.propose(plan_for(&robot, &points));
        self.validate(proposal)
    }

    /// Validates `proposal` and puts it on screen, validated or rejected.
    pub(crate) fn validate(&mut self, proposal: Proposal) -> Result<StepOutcome, OperatorError> {
        let pipeline = self.pipeline.as_mut().ok_or(OperatorError::SessionBusy)?;
        // A plan still on screen is superseded: cancelled in the session log, not dropped.
        cancel_stage(&mut self.stage, pipeline);
        let validation = pipeline.validate(proposal);
        self.reasons = validation
            .report()
            .reasons()
            .filter(|r| !matches!(r, RejectionReason::Skipped { .. }))
            .cloned()
            .collect();
        Ok(match validation {
            Validation::Valid(v) => {
                let robot = v.plan().robot_id.clone();
                let duration_s = v.preview().duration_s();
                let message = match v.preview().path_note() {
                    Some(note) => format!(
                        "plan valid, as a different path: {note} — preview {duration_s:.2} s — confirm or cancel"
                    ),
                    None => format!("plan valid: preview {duration_s:.2} s — confirm or cancel"),
                };
                self.say(Level::Info, message);
                for line in crate::tools::grasp_notes(v.preview()) {
                    self.say(Level::Info, line);
                }
                self.stage = PlanStage::Validated(Box::new(v));
                StepOutcome::Validated { robot, duration_s }
            }
            Validation::Invalid(r) => {
                let text: Vec<String> = self.reasons.iter().map(ToString::to_string).collect();
                self.say(Level::Warn, format!("plan rejected: {}", text.join("; ")));
                let outcome = StepOutcome::Rejected {
                    robot: r.plan().robot_id.clone(),
                    report: Box::new(r.report().clone()),
                };
                self.stage = PlanStage::Rejected(Box::new(r));
                outcome
            }
        })
    }

    /// Moves waypoint `index` of the plan on screen (an edit: validated again).
    pub(crate) fn edit_waypoint(
        &mut self,
        index: usize,
        position: [f64; 3],
    ) -> Result<StepOutcome, OperatorError> {
        self.ensure_idle()?;
        let pipeline = self.pipeline.as_mut().ok_or(OperatorError::SessionBusy)?;
        let edit = WaypointEdit::Move { index, position };
        let result = match std::mem::take(&mut self.stage) {
            PlanStage::Validated(v) => pipeline.edit(*v, edit),
            PlanStage::Rejected(r) => pipeline.edit(*r, edit),
            other => {
                self.stage = other;
                return Err(OperatorError::NoPlanToEdit);
            }
        };
        match result {
            Ok(proposal) => {
                if let Some(w) = self
                    .waypoints
                    .iter_mut()
                    .filter(|w| w.refused.is_none())
                    .nth(index)
                {
                    w.world = Point3::from(position);
                }
                self.validate(proposal)
            }
            Err(refused) => {
                let refused = *refused;
                self.validate(refused.proposal)?;
                Err(OperatorError::EditRefused(refused.error))
            }
        }
    }

    /// Confirms the previewed plan and starts it on the twin. Returns the robot's id.
    pub(crate) fn confirm(&mut self) -> Result<String, OperatorError> {
        self.ensure_idle()?;
        let PlanStage::Validated(v) = std::mem::take(&mut self.stage) else {
            return Err(OperatorError::NothingToConfirm);
        };
        let (Some(mut pipeline), Some(twin)) = (self.pipeline.take(), self.twin.take()) else {
            self.stage = PlanStage::Validated(v);
            return Err(OperatorError::SessionBusy);
        };
        let robot_id = v.plan().robot_id.clone();
        self.pending_episode = pipeline.episode_of(&format!("desktop-{robot_id}"), &v);
        let confirmed = pipeline.confirm(*v);
        let mut job = ExecutionJob::spawn(pipeline, twin, confirmed);
        job.fast = self.fast_playback;
        if !job.is_running() {
            // The session and the twin went with the thread that never started: rebuild them
            // from the scene so that the operator can go on.
            self.pending_episode = None;
            self.say(Level::Error, "the execution thread could not start");
            self.rebuild_pipeline()?;
            self.rebuild_twin()?;
            return Err(OperatorError::ThreadNotStarted);
        }
        self.job = Some(job);
        self.stage = PlanStage::Executing(robot_id.clone());
        self.say(Level::Info, format!("executing on `{robot_id}`"));
        Ok(robot_id)
    }

    /// Cancels the plan (any stage before execution).
    pub(crate) fn cancel(&mut self) {
        self.drop_plan();
    }

    /// Advances the animation; when the execution is over, takes the twin's result (the
    /// twin is the truth: the scene takes its robots' and objects' end states) and returns
    /// how it ended.
    pub fn poll(&mut self) -> Option<ExecutionEnd> {
        let job = self.job.as_mut()?;
        let (snapshot, finished) = job.poll();
        if finished.is_none() && job.died() {
            self.job = None;
            self.pending_episode = None;
            self.stage = PlanStage::None;
            self.animation.clear();
            self.say(
                Level::Error,
                "the execution thread died (see the log); the twin is rebuilt from the scene",
            );
            if let Err(e) = self.rebuild_pipeline().and_then(|_| self.rebuild_twin()) {
                self.say(Level::Error, e.chain());
            }
            return None;
        }
        if let Some(s) = snapshot {
            for r in s.robots {
                // The jaws move in the animation: the twin's own tool joints.
                let tool_joints = s
                    .tool_joints
                    .iter()
                    .find(|(id, _)| *id == r.id)
                    .map(|(_, q)| q.clone())
                    .unwrap_or_default();
                self.animation.insert(
                    r.id.clone(),
                    RobotState {
                        world_from_base: r.world_from_base,
                        joint_positions: r.joint_positions,
                        tool_joints,
                    },
                );
            }
            self.take_objects(s.objects);
        }
        let f = finished?;
        Some(self.finish(*f))
    }

    fn take_objects(&mut self, objects: Vec<(String, nalgebra::Isometry3<f64>)>) {
        for (label, pose) in objects {
            if let Some(o) = self.scene.objects.iter_mut().find(|o| o.label == label) {
                o.world_from_object = pose;
            }
        }
    }

    fn finish(&mut self, f: crate::exec::Finished) -> ExecutionEnd {
        self.job = None;
        let robot = match std::mem::take(&mut self.stage) {
            PlanStage::Executing(robot) => robot,
            _ => String::new(),
        };
        self.animation.clear();
        let crate::exec::Finished {
            pipeline,
            twin,
            result,
        } = f;
        let end = crate::exec::Snapshot::of(&twin);
        for r in end.robots {
            if let Some(s) = self.scene.robot_mut(&r.id) {
                s.world_from_base = r.world_from_base;
                s.joint_positions = r.joint_positions;
                // What the tool holds at the end (a pick without a place keeps it).
                s.holding = r.holding;
            }
        }
        self.take_objects(end.objects);
        self.twin = Some(twin);
        self.pipeline = Some(pipeline);
        self.executions_done += 1;
        let recorded = self.pending_episode.take();
        let result = match result {
            Ok(Execution::Done(report)) => {
                // Only a plan the twin executed to the end becomes the episode to save.
                self.last_episode = recorded;
                self.say(Level::Info, format!("execution done: {:?}", report.outcome));
                self.say_objects(&report);
                ExecutionResult::Done(Box::new(report))
            }
            Ok(Execution::Aborted(report)) => {
                let why = crate::tools::abort_text(&report).unwrap_or_default();
                self.say(Level::Warn, format!("execution aborted by the twin: {why}"));
                self.say_objects(&report);
                ExecutionResult::Aborted(Box::new(report))
            }
            Err(e) => {
                let e = OperatorError::from(e);
                self.say(Level::Error, format!("execution failed: {}", e.chain()));
                ExecutionResult::Failed
            }
        };
        self.waypoints_executed = true;
        // The session's snapshot takes the twin's end state too.
        if let Err(e) = self.rebuild_pipeline() {
            self.say(Level::Error, e.chain());
        }
        let end = ExecutionEnd { robot, result };
        self.last_execution = Some(end.clone());
        end
    }

    /// Status lines: where each moved object ended, what is still held.
    fn say_objects(&mut self, report: &orcestra_pipeline::ExecutionReport) {
        for line in crate::tools::execution_notes(report) {
            self.say(Level::Info, line);
        }
    }

    /// Saves the last executed plan as an episode.
    pub(crate) fn save_episode(&mut self, path: &std::path::Path) -> Result<(), OperatorError> {
        let e = self
            .last_episode
            .as_ref()
            .ok_or(OperatorError::NothingToSave)?;
        orcestra_plan::io::save(path, e).map_err(|source| OperatorError::File {
            path: path.to_path_buf(),
            source: Box::new(source),
        })?;
        self.say(Level::Info, format!("episode saved to {}", path.display()));
        Ok(())
    }

    /// Loads an episode to replay.
    pub(crate) fn load_episode(
        &mut self,
        path: &std::path::Path,
    ) -> Result<&Episode, OperatorError> {
        let e: Episode = orcestra_plan::io::load(path).map_err(|source| OperatorError::File {
            path: path.to_path_buf(),
            source: Box::new(source),
        })?;
        // What was just loaded, for an export's provenance (the file may change later).
        self.loaded_episode_bytes = std::fs::read(path).ok();
        self.say(
            Level::Info,
            format!(
                "episode `{}` loaded ({} waypoints, robot `{}`)",
                e.name,
                e.waypoint_count(),
                e.robot_id
            ),
        );
        Ok(self.loaded_episode.insert(e))
    }

    /// The loaded (else the last) episode and the robot it runs on: the scene's robot of
    /// its id when that is its model, else the selected robot of its model.
    pub(crate) fn episode_and_robot(&self) -> Result<(Episode, PlacedRobot), OperatorError> {
        let e = self
            .loaded_episode
            .clone()
            .or_else(|| self.last_episode.clone())
            .ok_or(OperatorError::NoEpisode)?;
        let robot = match self.scene.robot(&e.robot_id) {
            Some(r) if r.model == e.model => r.clone(),
            _ => self
                .selected_robot()
                .filter(|r| r.model == e.model)
                .cloned()
                .ok_or_else(|| OperatorError::NoRobotForEpisode(e.model.to_string()))?,
        };
        Ok((e, robot))
    }

    /// Replays the loaded (else the last) episode relative to where its robot stands now:
    /// its base-frame waypoints go through the robot's current base pose into a plan, which
    /// is validated and previewed (confirm to run it).
    pub(crate) fn replay_episode(&mut self) -> Result<StepOutcome, OperatorError> {
        self.ensure_idle()?;
        let (e, robot) = self.episode_and_robot()?;
        let proposal = self.pipeline_mut()?.propose_episode(&e, Some(&robot.id))?;
        self.selected = Some(robot.id.clone());
        self.waypoints = self.taught_points_of(proposal.plan());
        self.waypoints_executed = false;
        self.validate(proposal)
    }
}

/// Cancels a validated or rejected plan in the session log and clears the stage (an
/// execution stays).
pub(crate) fn cancel_stage(stage: &mut PlanStage, pipeline: &mut orcestra_pipeline::Pipeline) {
    match std::mem::take(stage) {
        PlanStage::Validated(v) => pipeline.cancel(*v),
        PlanStage::Rejected(r) => pipeline.cancel(*r),
        PlanStage::Executing(robot) => *stage = PlanStage::Executing(robot),
        PlanStage::None => {}
    }
}
