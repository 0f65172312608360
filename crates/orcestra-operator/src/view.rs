//! What front ends draw: the read-only [`OperatorView`] snapshot of the operator's state,
//! and a pipeline preview or rejection turned into render overlays.

use std::collections::HashMap;

use nalgebra::Point3;
use orcestra_pipeline::{Preview, Validation};
use orcestra_plan::{Episode, MetricPlan, PlacedRobot, RejectionReason, Scene, ValidationReport};
use orcestra_render::overlays::{base_ghosts_along, ghosts_along};
use orcestra_render::{
    GroundingMarker, Overlays, PathKind, PlacementGhost, Polyline, ReachVolume, RobotState,
    WaypointMarker, WaypointState,
};

use crate::apply::ExecutionEnd;
use crate::state::{JointInfo, Level, Operator, Placement, PlanStage, TaughtPoint};

/// Ghost poses drawn along a previewed trajectory.
pub const PREVIEW_GHOSTS: usize = 4;

/// The overlays of a pipeline preview: the TCP / hand trail, the targets, ghost poses along
/// the trajectory; for the Scout the route and its predicted path with base ghosts.
pub fn preview_overlays(preview: &Preview, scene: &Scene) -> Overlays {
    let mut o = Overlays::default();
    let robot = scene.robot(preview.robot_id());
    match preview {
        Preview::Arm {
            joint_trajectory,
            world_tcp_path,
            world_targets,
            ..
        }
        | Preview::Humanoid {
            joint_trajectory,
            world_hand_path: world_tcp_path,
            world_targets,
            ..
        } => {
            o.polylines
                .push(Polyline::from_points(world_tcp_path, PathKind::TcpTrail));
            for (i, t) in world_targets.iter().enumerate() {
                o.waypoints
                    .push(WaypointMarker::numbered(Point3::from(*t), i));
            }
            if let Some(r) = robot {
                o.ghosts = ghosts_along(
                    &r.model,
                    &r.world_from_base,
                    joint_trajectory,
                    PREVIEW_GHOSTS,
                )
                .into_iter()
                .map(|g| g.with_tool(r.tool))
                .collect();
            }
        }
        Preview::Base {
            route,
            predicted_path,
            ..
        } => {
            let floor = scene.floor.height;
            o.polylines
                .push(Polyline::route(&route.world_points, floor));
            let predicted: Vec<[f64; 2]> = predicted_path.iter().map(|p| [p[0], p[1]]).collect();
            let mut path = Polyline::route(&predicted, floor);
            path.kind = PathKind::TcpTrail;
            o.polylines.push(path);
            for (i, p) in route.world_points.iter().enumerate() {
                o.waypoints.push(WaypointMarker::numbered(
                    Point3::new(p[0], p[1], floor + 0.03),
                    i,
                ));
            }
            if let Some(r) = robot {
                let z = r.world_from_base.translation.z;
                o.ghosts = base_ghosts_along(&r.model, predicted_path, z, PREVIEW_GHOSTS);
            }
        }
    }
    o
}

/// The overlays of a rejected plan: its waypoints, each one a reason names highlighted with
/// that reason (the others numbered), joined by a line so the operator sees the path.
pub fn rejection_overlays(plan: &MetricPlan, report: &ValidationReport, scene: &Scene) -> Overlays {
    let mut o = Overlays::default();
    let mut points = Vec::new();
    for (i, c) in plan.waypoint_coordinates().iter().enumerate() {
        if c.len() < 2 || !c.iter().all(|v| v.is_finite()) {
            continue;
        }
        let z = c.get(2).copied().unwrap_or(scene.floor.height + 0.03);
        let world = Point3::new(c[0], c[1], z);
        points.push(world);
        let reasons: Vec<String> = report
            .reasons()
            .filter(|r| !matches!(r, RejectionReason::Skipped { .. }))
            .filter(|r| r.waypoint_index() == Some(i))
            .map(ToString::to_string)
            .collect();
        o.waypoints.push(if reasons.is_empty() {
            WaypointMarker::numbered(world, i)
        } else {
            WaypointMarker {
                world,
                state: WaypointState::Rejected {
                    reason: reasons.join("; "),
                },
                label: None,
            }
        });
    }
    if points.len() > 1 {
        o.polylines.push(Polyline {
            points,
            kind: PathKind::Spline,
        });
    }
    o
}

/// The overlays of a validation outcome: the preview when valid, the highlighted waypoints
/// when rejected.
pub fn validation_overlays(validation: &Validation, scene: &Scene) -> Overlays {
    match validation {
        Validation::Valid(v) => preview_overlays(v.preview(), scene),
        Validation::Invalid(r) => rejection_overlays(r.plan(), r.report(), scene),
    }
}

/// What the plan on screen is.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanStatus {
    /// No plan.
    None,
    /// Validated: its preview is shown (confirm or cancel).
    Validated {
        /// The plan's robot.
        robot: String,
        /// Preview duration, s.
        duration_s: f64,
    },
    /// Rejected: the reasons are shown (edit or cancel).
    Rejected {
        /// The plan's robot.
        robot: String,
    },
    /// Confirmed and running on the twin.
    Executing {
        /// The robot.
        robot: String,
    },
}

impl PlanStatus {
    /// Short name for a status panel.
    pub fn name(&self) -> &'static str {
        match self {
            PlanStatus::None => "no plan",
            PlanStatus::Validated { .. } => "previewed (confirm or cancel)",
            PlanStatus::Rejected { .. } => "rejected",
            PlanStatus::Executing { .. } => "executing",
        }
    }
}

/// The selected robot as a control panel shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectedRobot {
    /// The robot as it stands in the scene.
    pub robot: PlacedRobot,
    /// Its movable joints (names and limits), model order.
    pub joints: Vec<JointInfo>,
    /// Its joints now (the scene's, else the model's home), model order.
    pub joint_positions: Vec<f64>,
    /// Its tool's world pose (arms).
    pub world_from_tcp: Option<nalgebra::Isometry3<f64>>,
    /// Whether its reach volume is shown.
    pub reach_shown: bool,
}

/// A read-only snapshot of the operator's state: everything a renderer or a UI draws. Front
/// ends read it and change the state only through [`Operator::apply`].
#[derive(Debug, Clone)]
pub struct OperatorView {
    /// The scene as drawn (without a robot that is being moved: its ghost stands for it).
    pub scene: Scene,
    /// Robot poses that differ from the scene's (the animation while the twin executes).
    pub robot_states: HashMap<String, RobotState>,
    /// Everything drawn over the scene: preview, waypoints, groundings, reach, the ghost.
    pub overlays: Overlays,
    /// The selected robot.
    pub selected: Option<SelectedRobot>,
    /// The placement ghost.
    pub placement: Option<Placement>,
    /// Taught waypoints (or the language plan's), refused ones with their reasons.
    pub waypoints: Vec<TaughtPoint>,
    /// The plan on screen.
    pub plan: PlanStatus,
    /// What the previewed plan's grasps will do, one line each (empty without grasps):
    /// `grasp orange cube (top_down, 50 mm), put down on surface:table_b at (x, y, z)`.
    pub plan_notes: Vec<String>,
    /// Reasons of the last validation (skipped conditions left out).
    pub reasons: Vec<RejectionReason>,
    /// Grounding hits of the last language plan.
    pub groundings: Vec<GroundingMarker>,
    /// Status lines, newest last.
    pub messages: Vec<(Level, String)>,
    /// Whether the twin executes.
    pub executing: bool,
    /// The command waiting for the gateway.
    pub pending_command: Option<String>,
    /// The gateway's URL (`None`: the embedded interpreter).
    pub gateway_url: Option<String>,
    /// Executions finished so far.
    pub executions_done: usize,
    /// How the last execution ended.
    pub last_execution: Option<ExecutionEnd>,
    /// The last plan executed to the end, as an episode (what a save writes).
    pub last_episode: Option<Episode>,
    /// The loaded episode (what a replay replays).
    pub loaded_episode: Option<Episode>,
}

impl OperatorView {
    /// The error lines (a script fails on any).
    pub fn errors(&self) -> Vec<&str> {
        self.messages
            .iter()
            .filter(|(l, _)| *l == Level::Error)
            .map(|(_, t)| t.as_str())
            .collect()
    }
}

impl Operator {
    /// A read-only snapshot of the state, for drawing and UIs.
    pub fn view(&self) -> OperatorView {
        let plan = match &self.stage {
            PlanStage::None => PlanStatus::None,
            PlanStage::Validated(v) => PlanStatus::Validated {
                robot: v.plan().robot_id.clone(),
                duration_s: v.preview().duration_s(),
            },
            PlanStage::Rejected(r) => PlanStatus::Rejected {
                robot: r.plan().robot_id.clone(),
            },
            PlanStage::Executing(robot) => PlanStatus::Executing {
                robot: robot.clone(),
            },
        };
        let selected = self.selected_robot().map(|r| {
            let joints = self.joints.get(&r.id).cloned().unwrap_or_default();
            let joint_positions = match &self.pipeline {
                Some(p) => p.scene_model().current_joints(r),
                None => r.joint_positions.clone(),
            };
            SelectedRobot {
                robot: r.clone(),
                joints,
                joint_positions,
                world_from_tcp: self.tool_pose(&r.id),
                reach_shown: self.reach_shown.contains(&r.id),
            }
        });
        OperatorView {
            scene: self.drawn_scene().into_owned(),
            robot_states: self.robot_states(),
            overlays: self.overlays(),
            selected,
            placement: self.placement.clone(),
            waypoints: self.waypoints.clone(),
            plan,
            plan_notes: self
                .validated()
                .map(|v| crate::tools::grasp_notes(v.preview()))
                .unwrap_or_default(),
            reasons: self.reasons.clone(),
            groundings: self.groundings.clone(),
            messages: self.messages.clone(),
            executing: self.executing(),
            pending_command: self.pending.as_ref().map(|p| p.command.clone()),
            gateway_url: self.gateway_url.clone(),
            executions_done: self.executions_done,
            last_execution: self.last_execution.clone(),
            last_episode: self.last_episode.clone(),
            loaded_episode: self.loaded_episode.clone(),
        }
    }

    /// Everything drawn over the scene now.
    pub fn overlays(&self) -> Overlays {
        let mut o = match &self.stage {
            PlanStage::Validated(v) => preview_overlays(v.preview(), &self.scene),
            PlanStage::Rejected(r) => rejection_overlays(r.plan(), r.report(), &self.scene),
            _ => Overlays::default(),
        };
        // A previewed or rejected plan draws its own numbered (or highlighted) waypoints.
        let previewing = matches!(self.stage, PlanStage::Validated(_) | PlanStage::Rejected(_));
        let mut accepted = Vec::new();
        for w in &self.waypoints {
            match &w.refused {
                Some(reason) => o.waypoints.push(WaypointMarker {
                    world: w.world,
                    state: WaypointState::Rejected {
                        reason: reason.to_string(),
                    },
                    label: None,
                }),
                None => {
                    if !previewing {
                        o.waypoints
                            .push(WaypointMarker::numbered(w.world, accepted.len()));
                    }
                    accepted.push(w.world);
                }
            }
        }
        if accepted.len() > 1
            && !matches!(self.stage, PlanStage::Executing(_) | PlanStage::Rejected(_))
        {
            o.polylines.push(Polyline {
                points: accepted,
                kind: PathKind::Spline,
            });
        }
        o.grounding_markers = self.groundings.clone();
        o.image_boxes = self.image_boxes.clone();
        for id in &self.reach_shown {
            if let Some((centre, radius)) = self.reach_shell(id) {
                o.reach_volumes.push(ReachVolume::Shell { centre, radius });
            }
        }
        if let Some(p) = &self.placement {
            // A moved robot's ghost carries its tool (a new robot has none yet).
            o.placement_tool = p
                .moving
                .as_deref()
                .and_then(|id| self.scene.robot(id))
                .and_then(|r| r.tool);
            o.placement = Some(PlacementGhost {
                model: p.model.clone(),
                world_from_base: p.world_from_base(),
                valid: p.problem.is_none(),
                note: Some(match &p.problem {
                    Some(problem) => problem.to_string(),
                    None => p.surface.clone().unwrap_or_else(|| "floor".into()),
                }),
            });
        }
        o
    }

    /// Robot poses now: the animation while executing (the scene's otherwise).
    pub fn robot_states(&self) -> HashMap<String, RobotState> {
        let mut states = self.animation.clone();
        if let Some(twin) = self.twin.as_ref().filter(|_| !self.executing()) {
            // At rest a robot that holds an object keeps its jaws closed on it, as the twin
            // has them.
            for r in self.scene.robots.iter().filter(|r| r.holding.is_some()) {
                if let Ok(tool_joints) = twin.tool_joint_positions(&r.id) {
                    states.insert(
                        r.id.clone(),
                        RobotState {
                            world_from_base: r.world_from_base,
                            joint_positions: r.joint_positions.clone(),
                            tool_joints,
                        },
                    );
                }
            }
        }
        if let Some(p) = &self.placement
            && let Some(id) = &p.moving
        {
            // The robot being moved is shown only as its ghost.
            states.remove(id);
        }
        states
    }

    /// The scene as drawn (without the robot being moved).
    pub fn drawn_scene(&self) -> std::borrow::Cow<'_, Scene> {
        match self.placement.as_ref().and_then(|p| p.moving.as_ref()) {
            Some(id) => {
                let mut s = self.scene.clone();
                s.robots.retain(|r| &r.id != id);
                std::borrow::Cow::Owned(s)
            }
            None => std::borrow::Cow::Borrowed(&self.scene),
        }
    }
}

/// A camera that frames a plan: the robot (its base and a metre above it) and everything
/// the overlays draw, seen from in front of the robot, to its right and above — for
/// preview pictures of one plan.
pub fn plan_camera(
    scene: &Scene,
    robot_id: &str,
    overlays: &Overlays,
) -> orcestra_render::ViewCamera {
    let mut points: Vec<Point3<f64>> = Vec::new();
    let mut direction = nalgebra::Vector3::new(-0.35, -0.85, 0.6);
    if let Some(r) = scene.robot(robot_id) {
        let base = Point3::from(r.world_from_base.translation.vector);
        points.push(base);
        points.push(base + nalgebra::Vector3::z());
        direction = r.world_from_base.rotation * nalgebra::Vector3::new(0.85, -0.35, 0.6);
        direction.z = 0.6;
    }
    points.extend(overlays.waypoints.iter().map(|w| w.world));
    points.extend(
        overlays
            .polylines
            .iter()
            .flat_map(|p| p.points.iter().copied()),
    );
    orcestra_render::ViewCamera::framing_from(&points, 0.6, direction)
}

/// Renders a scene with `overlays` (a preview, a rejected plan — or none) to a PNG with the
/// headless renderer: what `orcestra render` and `orcestra demo` write. The camera defaults
/// to the scene's own camera, else an overview of the scene.
pub fn render_overlays_png(
    scene: &Scene,
    scene_dir: Option<std::path::PathBuf>,
    overlays: &Overlays,
    camera: Option<orcestra_render::ViewCamera>,
    size: (u32, u32),
    out: &std::path::Path,
) -> Result<orcestra_render::RenderStats, orcestra_render::RenderError> {
    let draw =
        orcestra_render::SceneDrawer::new(scene_dir).draw_list(scene, &HashMap::new(), overlays)?;
    let camera = camera.unwrap_or_else(|| {
        scene.camera.as_ref().map_or_else(
            || orcestra_render::ViewCamera::overview(scene),
            orcestra_render::ViewCamera::from_scene_camera,
        )
    });
    orcestra_render::render_png(&orcestra_render::OffscreenRequest {
        draw,
        camera,
        size,
        out: out.to_path_buf(),
    })
}
