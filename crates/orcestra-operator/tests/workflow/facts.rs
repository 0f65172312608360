//! The facts a workflow case checks after a step or at the end, and how.

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3};
use orcestra_operator::{Operator, OperatorView};
use orcestra_plan::Camera;
use serde::Deserialize;

use crate::work_dir;

/// A fact about the operator's state.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Fact {
    /// A robot with this id is in the scene.
    RobotExists(String),
    /// Joint `index` of `robot` is `value` (± `tolerance`).
    Joint {
        robot: String,
        index: usize,
        value: f64,
        tolerance: f64,
    },
    /// The robot's tool is at `position` (world, ± `tolerance` m).
    ToolNear {
        robot: String,
        position: [f64; 3],
        tolerance: f64,
    },
    /// The robot's tool moved by `delta` since the script began (± `tolerance` m).
    ToolMoved {
        robot: String,
        delta: [f64; 3],
        tolerance: f64,
    },
    /// The robot's base is at `position` (x, y; ± `tolerance` m).
    BaseNear {
        robot: String,
        position: [f64; 2],
        tolerance: f64,
    },
    /// The robot's base height lies in `[min, max]`.
    BaseZ { robot: String, min: f64, max: f64 },
    /// The placement ghost: its base height in `[z_min, z_max]`, on `surface` (`null`: the
    /// floor), with or without a problem.
    Ghost {
        z_min: f64,
        z_max: f64,
        #[serde(default)]
        surface: Option<String>,
        problem: bool,
    },
    /// The robot's reach shell radius lies in `[min, max]`.
    ReachRadius { robot: String, min: f64, max: f64 },
    /// The plan on screen: `none`, `validated`, `rejected` or `executing`.
    Plan(String),
    /// Whether the twin executes.
    Executing(bool),
    /// Executions finished.
    ExecutionsDone(usize),
    /// Whether an executed plan is recorded as an episode.
    LastEpisode(bool),
    /// The loaded episode's waypoints are the recorded one's.
    LoadedEpisodeIsLast,
    /// Which taught waypoints are refused, in order.
    WaypointsRefused(Vec<bool>),
    /// Waypoint `index` is at `position` (± `tolerance` m).
    WaypointNear {
        index: usize,
        position: [f64; 3],
        tolerance: f64,
    },
    /// Waypoint `index` moved by `delta` (x, y) since step `step` (1-based) was performed.
    WaypointMovedSince {
        step: usize,
        index: usize,
        delta: [f64; 2],
        tolerance: f64,
    },
    /// Every waypoint lies on the floor.
    WaypointsOnFloor,
    /// At least this many grounding markers.
    GroundingsAtLeast(usize),
    /// The overlays draw ghost poses along a preview.
    OverlayGhosts(bool),
    /// The overlays draw a polyline of this kind (`tcp_trail`, `spline`, `route`).
    OverlayPolyline(String),
    /// The overlays draw a refused (red) waypoint marker.
    OverlayRefusedMarker(bool),
    /// The number of image-space boxes drawn over the sent view.
    ImageBoxes(usize),
    /// An image-space box contains where the object `label` projects in the view looking
    /// from `eye` at `target` at `size`.
    ImageBoxContains {
        label: String,
        eye: [f64; 3],
        target: [f64; 3],
        size: [u32; 2],
    },
    /// The scene's camera is the one sent with the last `accept_response` step.
    SceneCameraIsSent,
    /// The command waiting for the gateway (`null`: none).
    PendingCommand(Option<String>),
    /// An error status line contains this text.
    ErrorContains(String),
    /// No error status line.
    NoErrors,
    /// The validated preview renders to a PNG with ghost poses and at least this many
    /// colours.
    PreviewPngColours(usize),
    /// The object's centre lies over `surface`'s top face (x, y), its height `z` (±
    /// `tolerance` m).
    ObjectOnSurface {
        label: String,
        surface: String,
        z: f64,
        tolerance: f64,
    },
    /// What the robot holds (`null`: nothing).
    Holding {
        robot: String,
        object: Option<String>,
    },
    /// The robot's tool (`null`: none).
    RobotTool {
        robot: String,
        tool: Option<orcestra_plan::ToolModel>,
    },
    /// A status line contains this text (any level).
    StatusContains(String),
    /// The view's plan notes (what the preview's grasps will do) contain this text.
    PlanNoteContains(String),
    /// The validated preview's ghosts carry this tool.
    GhostTool(Option<orcestra_plan::ToolModel>),
    /// The last execution's report moved this object.
    ReportMoved(String),
}

pub struct Harness {
    pub operator: Operator,
    pub tools_at_start: HashMap<String, Isometry3<f64>>,
    pub waypoints_after: Vec<Vec<Point3<f64>>>,
    pub sent_camera: Option<Camera>,
    pub name: String,
}

fn near(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tolerance)
}

impl Harness {
    pub fn check(&self, fact: &Fact, view: &OperatorView, at: &str) {
        let name = &self.name;
        macro_rules! fail {
            ($what:expr) => {
                panic!("{name}: {at}: {fact:?}: {}", $what)
            };
        }
        let robot = |id: &str| {
            view.scene
                .robot(id)
                .cloned()
                .unwrap_or_else(|| fail!(format!("no robot `{id}`")))
        };
        let tool = |id: &str| {
            self.operator
                .tool_pose(id)
                .unwrap_or_else(|| fail!("no tool pose"))
        };
        match fact {
            Fact::RobotExists(id) => {
                robot(id);
            }
            Fact::Joint {
                robot: id,
                index,
                value,
                tolerance,
            } => {
                let q = robot(id).joint_positions;
                if !q
                    .get(*index)
                    .is_some_and(|v| (v - value).abs() <= *tolerance)
                {
                    fail!(format!("joints {q:?}"));
                }
            }
            Fact::ToolNear {
                robot: id,
                position,
                tolerance,
            } => {
                let p = tool(id).translation.vector;
                if !near(p.as_slice(), position, *tolerance) {
                    fail!(format!("tool at {p:?}"));
                }
            }
            Fact::ToolMoved {
                robot: id,
                delta,
                tolerance,
            } => {
                let start = self.tools_at_start[id].translation.vector;
                let moved = tool(id).translation.vector - start;
                if !near(moved.as_slice(), delta, *tolerance) {
                    fail!(format!("tool moved by {moved:?}"));
                }
            }
            Fact::BaseNear {
                robot: id,
                position,
                tolerance,
            } => {
                let p = robot(id).world_from_base.translation.vector;
                if (p.x - position[0]).hypot(p.y - position[1]) > *tolerance {
                    fail!(format!("base at {p:?}"));
                }
            }
            Fact::BaseZ {
                robot: id,
                min,
                max,
            } => {
                let z = robot(id).world_from_base.translation.z;
                if !(*min..=*max).contains(&z) {
                    fail!(format!("base z {z}"));
                }
            }
            Fact::Ghost {
                z_min,
                z_max,
                surface,
                problem,
            } => {
                let g = view.placement.as_ref().unwrap_or_else(|| fail!("no ghost"));
                let ok = (*z_min..=*z_max).contains(&g.position[2])
                    && g.surface == *surface
                    && g.problem.is_some() == *problem;
                if !ok {
                    fail!(format!("ghost {g:?}"));
                }
            }
            Fact::ReachRadius {
                robot: id,
                min,
                max,
            } => {
                let (_, r) = self
                    .operator
                    .reach_shell(id)
                    .unwrap_or_else(|| fail!("no reach shell"));
                if !(*min..=*max).contains(&r) {
                    fail!(format!("radius {r}"));
                }
            }
            Fact::Plan(name) => {
                let now = match &view.plan {
                    orcestra_operator::PlanStatus::None => "none",
                    orcestra_operator::PlanStatus::Validated { .. } => "validated",
                    orcestra_operator::PlanStatus::Rejected { .. } => "rejected",
                    orcestra_operator::PlanStatus::Executing { .. } => "executing",
                };
                if now != name {
                    fail!(format!("plan is {now}; reasons {:?}", view.reasons));
                }
            }
            Fact::Executing(b) => {
                if view.executing != *b {
                    fail!(format!("executing: {}", view.executing));
                }
            }
            Fact::ExecutionsDone(n) => {
                if view.executions_done != *n {
                    fail!(format!("{} done", view.executions_done));
                }
            }
            Fact::LastEpisode(b) => {
                if view.last_episode.is_some() != *b {
                    fail!(format!("last episode: {:?}", view.last_episode.is_some()));
                }
            }
            Fact::LoadedEpisodeIsLast => {
                let (Some(l), Some(e)) = (&view.loaded_episode, &view.last_episode) else {
                    fail!("no loaded or no recorded episode")
                };
                if l.waypoints != e.waypoints {
                    fail!("waypoints differ");
                }
            }
            Fact::WaypointsRefused(refused) => {
                let now: Vec<bool> = view.waypoints.iter().map(|w| w.refused.is_some()).collect();
                if now != *refused {
                    fail!(format!("{:?}", view.waypoints));
                }
            }
            Fact::WaypointNear {
                index,
                position,
                tolerance,
            } => {
                let w = view
                    .waypoints
                    .get(*index)
                    .unwrap_or_else(|| fail!("no such waypoint"));
                if !near(w.world.coords.as_slice(), position, *tolerance) {
                    fail!(format!("waypoint at {:?}", w.world));
                }
            }
            Fact::WaypointMovedSince {
                step,
                index,
                delta,
                tolerance,
            } => {
                let then = self.waypoints_after[step - 1][*index];
                let now = view.waypoints[*index].world;
                let d = now - then;
                if !near(&[d.x, d.y], delta, *tolerance) {
                    fail!(format!("moved by {d:?}"));
                }
            }
            Fact::WaypointsOnFloor => {
                let floor = view.scene.floor.height;
                if !view
                    .waypoints
                    .iter()
                    .all(|w| w.world.z == floor && w.refused.is_none())
                {
                    fail!(format!("{:?}", view.waypoints));
                }
            }
            Fact::GroundingsAtLeast(n) => {
                if view.groundings.len() < *n {
                    fail!(format!("{:?}", view.groundings));
                }
            }
            Fact::OverlayGhosts(b) => {
                if view.overlays.ghosts.is_empty() == *b {
                    fail!(format!("{} ghosts", view.overlays.ghosts.len()));
                }
            }
            Fact::OverlayPolyline(kind) => {
                let kinds: Vec<String> = view
                    .overlays
                    .polylines
                    .iter()
                    .map(|p| format!("{:?}", p.kind))
                    .collect();
                let wanted = kind.replace('_', "");
                if !kinds.iter().any(|k| k.eq_ignore_ascii_case(&wanted)) {
                    fail!(format!("polylines {kinds:?}"));
                }
            }
            Fact::OverlayRefusedMarker(b) => {
                let any =
                    view.overlays.waypoints.iter().any(|w| {
                        matches!(w.state, orcestra_render::WaypointState::Rejected { .. })
                    });
                if any != *b {
                    fail!(format!("refused marker: {any}"));
                }
            }
            Fact::ImageBoxes(n) => {
                if view.overlays.image_boxes.len() != *n {
                    fail!(format!("{:?}", view.overlays.image_boxes));
                }
            }
            Fact::ImageBoxContains {
                label,
                eye,
                target,
                size,
            } => {
                let camera =
                    orcestra_render::ViewCamera::look_at(Point3::from(*eye), Point3::from(*target));
                let object = view
                    .scene
                    .objects
                    .iter()
                    .find(|o| &o.label == label)
                    .unwrap_or_else(|| fail!("no such object"));
                let size = (size[0], size[1]);
                let ([x, y], _) = camera
                    .project(&object.world_grasp_point(), size)
                    .unwrap_or_else(|| fail!("not in view"));
                let (fx, fy) = (
                    (x / f64::from(size.0)) as f32,
                    (y / f64::from(size.1)) as f32,
                );
                let inside =
                    view.overlays.image_boxes.iter().any(|b| {
                        b.min[0] <= fx && fx <= b.max[0] && b.min[1] <= fy && fy <= b.max[1]
                    });
                if !inside {
                    fail!(format!("({fx}, {fy}) in {:?}", view.overlays.image_boxes));
                }
            }
            Fact::SceneCameraIsSent => {
                if self.operator.scene().camera != self.sent_camera {
                    fail!(format!("{:?}", self.operator.scene().camera));
                }
            }
            Fact::PendingCommand(c) => {
                if view.pending_command != *c {
                    fail!(format!("{:?}", view.pending_command));
                }
            }
            Fact::ErrorContains(text) => {
                if !view.errors().iter().any(|e| e.contains(text.as_str())) {
                    fail!(format!("{:?}", view.errors()));
                }
            }
            Fact::NoErrors => {
                if !view.errors().is_empty() {
                    fail!(format!("{:?}", view.errors()));
                }
            }
            Fact::PreviewPngColours(n) => self.preview_png(*n, &format!("{name}: {at}")),
            _ => self
                .check_tool_fact(fact, view)
                .unwrap_or_else(|e| fail!(e)),
        }
    }

    /// The tool and object facts; `Err` says what was seen instead.
    fn check_tool_fact(&self, fact: &Fact, view: &OperatorView) -> Result<(), String> {
        let robot = |id: &str| view.scene.robot(id).ok_or(format!("no robot `{id}`"));
        match fact {
            Fact::ObjectOnSurface {
                label,
                surface,
                z,
                tolerance,
            } => {
                let o = view.scene.objects.iter().find(|o| &o.label == label);
                let o = o.ok_or("no such object")?;
                let s = view.scene.surfaces.iter().find(|s| &s.id == surface);
                let s = s.ok_or("no such surface")?;
                let p = o.world_from_object.translation.vector;
                if !s.contains_xy(p.x, p.y) || (p.z - z).abs() > *tolerance {
                    return Err(format!("`{label}` at {p:?}"));
                }
            }
            Fact::Holding { robot: id, object } => {
                let holding = robot(id)?.holding.clone();
                if holding != *object {
                    return Err(format!("holds {holding:?}"));
                }
            }
            Fact::RobotTool { robot: id, tool } => {
                let now = robot(id)?.tool;
                if now != *tool {
                    return Err(format!("tool {now:?}"));
                }
            }
            Fact::StatusContains(text) => {
                if !view.messages.iter().any(|(_, m)| m.contains(text.as_str())) {
                    return Err(format!("{:?}", view.messages));
                }
            }
            Fact::PlanNoteContains(text) => {
                if !view.plan_notes.iter().any(|m| m.contains(text.as_str())) {
                    return Err(format!("{:?}", view.plan_notes));
                }
            }
            Fact::GhostTool(tool) => {
                let ghosts = &view.overlays.ghosts;
                if ghosts.is_empty() || ghosts.iter().any(|g| g.tool != *tool) {
                    return Err(format!("{} ghosts", ghosts.len()));
                }
            }
            Fact::ReportMoved(label) => {
                let moved = match view.last_execution.as_ref().map(|e| &e.result) {
                    Some(orcestra_operator::ExecutionResult::Done(r)) => &r.objects_moved,
                    other => return Err(format!("last execution {other:?}")),
                };
                if !moved.iter().any(|m| &m.label == label) {
                    return Err(format!("moved {moved:?}"));
                }
            }
            _ => return Err("not a tool fact".into()),
        }
        Ok(())
    }

    fn preview_png(&self, colours: usize, at: &str) {
        let fail = |what: String| -> String { format!("{at}: preview PNG: {what}") };
        let v = self
            .operator
            .validated()
            .unwrap_or_else(|| panic!("{}", fail("nothing validated".into())));
        let out = work_dir(&self.name).join("preview.png");
        let scene = self.operator.scene();
        let overlays = orcestra_operator::preview_overlays(v.preview(), scene);
        let stats =
            orcestra_operator::render_overlays_png(scene, None, &overlays, None, (320, 240), &out)
                .unwrap_or_else(|e| panic!("{}", fail(e.to_string())));
        if stats.frame.translucent == 0 {
            panic!("{}", fail(format!("no ghost poses drawn: {stats:?}")));
        }
        let image = orcestra_render::RgbaImage::load_png(&out)
            .unwrap_or_else(|e| panic!("{}", fail(e.to_string())));
        if image.distinct_colours() < colours {
            panic!("{}", fail(format!("{} colours", image.distinct_colours())));
        }
    }
}
