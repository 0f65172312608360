//! The headset's controller mapping, as plain data and functions: what the right controller's
//! ray, trigger, squeeze, thumbstick and the A/B/X/Y/menu buttons do, turned into the same
//! [`OperatorStep`]s the desktop's mouse and panels produce. Tested without a runtime.
//!
//! | control | does |
//! |---|---|
//! | right aim ray | points: panels (egui pointer), the placement ghost follows its hit on a table or the floor, the teach marker rides on it |
//! | right trigger | select: click a panel; place the ghost; teach a waypoint at the marker |
//! | right squeeze | grab: on a robot's base, start moving it (release places it) |
//! | right thumbstick | up/down pushes/pulls the teach marker along the ray; left/right turns the ghost |
//! | A | preview the taught waypoints; confirm a previewed plan |
//! | B | cancel the plan or the placement |
//! | X | teach tool on/off |
//! | Y | mode: VR ↔ MR |
//! | menu | show/hide the panels |

use nalgebra::{Point3, Unit, Vector3};
use orcestra_operator::{OperatorStep, OperatorView, PlanStatus, picking};

use crate::input::{ControllerInput, HandInput};

/// What a trigger pull in the 3-D view does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum XrTool {
    /// Point and click panels only.
    #[default]
    Navigate,
    /// The placement ghost follows the ray; the trigger places.
    Place,
    /// The trigger teaches a waypoint at the marker.
    Teach,
}

/// Teach marker distance along the ray, m: start, limits, speed at full thumbstick (m/s).
pub const TEACH_DEPTH_M: (f64, f64, f64) = (0.6, 0.1, 4.0);
/// Thumbstick speed of the marker, m/s.
pub const TEACH_DEPTH_SPEED: f64 = 0.6;
/// Thumbstick yaw speed of the ghost, rad/s.
pub const YAW_SPEED: f64 = 1.5;
/// Trigger / squeeze press and release thresholds (hysteresis).
pub const PRESS: (f32, f32) = (0.7, 0.3);
/// Thumbstick dead zone.
pub const DEAD_ZONE: f32 = 0.15;

/// Something the front end does because of the controllers.
#[derive(Debug, Clone, PartialEq)]
pub enum Intent {
    /// Perform this operator step.
    Step(OperatorStep),
    /// Toggle VR ↔ MR.
    ToggleMode,
    /// Show / hide the panels.
    TogglePanels,
}

/// A world ray (origin, unit direction), z up.
pub type Ray = (Point3<f64>, Unit<Vector3<f64>>);

/// The interaction state between frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// The current tool.
    pub tool: XrTool,
    /// Teach marker distance along the ray, m.
    pub teach_depth: f64,
    trigger_down: bool,
    squeeze_down: bool,
    prev: ControllerInput,
    moving: Option<String>,
}

impl Default for Interaction {
    fn default() -> Self {
        Interaction {
            tool: XrTool::Navigate,
            teach_depth: TEACH_DEPTH_M.0,
            trigger_down: false,
            squeeze_down: false,
            prev: ControllerInput::default(),
            moving: None,
        }
    }
}

/// Edges of one frame's input.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Edges {
    /// The right trigger crossed the press threshold this frame.
    pub trigger_pressed: bool,
    /// … and the release threshold.
    pub trigger_released: bool,
    /// The right trigger is held.
    pub trigger_held: bool,
}

fn pressed(now: bool, before: bool) -> bool {
    now && !before
}

impl Interaction {
    /// The teach marker on `ray` (an arm's waypoint), world.
    pub fn teach_marker(&self, ray: &Ray) -> Point3<f64> {
        picking::point_at_depth(&ray.0, &ray.1, self.teach_depth)
    }

    /// The trigger's edges this frame (with hysteresis), updating the state.
    pub fn trigger_edges(&mut self, right: &HandInput) -> Edges {
        let was = self.trigger_down;
        if right.trigger >= PRESS.0 {
            self.trigger_down = true;
        } else if right.trigger <= PRESS.1 {
            self.trigger_down = false;
        }
        Edges {
            trigger_pressed: self.trigger_down && !was,
            trigger_released: !self.trigger_down && was,
            trigger_held: self.trigger_down,
        }
    }

    /// One frame: `ray` is the right aim ray in the world (`None`: not tracked);
    /// `on_panel` says whether it hits a panel first (then the trigger belongs to the panel
    /// and `edges` were already used for it); `dt` is the frame time, s.
    pub fn update(
        &mut self,
        input: &ControllerInput,
        edges: Edges,
        ray: Option<&Ray>,
        on_panel: bool,
        view: &OperatorView,
        dt: f64,
    ) -> Vec<Intent> {
        let mut out = Vec::new();
        let right = &input.right;
        let (left_prev, right_prev) = (self.prev.left, self.prev.right);
        self.follow_operator(view);
        // Thumbstick: marker depth and ghost yaw.
        let [sx, sy] = right
            .thumbstick
            .map(|v| if v.abs() < DEAD_ZONE { 0.0 } else { v as f64 });
        if sy != 0.0 {
            self.teach_depth = (self.teach_depth + sy * TEACH_DEPTH_SPEED * dt)
                .clamp(TEACH_DEPTH_M.1, TEACH_DEPTH_M.2);
        }
        if let (Some(ray), false) = (ray, on_panel) {
            if let Some(ghost) = view.placement.as_ref() {
                let yaw = ghost.yaw - sx * YAW_SPEED * dt;
                if let Some(hit) = picking::support_hit(&view.scene, &ray.0, &ray.1) {
                    let (x, y) = (hit.point.x, hit.point.y);
                    let moved = (x - ghost.position[0]).abs() > 1e-4
                        || (y - ghost.position[1]).abs() > 1e-4;
                    if moved || (yaw - ghost.yaw).abs() > 1e-6 {
                        out.push(Intent::Step(OperatorStep::AimPlacement { x, y, yaw }));
                    }
                }
            }
            if edges.trigger_pressed {
                match self.tool {
                    XrTool::Place if view.placement.is_some() => {
                        out.push(Intent::Step(OperatorStep::ConfirmPlacement));
                    }
                    XrTool::Teach => {
                        if let Some(p) = self.teach_point(ray, view) {
                            out.push(Intent::Step(OperatorStep::AddWaypoint([p.x, p.y, p.z])));
                        }
                    }
                    _ => {}
                }
            }
            // Squeeze: grab a robot by its base, release places it.
            let squeezing = if right.squeeze >= PRESS.0 {
                true
            } else if right.squeeze <= PRESS.1 {
                false
            } else {
                self.squeeze_down
            };
            if squeezing && !self.squeeze_down && view.placement.is_none() {
                if let Some(id) = robot_under_ray(view, ray) {
                    self.moving = Some(id.clone());
                    out.push(Intent::Step(OperatorStep::StartMove(id)));
                }
            } else if !squeezing && self.squeeze_down && self.moving.take().is_some() {
                out.push(Intent::Step(OperatorStep::ConfirmPlacement));
            }
            self.squeeze_down = squeezing;
        }
        if pressed(right.primary, right_prev.primary) {
            match &view.plan {
                PlanStatus::Validated { .. } => out.push(Intent::Step(OperatorStep::Confirm)),
                PlanStatus::None | PlanStatus::Rejected { .. } if !view.waypoints.is_empty() => {
                    out.push(Intent::Step(OperatorStep::Preview));
                }
                _ => {}
            }
        }
        if pressed(right.secondary, right_prev.secondary) {
            if view.placement.is_some() {
                out.push(Intent::Step(OperatorStep::CancelPlacement));
            } else if !matches!(view.plan, PlanStatus::None) {
                out.push(Intent::Step(OperatorStep::Cancel));
            }
        }
        if pressed(input.left.primary, left_prev.primary) {
            self.tool = if self.tool == XrTool::Teach {
                XrTool::Navigate
            } else {
                XrTool::Teach
            };
        }
        if pressed(input.left.secondary, left_prev.secondary) {
            out.push(Intent::ToggleMode);
        }
        if pressed(input.left.menu, left_prev.menu) || pressed(right.menu, right_prev.menu) {
            out.push(Intent::TogglePanels);
        }
        self.prev = *input;
        out
    }

    /// The tool follows the operator: a placement ghost means the place tool; when it is
    /// gone the tool returns to navigate.
    fn follow_operator(&mut self, view: &OperatorView) {
        match (view.placement.is_some(), self.tool) {
            (true, XrTool::Navigate | XrTool::Teach) => self.tool = XrTool::Place,
            (false, XrTool::Place) => self.tool = XrTool::Navigate,
            _ => {}
        }
    }

    /// Where a trigger pull teaches: the marker for an arm or humanoid, the floor hit for a
    /// mobile base.
    fn teach_point(&self, ray: &Ray, view: &OperatorView) -> Option<Point3<f64>> {
        let base = view
            .selected
            .as_ref()
            .is_some_and(|s| s.robot.model.embodiment() == orcestra_plan::Embodiment::MobileBase);
        if base {
            picking::support_hit(&view.scene, &ray.0, &ray.1).map(|h| h.point)
        } else {
            Some(self.teach_marker(ray))
        }
    }
}

/// The robot whose base footprint the ray's support hit falls in (within 0.3 m of its base).
fn robot_under_ray(view: &OperatorView, ray: &Ray) -> Option<String> {
    let hit = picking::support_hit(&view.scene, &ray.0, &ray.1)?;
    view.scene
        .robots
        .iter()
        .map(|r| {
            let base = r.world_from_base.translation.vector;
            let d = ((base.x - hit.point.x).powi(2) + (base.y - hit.point.y).powi(2)).sqrt();
            (d, r)
        })
        .filter(|(d, _)| *d < 0.3)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, r)| r.id.clone())
}
