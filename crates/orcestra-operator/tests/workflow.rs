//! The operator workflow as data: every `tests/workflows/*.json` case is an operator script
//! (the `operator_script` format) with its expected outcome — per step, `"ok"`, the outcome's
//! kind or the refusal's kind (and the rejection reason a refused jog carries), plus facts
//! checked after a step or at the end (robot placed, tool where it should be, episode
//! recorded, overlays drawn, ...). One harness performs every step through
//! `Operator::apply`, without a window.
//!
//! Case format (`schema_version` 1, unknown fields refused):
//! `{"schema_version": 1, "scene": "reference" | "default", "gateway": URL?,
//!   "script": <operator_script>, "expect": [<step expectation>, ...], "facts": [<fact>, ...]}`
//! where a step expectation is `"ok"` or `{"outcome"?: kind, "refused"?: kind, "reason"?:
//! reason, "facts"?: [...]}` and a fact is one of [`Fact`]'s variants (snake_case).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3};
use orcestra_operator::{Operator, OperatorError, OperatorStep, OperatorView, StepOutcome};
use orcestra_plan::{Camera, OperatorScript, Scene};
use serde::Deserialize;

/// One workflow case.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    schema_version: u32,
    /// `reference` (the render crate's frozen copy of the default scene) or `default` (the
    /// embedded default scene).
    scene: String,
    /// Language commands go to this gateway (pending until an `accept_response` step).
    #[serde(default)]
    gateway: Option<String>,
    script: serde_json::Value,
    expect: Vec<StepExpect>,
    #[serde(default)]
    facts: Vec<Fact>,
}

/// What one step must do.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum StepExpect {
    /// `"ok"`: any outcome.
    Ok(String),
    /// Details.
    Detailed(Detail),
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Detail {
    /// The outcome's kind (`StepOutcome::kind`).
    #[serde(default)]
    outcome: Option<String>,
    /// The refusal's kind (`OperatorError::kind`).
    #[serde(default)]
    refused: Option<String>,
    /// The rejection reason a refused jog carries (its serde tag, e.g. `collision`).
    #[serde(default)]
    reason: Option<String>,
    /// Facts that hold right after the step.
    #[serde(default)]
    facts: Vec<Fact>,
}

/// A fact about the operator's state.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
enum Fact {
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
}

struct Harness {
    operator: Operator,
    tools_at_start: HashMap<String, Isometry3<f64>>,
    waypoints_after: Vec<Vec<Point3<f64>>>,
    sent_camera: Option<Camera>,
    name: String,
}

fn scene(name: &str) -> Scene {
    match name {
        "reference" => {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../orcestra-render/tests/reference/reference_scene.json");
            orcestra_plan::io::load(&path).unwrap_or_else(|e| panic!("{e}"))
        }
        "default" => orcestra_plan::default_scene(),
        other => panic!("unknown scene `{other}`"),
    }
}

fn near(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tolerance)
}

/// Where a case's relative file names (episodes, screenshots) go: a private folder.
fn work_dir(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("orcestra-workflow-{}-{name}", std::process::id()))
}

/// Makes relative paths of file steps point into the case's private folder.
fn localise(step: OperatorStep, dir: &Path) -> OperatorStep {
    let put = |p: String| dir.join(p).to_string_lossy().into_owned();
    match step {
        OperatorStep::SaveEpisode(p) => OperatorStep::SaveEpisode(put(p)),
        OperatorStep::LoadEpisode(p) => OperatorStep::LoadEpisode(put(p)),
        OperatorStep::Screenshot(p) => OperatorStep::Screenshot(put(p)),
        other => other,
    }
}

impl Harness {
    fn check(&self, fact: &Fact, view: &OperatorView, at: &str) {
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
        }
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

fn reason_tag(e: &OperatorError) -> Option<String> {
    let reason = e.reason()?;
    let value = serde_json::to_value(reason).ok()?;
    value.get("reason")?.as_str().map(str::to_owned)
}

fn run_case(path: &Path) {
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    let text = std::fs::read_to_string(path).unwrap();
    let case: Case = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(case.schema_version, 1, "{name}");
    let script: OperatorScript =
        orcestra_plan::io::from_json_str(&case.script.to_string(), &format!("{name}.script"))
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        script.steps.len(),
        case.expect.len(),
        "{name}: one expectation per step"
    );
    let dir = work_dir(&name);
    std::fs::create_dir_all(&dir).unwrap();
    let mut operator = Operator::new(scene(&case.scene), None).unwrap_or_else(|e| panic!("{e}"));
    operator.set_gateway(case.gateway.clone());
    operator.set_fast_playback(true);
    let tools_at_start = operator
        .scene()
        .robots
        .iter()
        .filter_map(|r| Some((r.id.clone(), operator.tool_pose(&r.id)?)))
        .collect();
    let mut h = Harness {
        operator,
        tools_at_start,
        waypoints_after: Vec::new(),
        sent_camera: None,
        name: name.clone(),
    };
    for (i, (step, expect)) in script.steps.into_iter().zip(&case.expect).enumerate() {
        let at = format!("step {} {step:?}", i + 1);
        if let OperatorStep::AcceptResponse { camera, .. } = &step {
            h.sent_camera = camera.as_deref().cloned();
        }
        let result = h.operator.apply(localise(step, &dir));
        let detail = match expect {
            StepExpect::Ok(s) if s == "ok" => &Detail::default(),
            StepExpect::Ok(s) => panic!("{name}: {at}: expectation `{s}` (write \"ok\")"),
            StepExpect::Detailed(d) => d,
        };
        match (&result, &detail.refused) {
            (Ok(outcome), None) => {
                if let Some(kind) = &detail.outcome {
                    assert_eq!(outcome.kind(), kind, "{name}: {at}: {outcome:?}");
                }
            }
            (Err(e), Some(kind)) => {
                assert_eq!(e.kind(), kind, "{name}: {at}: {}", e.chain());
                if let Some(reason) = &detail.reason {
                    assert_eq!(
                        reason_tag(e).as_deref(),
                        Some(reason.as_str()),
                        "{name}: {at}: {e:?}"
                    );
                }
            }
            (Ok(outcome), Some(kind)) => {
                panic!("{name}: {at}: expected a `{kind}` refusal, got {outcome:?}")
            }
            (Err(e), None) => panic!("{name}: {at}: refused: {} ({})", e.chain(), e.kind()),
        }
        if matches!(result, Ok(StepOutcome::Executed(_))) {
            assert!(!h.operator.executing(), "{name}: {at}");
        }
        let view = h.operator.view();
        h.waypoints_after
            .push(view.waypoints.iter().map(|w| w.world).collect());
        for fact in &detail.facts {
            h.check(fact, &view, &at);
        }
    }
    let view = h.operator.view();
    for fact in &case.facts {
        h.check(fact, &view, "at the end");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_workflow_case_runs_as_expected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/workflows");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 8, "workflow cases: {cases:?}");
    for case in &cases {
        run_case(case);
        eprintln!("workflow case {} ok", case.display());
    }
}
