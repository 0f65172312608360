//! Teaching, preview, confirm, execution, the language path and episodes — all through the
//! pipeline session.

use nalgebra::{Point3, UnitQuaternion, Vector3};
use orcestra_pipeline::{Execution, Proposal, Validation, WaypointEdit};
use orcestra_plan::{
    Embodiment, Episode, Hand, MetricPlan, PlacedRobot, PlanMotion, PlanSource, RejectionReason,
    WorldTcpTarget,
};
use orcestra_render::RobotState;

use crate::exec::ExecutionJob;
use crate::state::{AppState, Level, PlanStage, TaughtPoint};

/// Playback rate of taught plans.
pub const TAUGHT_RATE: f64 = 0.5;

/// A waypoint problem that refuses the waypoint itself (not just the path through it).
fn refuses(reason: &RejectionReason, index: usize) -> Option<String> {
    use RejectionReason as R;
    match reason {
        R::Unreachable { index: i, distance } if *i == index => {
            Some(format!("out of reach by {distance:.3} m"))
        }
        R::IkFailed { index: i, detail } if *i == index => {
            Some(format!("no IK solution: {detail}"))
        }
        R::InsideObstacle { index: i, obstacle } if *i == index => {
            Some(format!("inside {obstacle}"))
        }
        R::OffFloor { index: i } if *i == index => Some("off the floor".into()),
        R::NonFinite { index: i } if *i == index => Some("not finite".into()),
        R::Unbalanced { index: i, margin } if *i == index => {
            Some(format!("unbalanced (margin {margin:.3} m)"))
        }
        _ => None,
    }
}

fn plan_for(robot: &PlacedRobot, points: &[Point3<f64>]) -> MetricPlan {
    let motion = match robot.model.embodiment() {
        Embodiment::Manipulator => PlanMotion::ArmTcpPath {
            world_tcp_targets: points
                .iter()
                .map(|p| WorldTcpTarget {
                    position: [p.x, p.y, p.z],
                    orientation: None,
                    note: "taught".into(),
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
    }
}

fn reason_text(r: &RejectionReason) -> String {
    r.to_string()
}

impl AppState {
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

    /// Adds a taught waypoint for the selected robot. An unreachable one is kept on screen,
    /// refused (red, with its reason) and left out of the plan. For the Scout the point is
    /// put on the floor.
    pub fn add_waypoint(&mut self, world: Point3<f64>) -> Result<(), String> {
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
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let proposal = pipeline.propose(plan_for(&robot, &points));
        let validation = pipeline.validate(proposal);
        let refusal = validation
            .report()
            .reasons()
            .find_map(|r| refuses(r, index));
        match validation {
            Validation::Valid(v) => pipeline.cancel(v),
            Validation::Invalid(r) => pipeline.cancel(r),
        }
        self.stage = PlanStage::None;
        match refusal {
            Some(reason) => {
                self.say(
                    Level::Warn,
                    format!(
                        "waypoint ({:.2}, {:.2}, {:.2}) refused: {reason}",
                        world.x, world.y, world.z
                    ),
                );
                self.waypoints.push(TaughtPoint {
                    world,
                    refused: Some(reason),
                });
            }
            None => {
                self.say(
                    Level::Info,
                    format!(
                        "waypoint {} at ({:.2}, {:.2}, {:.2})",
                        index + 1,
                        world.x,
                        world.y,
                        world.z
                    ),
                );
                self.waypoints.push(TaughtPoint {
                    world,
                    refused: None,
                });
            }
        }
        Ok(())
    }

    /// Removes all taught waypoints and any plan.
    pub fn clear_waypoints(&mut self) {
        self.waypoints.clear();
        self.cancel();
    }

    /// Validates the taught plan and shows its preview (spline, pre-solved trajectory).
    pub fn preview(&mut self) -> Result<(), String> {
        let robot = self
            .selected_robot()
            .cloned()
            .ok_or("select a robot first")?;
        let points = self.accepted_points();
        if points.is_empty() {
            return Err("teach at least one reachable waypoint first".into());
        }
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let proposal = pipeline.propose(plan_for(&robot, &points));
        self.validate(proposal);
        Ok(())
    }

    pub(crate) fn validate(&mut self, proposal: Proposal) {
        let Some(pipeline) = self.pipeline.as_mut() else {
            return;
        };
        // A plan still on screen is superseded: cancelled in the session log, not dropped.
        cancel_stage(&mut self.stage, pipeline);
        let validation = pipeline.validate(proposal);
        self.reasons = validation
            .report()
            .reasons()
            .filter(|r| !matches!(r, RejectionReason::Skipped { .. }))
            .map(reason_text)
            .collect();
        match validation {
            Validation::Valid(v) => {
                self.say(
                    Level::Info,
                    format!(
                        "plan valid: preview {:.2} s — confirm or cancel",
                        v.preview().duration_s()
                    ),
                );
                self.stage = PlanStage::Validated(Box::new(v));
            }
            Validation::Invalid(r) => {
                self.say(
                    Level::Warn,
                    format!("plan rejected: {}", self.reasons.join("; ")),
                );
                self.stage = PlanStage::Rejected(Box::new(r));
            }
        }
    }

    /// Moves waypoint `index` of the previewed plan (an edit: validated again).
    pub fn edit_waypoint(&mut self, index: usize, position: [f64; 3]) -> Result<(), String> {
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let edit = WaypointEdit::Move { index, position };
        let result = match std::mem::take(&mut self.stage) {
            PlanStage::Validated(v) => pipeline.edit(*v, edit),
            PlanStage::Rejected(r) => pipeline.edit(*r, edit),
            other => {
                self.stage = other;
                return Err("no previewed plan to edit".into());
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
                self.validate(proposal);
                Ok(())
            }
            Err(refused) => {
                let refused = *refused;
                self.validate(refused.proposal);
                Err(refused.error.to_string())
            }
        }
    }

    /// Confirms the previewed plan and starts it on the twin.
    pub fn confirm(&mut self) -> Result<(), String> {
        let PlanStage::Validated(v) = std::mem::take(&mut self.stage) else {
            return Err("nothing validated to confirm".into());
        };
        let (Some(mut pipeline), Some(twin)) = (self.pipeline.take(), self.twin.take()) else {
            self.stage = PlanStage::Validated(v);
            return Err("the session is busy".into());
        };
        let robot_id = v.plan().robot_id.clone();
        self.pending_episode = pipeline.episode_of(&format!("desktop-{robot_id}"), v.plan());
        let confirmed = pipeline.confirm(*v);
        let mut job = ExecutionJob::spawn(pipeline, twin, confirmed);
        job.fast = self.fast_playback;
        if !job.is_running() {
            // The session and the twin went with the thread that never started: rebuild them
            // from the scene so that the operator can go on.
            self.pending_episode = None;
            self.say(Level::Error, "the execution thread could not start");
            if let Err(e) = self.rebuild_pipeline().and_then(|_| self.rebuild_twin()) {
                self.say(Level::Error, e);
            }
            return Err("the execution thread could not start".into());
        }
        self.job = Some(job);
        self.stage = PlanStage::Executing;
        self.say(Level::Info, format!("executing on `{robot_id}`"));
        Ok(())
    }

    /// Cancels the plan (any stage before execution).
    pub fn cancel(&mut self) {
        let Some(pipeline) = self.pipeline.as_mut() else {
            return;
        };
        cancel_stage(&mut self.stage, pipeline);
        self.groundings.clear();
        self.image_boxes.clear();
    }

    /// Advances the animation; when the execution is over, takes the twin's result.
    pub fn poll_execution(&mut self) {
        let Some(job) = self.job.as_mut() else { return };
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
                self.say(Level::Error, e);
            }
            return;
        }
        if let Some(s) = snapshot {
            for r in s.robots {
                self.animation.insert(
                    r.id.clone(),
                    RobotState {
                        world_from_base: r.world_from_base,
                        joint_positions: r.joint_positions,
                    },
                );
            }
            for (label, pose) in s.objects {
                if let Some(o) = self.scene.objects.iter_mut().find(|o| o.label == label) {
                    o.world_from_object = pose;
                }
            }
        }
        let Some(f) = finished else { return };
        self.job = None;
        self.stage = PlanStage::None;
        self.animation.clear();
        let crate::exec::Finished {
            pipeline,
            twin,
            result,
        } = *f;
        // The twin is the truth: the scene takes its robots' and objects' states.
        let end = crate::exec::Snapshot::of(&twin);
        for r in end.robots {
            if let Some(s) = self.scene.robot_mut(&r.id) {
                s.world_from_base = r.world_from_base;
                s.joint_positions = r.joint_positions;
            }
        }
        for (label, pose) in end.objects {
            if let Some(o) = self.scene.objects.iter_mut().find(|o| o.label == label) {
                o.world_from_object = pose;
            }
        }
        self.twin = Some(twin);
        self.pipeline = Some(pipeline);
        self.executions_done += 1;
        let recorded = self.pending_episode.take();
        match result {
            Ok(Execution::Done(report)) => {
                // Only a plan the twin executed to the end becomes the episode to save.
                self.last_episode = recorded;
                self.say(Level::Info, format!("execution done: {:?}", report.outcome));
            }
            Ok(Execution::Aborted(report)) => {
                self.say(
                    Level::Warn,
                    format!("execution aborted by the twin: {:?}", report.outcome),
                );
            }
            Err(e) => self.say(Level::Error, format!("execution failed: {e}")),
        }
        self.waypoints_executed = true;
        if let Err(e) = self.rebuild_pipeline() {
            self.say(Level::Error, e);
        }
    }

    /// TCP jog of the selected arm: move the tool by `delta` (world, m) and rotate it by
    /// `rotation` (world roll/pitch/yaw, rad), planned and validated through the pipeline
    /// and, when valid, executed at once — the press of a jog button is the operator's
    /// explicit command, as on a teach pendant. A plan on screen is cancelled first; a
    /// refused jog leaves nothing behind but its reason; a jog is not recorded as an episode.
    pub fn jog_tcp(&mut self, delta: [f64; 3], rotation: [f64; 3]) -> Result<(), String> {
        let robot = self.idle_selected_robot()?;
        self.cancel();
        if robot.model.embodiment() != Embodiment::Manipulator {
            return Err("TCP jog is for arms".into());
        }
        let pose = self.tool_pose(&robot.id).ok_or("no tool pose")?;
        let p = pose.translation.vector + Vector3::from(delta);
        let orientation = (rotation.iter().any(|v| *v != 0.0)).then(|| {
            let r = UnitQuaternion::from_euler_angles(rotation[0], rotation[1], rotation[2])
                * pose.rotation;
            [r.i, r.j, r.k, r.w]
        });
        let mut plan = plan_for(&robot, &[Point3::from(p)]);
        if let PlanMotion::ArmTcpPath { world_tcp_targets } = &mut plan.motion {
            world_tcp_targets[0].orientation = orientation;
            world_tcp_targets[0].note = "jog".into();
        }
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let proposal = pipeline.propose(plan);
        self.validate(proposal);
        match self.stage {
            PlanStage::Validated(_) => {
                self.confirm()?;
                self.pending_episode = None;
                Ok(())
            }
            _ => {
                let reasons = self.reasons.join("; ");
                self.cancel();
                Err(format!("jog refused: {reasons}"))
            }
        }
    }

    /// Saves the last executed plan as an episode.
    pub fn save_episode(&mut self, path: &std::path::Path) -> Result<(), String> {
        let e = self
            .last_episode
            .as_ref()
            .ok_or("no executed plan to save yet")?;
        orcestra_plan::io::save(path, e).map_err(|e| e.to_string())?;
        self.say(Level::Info, format!("episode saved to {}", path.display()));
        Ok(())
    }

    /// Loads an episode to replay.
    pub fn load_episode(&mut self, path: &std::path::Path) -> Result<(), String> {
        let e: Episode = orcestra_plan::io::load(path).map_err(|e| e.to_string())?;
        self.say(
            Level::Info,
            format!(
                "episode `{}` loaded ({} waypoints, robot `{}`)",
                e.name,
                e.waypoint_count(),
                e.robot_id
            ),
        );
        self.loaded_episode = Some(e);
        Ok(())
    }

    /// Replays the loaded (else the last) episode relative to where its robot stands now:
    /// its base-frame waypoints go through the robot's current base pose into a plan, which
    /// is validated and previewed (confirm to run it).
    pub fn replay_episode(&mut self) -> Result<(), String> {
        let e = self
            .loaded_episode
            .clone()
            .or_else(|| self.last_episode.clone())
            .ok_or("no episode loaded")?;
        let robot = match self.scene.robot(&e.robot_id) {
            Some(r) if r.model == e.model => r.clone(),
            _ => self
                .selected_robot()
                .filter(|r| r.model == e.model)
                .cloned()
                .ok_or_else(|| format!("no `{}` robot to replay on", e.model))?,
        };
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let proposal = pipeline
            .propose_episode(&e, Some(&robot.id))
            .map_err(|e| e.to_string())?;
        self.selected = Some(robot.id.clone());
        self.waypoints = self.taught_points_of(proposal.plan());
        self.waypoints_executed = false;
        self.validate(proposal);
        Ok(())
    }
}

/// Cancels a validated or rejected plan in the session log and clears the stage (an
/// execution stays).
fn cancel_stage(stage: &mut PlanStage, pipeline: &mut orcestra_pipeline::Pipeline) {
    match std::mem::take(stage) {
        PlanStage::Validated(v) => pipeline.cancel(*v),
        PlanStage::Rejected(r) => pipeline.cancel(*r),
        PlanStage::Executing => *stage = PlanStage::Executing,
        PlanStage::None => {}
    }
}
