//! The desktop's state and the operator actions on it, independent of the window (the UI and
//! the script runner call the same methods). Every plan goes through
//! [`orcestra_pipeline::Pipeline`]; placement and joint jogging edit the scene snapshot.

use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_pipeline::TwinWorld;
use orcestra_pipeline::{Pipeline, PipelineOptions, Rejected, Validated};
use orcestra_plan::{Embodiment, Episode, PlacedRobot, RobotModel, Scene};
use orcestra_render::robots::ModelCache;
use orcestra_render::{GroundingMarker, RobotState};
use orcestra_robot_model::{catalogue::home_configuration, model_info};

use crate::exec::ExecutionJob;
use crate::picking::placement_problem;

/// A waypoint the operator clicked.
#[derive(Debug, Clone, PartialEq)]
pub struct TaughtPoint {
    /// Position, world, m.
    pub world: Point3<f64>,
    /// Why it was refused (kept on screen, left out of the plan).
    pub refused: Option<String>,
}

/// Where the current plan stands.
#[derive(Debug, Default)]
pub enum PlanStage {
    /// No plan.
    #[default]
    None,
    /// Validated: its preview is shown, Confirm or Cancel.
    Validated(Box<Validated>),
    /// Rejected: the reasons are shown; edit or cancel.
    Rejected(Box<Rejected>),
    /// Confirmed and running on the twin.
    Executing,
}

impl PlanStage {
    /// Short name for the status panel.
    pub fn name(&self) -> &'static str {
        match self {
            PlanStage::None => "no plan",
            PlanStage::Validated(_) => "previewed (confirm or cancel)",
            PlanStage::Rejected(_) => "rejected",
            PlanStage::Executing => "executing",
        }
    }
}

/// The translucent robot being placed.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Which robot.
    pub model: RobotModel,
    /// An existing robot being moved, else a new one.
    pub moving: Option<String>,
    /// Base position, world, m (z from the support under it).
    pub position: [f64; 3],
    /// Yaw about world z, rad.
    pub yaw: f64,
    /// The support surface it stands on (`None`: floor).
    pub surface: Option<String>,
    /// Why it cannot be placed there.
    pub problem: Option<String>,
}

impl Placement {
    /// Its base pose.
    pub fn pose(&self) -> Isometry3<f64> {
        let [x, y, z] = self.position;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }
}

/// What a mouse click in the 3-D view does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tool {
    /// Orbit / pan / zoom only.
    #[default]
    Navigate,
    /// The placement ghost follows the mouse; click places.
    Place,
    /// Clicks add waypoints (arms: on the mouse ray at the teach depth; the Scout: on the floor).
    Teach,
}

/// Severity of a status line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Information.
    Info,
    /// A refusal or rejection (expected in operation).
    Warn,
    /// Something failed.
    Error,
}

/// The desktop state.
pub struct AppState {
    /// The scene as the operator sees it (updated from the twin after each execution).
    pub scene: Scene,
    /// Folder relative paths resolve against.
    pub scene_dir: Option<PathBuf>,
    pub(crate) pipeline: Option<Pipeline>,
    pub(crate) twin: Option<TwinWorld>,
    pub(crate) job: Option<ExecutionJob>,
    /// Robot descriptions (forward kinematics for TCP poses and reach).
    pub models: ModelCache,
    /// The robot the control panel works on.
    pub selected: Option<String>,
    /// The click tool.
    pub tool: Tool,
    /// The placement ghost.
    pub placement: Option<Placement>,
    /// Taught waypoints (or the language plan's, for editing).
    pub waypoints: Vec<TaughtPoint>,
    /// Depth of a taught waypoint along the mouse ray, m (mouse wheel in teach mode).
    pub teach_depth: f64,
    /// The current plan.
    pub stage: PlanStage,
    /// Robots whose reach volume is shown.
    pub reach_shown: BTreeSet<String>,
    /// The language command box.
    pub command_text: String,
    /// Grounding hits of the last language plan.
    pub groundings: Vec<GroundingMarker>,
    /// The last gateway response's groundings over the image that was sent (fractions of
    /// the view; front ends clear them when the view moves).
    pub image_boxes: Vec<orcestra_render::OverlayBox>,
    /// Gateway URL for the language path (`None`: the embedded interpreter).
    pub gateway_url: Option<String>,
    /// A command sent to the gateway and not answered yet (the front end owns the request).
    pub pending_command: Option<String>,
    /// Status lines, newest last.
    pub messages: Vec<(Level, String)>,
    /// Reasons of the last validation.
    pub reasons: Vec<String>,
    /// Robot poses while an execution is animated.
    pub animation: HashMap<String, RobotState>,
    /// The last executed plan as an episode (to save).
    pub last_episode: Option<Episode>,
    /// A loaded episode (to replay).
    pub loaded_episode: Option<Episode>,
    /// The episode the running plan records, kept as [`Self::last_episode`] once the twin
    /// has executed it to the end.
    pub(crate) pending_episode: Option<Episode>,
    /// Number of executions finished.
    pub executions_done: usize,
    /// Play executions as fast as the twin runs (scripts) instead of in real time.
    pub fast_playback: bool,
    /// The waypoints shown are those of the executed plan (cleared when teaching resumes).
    pub waypoints_executed: bool,
}

impl std::fmt::Debug for AppState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AppState")
            .field("scene", &self.scene.name)
            .field("stage", &self.stage.name())
            .finish_non_exhaustive()
    }
}

impl AppState {
    /// A state over `scene`: builds the pipeline session and the twin.
    pub fn new(scene: Scene, scene_dir: Option<PathBuf>) -> Result<AppState, String> {
        let mut s = AppState {
            models: ModelCache::new(scene_dir.clone()),
            scene,
            scene_dir,
            pipeline: None,
            twin: None,
            job: None,
            selected: None,
            tool: Tool::Navigate,
            placement: None,
            waypoints: Vec::new(),
            teach_depth: 1.2,
            stage: PlanStage::None,
            reach_shown: BTreeSet::new(),
            command_text: String::new(),
            groundings: Vec::new(),
            image_boxes: Vec::new(),
            gateway_url: None,
            pending_command: None,
            messages: Vec::new(),
            reasons: Vec::new(),
            animation: HashMap::new(),
            last_episode: None,
            loaded_episode: None,
            pending_episode: None,
            executions_done: 0,
            fast_playback: false,
            waypoints_executed: false,
        };
        s.selected = s.scene.robots.first().map(|r| r.id.clone());
        s.rebuild_pipeline()?;
        s.rebuild_twin()?;
        Ok(s)
    }

    /// Adds a status line (and logs it).
    pub fn say(&mut self, level: Level, text: impl Into<String>) {
        let text = text.into();
        match level {
            Level::Info => tracing::info!("{text}"),
            Level::Warn => tracing::warn!("{text}"),
            Level::Error => tracing::error!("{text}"),
        }
        self.messages.push((level, text));
        if self.messages.len() > 200 {
            self.messages.remove(0);
        }
    }

    /// Errors reported so far (a script fails on any).
    pub fn errors(&self) -> Vec<&str> {
        self.messages
            .iter()
            .filter(|(l, _)| *l == Level::Error)
            .map(|(_, t)| t.as_str())
            .collect()
    }

    /// Whether an execution is running.
    pub fn executing(&self) -> bool {
        self.job.is_some()
    }

    /// Refuses an action while the twin executes.
    pub(crate) fn ensure_idle(&self) -> Result<(), String> {
        if self.executing() {
            return Err("wait for the execution to finish".into());
        }
        Ok(())
    }

    /// The selected robot, when nothing executes.
    pub(crate) fn idle_selected_robot(&self) -> Result<PlacedRobot, String> {
        self.ensure_idle()?;
        self.selected_robot()
            .cloned()
            .ok_or_else(|| "select a robot first".to_owned())
    }

    pub(crate) fn rebuild_pipeline(&mut self) -> Result<(), String> {
        let p = Pipeline::new(self.scene.clone(), PipelineOptions::default())
            .map_err(|e| format!("pipeline: {e}"))?;
        // Bases and humanoids stand on their wheels and feet as the pipeline and the twin
        // model them: what is drawn, previewed and executed is the same pose.
        for (mine, modelled) in self.scene.robots.iter_mut().zip(&p.scene().robots) {
            if mine.id == modelled.id {
                mine.world_from_base = modelled.world_from_base;
            }
        }
        self.pipeline = Some(p);
        Ok(())
    }

    pub(crate) fn rebuild_twin(&mut self) -> Result<(), String> {
        let pipeline = self.pipeline.as_ref().ok_or("no pipeline session")?;
        let t = pipeline.build_twin().map_err(|e| format!("twin: {e}"))?;
        self.twin = Some(t);
        Ok(())
    }

    /// After a scene edit: drop the plan, rebuild the session and the twin.
    pub(crate) fn scene_changed(&mut self) {
        self.stage = PlanStage::None;
        self.groundings.clear();
        if let Err(e) = self.rebuild_pipeline().and_then(|_| self.rebuild_twin()) {
            self.say(Level::Error, e);
        }
    }

    /// The selected robot.
    pub fn selected_robot(&self) -> Option<&PlacedRobot> {
        self.selected.as_deref().and_then(|id| self.scene.robot(id))
    }

    /// Selects a robot (clears taught waypoints of another robot).
    pub fn select(&mut self, id: &str) -> Result<(), String> {
        self.ensure_idle()?;
        if self.scene.robot(id).is_none() {
            return Err(format!("no robot `{id}` in the scene"));
        }
        if self.selected.as_deref() != Some(id) {
            self.selected = Some(id.to_owned());
            self.waypoints.clear();
            self.waypoints_executed = false;
            self.stage = PlanStage::None;
        }
        Ok(())
    }

    /// Starts placing a new robot of `model` (the ghost follows the mouse).
    pub fn begin_placement(&mut self, model: RobotModel) {
        if self.executing() {
            self.say(Level::Warn, "wait for the execution to finish");
            return;
        }
        self.placement = Some(Placement {
            model,
            moving: None,
            position: [0.0, 0.0, self.scene.floor.height],
            yaw: 0.0,
            surface: None,
            problem: None,
        });
        self.tool = Tool::Place;
    }

    /// Starts moving an existing robot (reposition before a replay).
    pub fn begin_move(&mut self, id: &str) -> Result<(), String> {
        self.ensure_idle()?;
        let r = self
            .scene
            .robot(id)
            .ok_or_else(|| format!("no robot `{id}`"))?;
        let p = r.world_from_base.translation.vector;
        let (_, _, yaw) = r.world_from_base.rotation.euler_angles();
        self.placement = Some(Placement {
            model: r.model.clone(),
            moving: Some(id.to_owned()),
            position: [p.x, p.y, p.z],
            yaw,
            surface: None,
            problem: None,
        });
        self.tool = Tool::Place;
        self.update_placement(p.x, p.y, yaw);
        Ok(())
    }

    /// Moves the ghost to `(x, y)` with `yaw`: it lands on the support under it.
    pub fn update_placement(&mut self, x: f64, y: f64, yaw: f64) {
        let Some(p) = self.placement.as_ref() else {
            return;
        };
        let ignore = p.moving.clone();
        let model = p.model.clone();
        let (z, surface) = self.scene.support_at(x, y);
        let surface = surface.map(str::to_owned);
        // A base or humanoid stands on its wheels or feet, not on its base frame.
        let ghost = PlacedRobot {
            id: String::new(),
            model: model.clone(),
            world_from_base: orcestra_plan::planar_pose(x, y, z, yaw),
            joint_positions: Vec::new(),
        };
        let lift = orcestra_pipeline::scene_model::support_lift(&self.scene, &ghost);
        let z = z + lift;
        let problem = placement_problem(&self.scene, x, y, ignore.as_deref());
        if let Some(p) = self.placement.as_mut() {
            p.position = [x, y, z];
            p.yaw = yaw;
            p.surface = surface;
            p.problem = problem;
        }
    }

    /// Places the ghost: a new robot joins the scene (or the moved one stands there).
    pub fn confirm_placement(&mut self) -> Result<String, String> {
        self.ensure_idle()?;
        let p = self.placement.clone().ok_or("nothing is being placed")?;
        if let Some(problem) = &p.problem {
            return Err(format!("cannot place here: {problem}"));
        }
        let id = match &p.moving {
            Some(id) => {
                if let Some(r) = self.scene.robot_mut(id) {
                    r.world_from_base = p.pose();
                }
                id.clone()
            }
            None => {
                let key = p.model.key();
                let id = (1..)
                    .map(|n| {
                        if n == 1 {
                            key.to_owned()
                        } else {
                            format!("{key}_{n}")
                        }
                    })
                    .find(|id| self.scene.robot(id).is_none())
                    .unwrap_or_else(|| key.to_owned());
                self.scene.robots.push(PlacedRobot {
                    id: id.clone(),
                    model: p.model.clone(),
                    world_from_base: p.pose(),
                    joint_positions: home_configuration(&p.model).to_vec(),
                });
                id
            }
        };
        self.placement = None;
        self.tool = Tool::Navigate;
        self.scene_changed();
        let where_ = p.surface.as_deref().unwrap_or("the floor");
        self.say(
            Level::Info,
            format!(
                "placed `{id}` on {where_} at ({:.2}, {:.2})",
                p.position[0], p.position[1]
            ),
        );
        self.selected = Some(id.clone());
        self.waypoints.clear();
        Ok(id)
    }

    /// Drops the placement ghost.
    pub fn cancel_placement(&mut self) {
        self.placement = None;
        self.tool = Tool::Navigate;
    }

    /// Sets one joint of a robot in the scene snapshot (joint jog, within the limits, refused
    /// where the robot would hit the scene or itself; the twin is rebuilt).
    pub fn set_joint(&mut self, id: &str, index: usize, value: f64) -> Result<(), String> {
        self.ensure_idle()?;
        let model = self
            .scene
            .robot(id)
            .ok_or_else(|| format!("no robot `{id}`"))?
            .model
            .clone();
        let visual = self.models.get(&model).map_err(|e| e.to_string())?;
        let limits = visual.description.movable_joint_limits();
        let limit = limits
            .get(index)
            .ok_or_else(|| format!("joint {index} does not exist"))?;
        if !value.is_finite() {
            return Err("joint value is not finite".into());
        }
        let value = value.clamp(limit.lower, limit.upper);
        let mut q = match self.scene.robot(id) {
            Some(r) if r.joint_positions.len() == visual.default_joints.len() => {
                r.joint_positions.clone()
            }
            _ => visual.default_joints.clone(),
        };
        q[index] = value;
        // The jog is refused where the robot would hit the scene or itself: a slider dragged
        // into a table stops at the last free value.
        if let Some(pipeline) = &self.pipeline
            && let Some(reason) = pipeline
                .configuration_collision(id, &q)
                .map_err(|e| e.to_string())?
        {
            let text = format!("joint jog refused: {reason}");
            self.say(Level::Warn, text.clone());
            return Err(text);
        }
        if let Some(r) = self.scene.robot_mut(id) {
            r.joint_positions = q;
        }
        self.scene_changed();
        Ok(())
    }

    /// World pose of a robot's tool link (arms), by forward kinematics of its URDF.
    pub fn tool_pose(&mut self, id: &str) -> Option<Isometry3<f64>> {
        let r = self.scene.robot(id)?.clone();
        let tool = model_info(&r.model)?.tool_link?;
        let visual = self.models.get(&r.model).ok()?;
        let poses = visual
            .world_link_poses(&r.world_from_base, &r.joint_positions)
            .ok()?;
        let link = visual.description.link_id(tool).ok()?;
        poses.get(link).copied()
    }

    /// Reach shell of an arm: centre at the shoulder joint, radius the summed lengths from
    /// the shoulder to the tool (an upper bound of the reach).
    pub fn reach_shell(&mut self, id: &str) -> Option<(Point3<f64>, f64)> {
        let r = self.scene.robot(id)?.clone();
        if r.model.embodiment() != Embodiment::Manipulator {
            return None;
        }
        let tool = model_info(&r.model)?.tool_link?;
        let visual = self.models.get(&r.model).ok()?;
        let d = &visual.description;
        let poses = visual
            .world_link_poses(&r.world_from_base, &r.joint_positions)
            .ok()?;
        let mut origins: Vec<Point3<f64>> = d
            .movable_joints
            .iter()
            .map(|&j| Point3::from(poses[d.joints[j].child_link].translation.vector))
            .collect();
        origins.push(Point3::from(
            poses[d.link_id(tool).ok()?].translation.vector,
        ));
        let shoulder = *origins.get(1)?;
        let radius = origins[1..].windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        Some((shoulder, radius))
    }
}
