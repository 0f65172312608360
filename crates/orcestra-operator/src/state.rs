//! The operator's state and the actions on the scene itself: selection and placement. Every
//! field is private: front ends read [`crate::OperatorView`] snapshots and change the state
//! only through [`Operator::apply`](crate::Operator::apply).

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_pipeline::{Pipeline, PipelineOptions, Rejected, TwinWorld, Validated};
use orcestra_plan::{Episode, PlacedRobot, RejectionReason, RobotModel, Scene};
use orcestra_render::{GroundingMarker, OverlayBox, RobotState};
use orcestra_robot_model::catalogue::home_configuration;

use crate::error::{OperatorError, PlacementProblem};
use crate::exec::ExecutionJob;
use crate::language::PendingCommand;
use crate::picking::placement_problem;

/// A waypoint the operator taught.
#[derive(Debug, Clone, PartialEq)]
pub struct TaughtPoint {
    /// Position, world, m.
    pub world: Point3<f64>,
    /// Why it was refused (kept on screen, left out of the plan).
    pub refused: Option<RejectionReason>,
}

/// Where the current plan stands.
#[derive(Debug, Default)]
pub(crate) enum PlanStage {
    /// No plan.
    #[default]
    None,
    /// Validated: its preview is shown, Confirm or Cancel.
    Validated(Box<Validated>),
    /// Rejected: the reasons are shown; edit or cancel.
    Rejected(Box<Rejected>),
    /// Confirmed and running on the twin (this robot).
    Executing(String),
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
    pub problem: Option<PlacementProblem>,
}

impl Placement {
    /// Its base pose, `world_from_base`.
    pub fn world_from_base(&self) -> Isometry3<f64> {
        let [x, y, z] = self.position;
        Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
    }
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

/// One movable joint of a placed robot: name and limits (rad, or m for prismatic joints).
#[derive(Debug, Clone, PartialEq)]
pub struct JointInfo {
    /// URDF joint name.
    pub name: String,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
}

/// The operator workflow over one scene: a pipeline session, a physics twin, the plan on
/// screen, taught waypoints, placement, the language path and episodes.
pub struct Operator {
    pub(crate) scene: Scene,
    pub(crate) scene_dir: Option<PathBuf>,
    pub(crate) pipeline: Option<Pipeline>,
    pub(crate) twin: Option<TwinWorld>,
    pub(crate) job: Option<ExecutionJob>,
    /// Movable joints of every placed robot, by id.
    pub(crate) joints: BTreeMap<String, Vec<JointInfo>>,
    pub(crate) selected: Option<String>,
    pub(crate) placement: Option<Placement>,
    pub(crate) waypoints: Vec<TaughtPoint>,
    pub(crate) stage: PlanStage,
    pub(crate) reach_shown: BTreeSet<String>,
    pub(crate) groundings: Vec<GroundingMarker>,
    pub(crate) image_boxes: Vec<OverlayBox>,
    pub(crate) gateway_url: Option<String>,
    pub(crate) pending: Option<PendingCommand>,
    pub(crate) messages: Vec<(Level, String)>,
    pub(crate) reasons: Vec<RejectionReason>,
    pub(crate) animation: HashMap<String, RobotState>,
    pub(crate) last_episode: Option<Episode>,
    pub(crate) loaded_episode: Option<Episode>,
    /// The loaded episode's file bytes (an export's provenance hashes the file).
    pub(crate) loaded_episode_bytes: Option<Vec<u8>>,
    /// The episode the running plan records, kept as `last_episode` once the twin has
    /// executed it to the end.
    pub(crate) pending_episode: Option<Episode>,
    pub(crate) executions_done: usize,
    pub(crate) last_execution: Option<crate::apply::ExecutionEnd>,
    pub(crate) fast_playback: bool,
    pub(crate) waypoints_executed: bool,
}

impl std::fmt::Debug for Operator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Operator")
            .field("scene", &self.scene.name)
            .field("selected", &self.selected)
            .finish_non_exhaustive()
    }
}

impl Operator {
    /// An operator over `scene` (relative paths resolve against `scene_dir`): builds the
    /// pipeline session and the twin; the first robot is selected.
    pub fn new(scene: Scene, scene_dir: Option<PathBuf>) -> Result<Operator, OperatorError> {
        let mut s = Operator {
            scene,
            scene_dir,
            pipeline: None,
            twin: None,
            job: None,
            joints: BTreeMap::new(),
            selected: None,
            placement: None,
            waypoints: Vec::new(),
            stage: PlanStage::None,
            reach_shown: BTreeSet::new(),
            groundings: Vec::new(),
            image_boxes: Vec::new(),
            gateway_url: None,
            pending: None,
            messages: Vec::new(),
            reasons: Vec::new(),
            animation: HashMap::new(),
            last_episode: None,
            loaded_episode: None,
            loaded_episode_bytes: None,
            pending_episode: None,
            executions_done: 0,
            last_execution: None,
            fast_playback: false,
            waypoints_executed: false,
        };
        s.selected = s.scene.robots.first().map(|r| r.id.clone());
        s.rebuild_pipeline()?;
        s.rebuild_twin()?;
        Ok(s)
    }

    /// Language commands go to the gateway at `url` (the front end sends them and answers
    /// with [`orcestra_plan::OperatorStep::AcceptResponse`]); `None`: the embedded
    /// interpreter answers at once.
    pub fn set_gateway(&mut self, url: Option<String>) {
        self.gateway_url = url;
    }

    /// Play executions as fast as the twin runs (scripts) instead of in real time.
    pub fn set_fast_playback(&mut self, fast: bool) {
        self.fast_playback = fast;
        if let Some(job) = self.job.as_mut() {
            job.fast = fast;
        }
    }

    /// The folder relative paths of the scene resolve against.
    pub fn scene_dir(&self) -> Option<&std::path::Path> {
        self.scene_dir.as_deref()
    }

    /// The scene as the operator sees it (the twin's end states after each execution).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The validated plan on screen, if any.
    pub fn validated(&self) -> Option<&Validated> {
        match &self.stage {
            PlanStage::Validated(v) => Some(v),
            _ => None,
        }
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

    /// Whether an execution is running.
    pub fn executing(&self) -> bool {
        self.job.is_some()
    }

    /// Refuses an action while the twin executes.
    pub(crate) fn ensure_idle(&self) -> Result<(), OperatorError> {
        if self.executing() {
            return Err(OperatorError::Busy);
        }
        Ok(())
    }

    /// The selected robot, when nothing executes.
    pub(crate) fn idle_selected_robot(&self) -> Result<PlacedRobot, OperatorError> {
        self.ensure_idle()?;
        self.selected_robot()
            .cloned()
            .ok_or(OperatorError::NoRobotSelected)
    }

    /// The selected robot.
    pub(crate) fn selected_robot(&self) -> Option<&PlacedRobot> {
        self.selected.as_deref().and_then(|id| self.scene.robot(id))
    }

    pub(crate) fn pipeline_mut(&mut self) -> Result<&mut Pipeline, OperatorError> {
        self.pipeline.as_mut().ok_or(OperatorError::SessionBusy)
    }

    pub(crate) fn rebuild_pipeline(&mut self) -> Result<(), OperatorError> {
        let p = Pipeline::new(self.scene.clone(), PipelineOptions::default())?;
        // Bases and humanoids stand on their wheels and feet as the pipeline and the twin
        // model them: what is drawn, previewed and executed is the same pose.
        for (mine, modelled) in self.scene.robots.iter_mut().zip(&p.scene().robots) {
            if mine.id == modelled.id {
                mine.world_from_base = modelled.world_from_base;
            }
        }
        self.joints = self
            .scene
            .robots
            .iter()
            .filter_map(|r| {
                let d = p.scene_model().description(&r.id)?;
                let joints = d
                    .movable_joint_names()
                    .iter()
                    .zip(d.movable_joint_limits())
                    .map(|(name, l)| JointInfo {
                        name: (*name).to_owned(),
                        lower: l.lower,
                        upper: l.upper,
                    })
                    .collect();
                Some((r.id.clone(), joints))
            })
            .collect();
        self.pipeline = Some(p);
        Ok(())
    }

    pub(crate) fn rebuild_twin(&mut self) -> Result<(), OperatorError> {
        let pipeline = self.pipeline.as_ref().ok_or(OperatorError::SessionBusy)?;
        self.twin = Some(pipeline.build_twin()?);
        Ok(())
    }

    /// After a scene edit (a robot placed or moved): drop the plan, rebuild the session and
    /// the twin.
    pub(crate) fn scene_changed(&mut self) -> Result<(), OperatorError> {
        self.drop_plan();
        self.rebuild_pipeline()?;
        self.rebuild_twin()
    }

    /// Cancels any plan on screen and its language overlays.
    pub(crate) fn drop_plan(&mut self) {
        if let Some(pipeline) = self.pipeline.as_mut() {
            crate::teach::cancel_stage(&mut self.stage, pipeline);
        }
        self.groundings.clear();
        self.image_boxes.clear();
    }

    /// Selects a robot (clears taught waypoints of another robot).
    pub(crate) fn select(&mut self, id: &str) -> Result<(), OperatorError> {
        self.ensure_idle()?;
        if self.scene.robot(id).is_none() {
            return Err(OperatorError::UnknownRobot(id.to_owned()));
        }
        if self.selected.as_deref() != Some(id) {
            self.selected = Some(id.to_owned());
            self.waypoints.clear();
            self.waypoints_executed = false;
            self.drop_plan();
        }
        Ok(())
    }

    /// Starts placing a new robot of `model` (the ghost follows the pointer).
    pub(crate) fn begin_placement(&mut self, model: RobotModel) -> Result<(), OperatorError> {
        self.ensure_idle()?;
        self.placement = Some(Placement {
            model,
            moving: None,
            position: [0.0, 0.0, self.scene.floor.height],
            yaw: 0.0,
            surface: None,
            problem: None,
        });
        Ok(())
    }

    /// Starts moving an existing robot (reposition before a replay).
    pub(crate) fn begin_move(&mut self, id: &str) -> Result<(), OperatorError> {
        self.ensure_idle()?;
        let r = self
            .scene
            .robot(id)
            .ok_or_else(|| OperatorError::UnknownRobot(id.to_owned()))?;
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
        self.update_placement(p.x, p.y, yaw).map(|_| ())
    }

    /// Moves the ghost to `(x, y)` with `yaw`: it lands on the support under it.
    pub(crate) fn update_placement(
        &mut self,
        x: f64,
        y: f64,
        yaw: f64,
    ) -> Result<&Placement, OperatorError> {
        let p = self.placement.as_ref().ok_or(OperatorError::NotPlacing)?;
        let ignore = p.moving.clone();
        let model = p.model.clone();
        let (z, surface) = self.scene.support_at(x, y);
        let surface = surface.map(str::to_owned);
        // A base or humanoid stands on its wheels or feet, not on its base frame.
        let ghost = PlacedRobot {
            holding: None,
            tool: None,
            id: String::new(),
            model: model.clone(),
            world_from_base: orcestra_plan::planar_pose(x, y, z, yaw),
            joint_positions: Vec::new(),
        };
        let lift = orcestra_pipeline::scene_model::support_lift(&self.scene, &ghost);
        let problem = placement_problem(&self.scene, x, y, ignore.as_deref());
        let p = self.placement.as_mut().ok_or(OperatorError::NotPlacing)?;
        p.position = [x, y, z + lift];
        p.yaw = yaw;
        p.surface = surface;
        p.problem = problem;
        Ok(p)
    }

    /// Places the ghost: a new robot joins the scene (or the moved one stands there) and is
    /// selected. Returns its id.
    pub(crate) fn confirm_placement(&mut self) -> Result<(String, Placement), OperatorError> {
        self.ensure_idle()?;
        let p = self.placement.clone().ok_or(OperatorError::NotPlacing)?;
        if let Some(problem) = &p.problem {
            return Err(OperatorError::PlacementRefused(problem.clone()));
        }
        let id = match &p.moving {
            Some(id) => {
                if let Some(r) = self.scene.robot_mut(id) {
                    r.world_from_base = p.world_from_base();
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
                    holding: None,
                    tool: None,
                    id: id.clone(),
                    model: p.model.clone(),
                    world_from_base: p.world_from_base(),
                    joint_positions: home_configuration(&p.model).to_vec(),
                });
                id
            }
        };
        self.placement = None;
        self.scene_changed()?;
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
        self.waypoints_executed = false;
        Ok((id, p))
    }

    /// World pose of a robot's tool link (arms), by forward kinematics in the session's
    /// scene model.
    pub fn tool_pose(&self, id: &str) -> Option<Isometry3<f64>> {
        let pipeline = self.pipeline.as_ref()?;
        let r = self.scene.robot(id)?;
        let info = orcestra_robot_model::model_info(&r.model)?;
        let tool = info.tool_link?;
        let model = pipeline.scene_model();
        let d = model.description(id)?;
        let poses = model
            .world_link_poses(r, info.base_link, &model.current_joints(r))
            .ok()?;
        poses.get(d.link_id(tool).ok()?).copied()
    }

    /// Reach shell of an arm: centre at the shoulder joint, radius the summed lengths from
    /// the shoulder to the tool (an upper bound of the reach, for drawing).
    pub fn reach_shell(&self, id: &str) -> Option<(Point3<f64>, f64)> {
        let pipeline = self.pipeline.as_ref()?;
        let r = self.scene.robot(id)?;
        if r.model.embodiment() != orcestra_plan::Embodiment::Manipulator {
            return None;
        }
        let info = orcestra_robot_model::model_info(&r.model)?;
        let tool = info.tool_link?;
        let model = pipeline.scene_model();
        let d = model.description(id)?;
        let poses = model
            .world_link_poses(r, info.base_link, &model.current_joints(r))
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

/// Id prefix of support surfaces a headset detected (Quest's scene model, a scripted
/// source): they replace each other, never the scene's own tables.
pub const DETECTED_SURFACE_PREFIX: &str = "detected_";

impl Operator {
    /// Real surfaces from the headset: `tables` become support surfaces (ids prefixed
    /// [`crate::DETECTED_SURFACE_PREFIX`], replacing the previous detection) and `floor_height`,
    /// when given, the floor. The scene must stay sane (it is checked) and nothing may be
    /// executing; the plan on screen is dropped, placed robots and taught waypoints stay.
    pub fn set_detected_surfaces(
        &mut self,
        tables: Vec<orcestra_plan::SupportSurface>,
        floor_height: Option<f64>,
    ) -> Result<(), OperatorError> {
        self.ensure_idle()?;
        let mut scene = self.scene.clone();
        scene
            .surfaces
            .retain(|s| !s.id.starts_with(DETECTED_SURFACE_PREFIX));
        for mut t in tables {
            if !t.id.starts_with(DETECTED_SURFACE_PREFIX) {
                t.id = format!("{DETECTED_SURFACE_PREFIX}{}", t.id);
            }
            scene.surfaces.push(t);
        }
        if let Some(h) = floor_height {
            scene.floor.height = h;
        }
        scene.check().map_err(OperatorError::Surfaces)?;
        if scene == self.scene {
            return Ok(());
        }
        self.scene = scene;
        self.scene_changed()
    }
}
