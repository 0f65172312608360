//! What a frame shows on top of the scene: waypoints, paths, ghosts, reach volumes,
//! grounding hits, image boxes and the placement ghost. Plain data, world frame.

use nalgebra::{Isometry3, Point3};
use orcestra_plan::{JointTrajectory, RobotModel, ToolModel};

use crate::draw::{LinearRgba, OverlayBox, srgb};

/// The overlay colours (sRGB), shared by the renderer's users and the picture tests.
pub mod palette {
    /// A taught waypoint.
    pub const WAYPOINT: [f32; 3] = [1.0, 0.15, 0.75];
    /// The selected waypoint.
    pub const WAYPOINT_SELECTED: [f32; 3] = [1.0, 0.9, 0.1];
    /// A refused waypoint and its cross.
    pub const REJECTED: [f32; 3] = [0.95, 0.05, 0.05];
    /// The spline through the waypoints.
    pub const SPLINE: [f32; 3] = [0.0, 0.75, 0.95];
    /// The previewed TCP or hand trail.
    pub const TCP_TRAIL: [f32; 3] = [1.0, 0.55, 0.0];
    /// A mobile base route.
    pub const ROUTE: [f32; 3] = [0.15, 0.8, 0.25];
    /// Grounding hit markers.
    pub const GROUNDING: [f32; 3] = [0.1, 0.95, 0.9];
    /// Ghost poses along a previewed trajectory.
    pub const GHOST: [f32; 3] = [0.45, 0.7, 1.0];
    /// The reach volume.
    pub const REACH: [f32; 3] = [0.3, 0.55, 1.0];
    /// A placement ghost that can be placed.
    pub const PLACEMENT_OK: [f32; 3] = [0.3, 1.0, 0.45];
    /// A placement ghost that cannot.
    pub const PLACEMENT_BAD: [f32; 3] = [1.0, 0.3, 0.3];
}

/// State of a waypoint marker.
#[derive(Debug, Clone, PartialEq)]
pub enum WaypointState {
    /// Accepted (reachable).
    Normal,
    /// Selected for editing.
    Selected,
    /// Refused, with the reason (shown as a label; a red cross in 3-D).
    Rejected {
        /// Why.
        reason: String,
    },
}

/// A waypoint marker.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointMarker {
    /// Position, world, m.
    pub world: Point3<f64>,
    /// Accepted, selected or refused.
    pub state: WaypointState,
    /// Label text (normally its number).
    pub label: Option<String>,
}

impl WaypointMarker {
    /// An accepted waypoint numbered `index + 1`.
    pub fn numbered(world: Point3<f64>, index: usize) -> Self {
        WaypointMarker {
            world,
            state: WaypointState::Normal,
            label: Some(format!("{}", index + 1)),
        }
    }

    /// A refused waypoint with its reason.
    pub fn rejected(world: Point3<f64>, reason: impl Into<String>) -> Self {
        WaypointMarker {
            world,
            state: WaypointState::Rejected {
                reason: reason.into(),
            },
            label: None,
        }
    }
}

/// What a polyline shows (decides its colour and width).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathKind {
    /// The spline through taught waypoints.
    Spline,
    /// The previewed TCP / hand trail.
    TcpTrail,
    /// A mobile base route on the floor.
    Route,
    /// Anything else, with its own linear colour and tube radius.
    Custom {
        /// Colour.
        color: LinearRgba,
        /// Tube radius, m.
        radius: f64,
    },
}

impl PathKind {
    /// Linear colour and tube radius.
    pub fn style(self) -> (LinearRgba, f64) {
        match self {
            PathKind::Spline => (srgb(palette::SPLINE, 1.0), 0.006),
            PathKind::TcpTrail => (srgb(palette::TCP_TRAIL, 1.0), 0.004),
            PathKind::Route => (srgb(palette::ROUTE, 1.0), 0.02),
            PathKind::Custom { color, radius } => (color, radius),
        }
    }
}

/// A polyline drawn as tubes.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// Points, world, m.
    pub points: Vec<Point3<f64>>,
    /// What it shows.
    pub kind: PathKind,
}

impl Polyline {
    /// A route of floor points `[x, y]` lifted just above the floor at `floor_height`.
    pub fn route(world_points: &[[f64; 2]], floor_height: f64) -> Self {
        Polyline {
            points: world_points
                .iter()
                .map(|p| Point3::new(p[0], p[1], floor_height + 0.02))
                .collect(),
            kind: PathKind::Route,
        }
    }

    /// A polyline through `[x, y, z]` points.
    pub fn from_points(points: &[[f64; 3]], kind: PathKind) -> Self {
        Polyline {
            points: points.iter().map(|p| Point3::from(*p)).collect(),
            kind,
        }
    }
}

/// A translucent copy of a robot in some pose (ghost along a trajectory).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotGhost {
    /// Which robot model.
    pub model: RobotModel,
    /// Base pose, world.
    pub world_from_base: Isometry3<f64>,
    /// Joint vector (model order; empty: the model's default).
    pub joint_positions: Vec<f64>,
    /// Tint, linear RGBA; alpha sets the translucency.
    pub color: LinearRgba,
    /// The catalogue tool on its flange, drawn in the ghost's style (`None`: no tool).
    pub tool: Option<ToolModel>,
    /// The tool's joint vector (`LoadedTool` order; empty: the tool open).
    pub tool_joints: Vec<f64>,
}

impl RobotGhost {
    /// The same ghost carrying `tool` (open).
    pub fn with_tool(mut self, tool: Option<ToolModel>) -> Self {
        self.tool = tool;
        self
    }
}

/// `count` ghosts spread evenly in time along a trajectory (first and last included).
pub fn ghosts_along(
    model: &RobotModel,
    world_from_base: &Isometry3<f64>,
    trajectory: &JointTrajectory,
    count: usize,
) -> Vec<RobotGhost> {
    let duration = trajectory.duration();
    let count = count.max(1);
    (0..count)
        .filter_map(|i| {
            let t = if count == 1 {
                duration
            } else {
                duration * i as f64 / (count - 1) as f64
            };
            trajectory.positions_at(t).map(|q| RobotGhost {
                model: model.clone(),
                world_from_base: *world_from_base,
                joint_positions: q,
                color: srgb(palette::GHOST, 0.28),
                tool: None,
                tool_joints: Vec::new(),
            })
        })
        .collect()
}

/// Ghost poses of a mobile base along its predicted path `[x, y, yaw]` on the floor.
pub fn base_ghosts_along(
    model: &RobotModel,
    predicted_path: &[[f64; 3]],
    base_height: f64,
    count: usize,
) -> Vec<RobotGhost> {
    let n = predicted_path.len();
    if n == 0 {
        return Vec::new();
    }
    let count = count.clamp(1, n);
    (0..count)
        .map(|i| {
            let k = if count == 1 {
                n - 1
            } else {
                i * (n - 1) / (count - 1)
            };
            let [x, y, yaw] = predicted_path[k];
            RobotGhost {
                model: model.clone(),
                world_from_base: Isometry3::from_parts(
                    nalgebra::Translation3::new(x, y, base_height),
                    crate::builder::yaw(yaw),
                ),
                joint_positions: Vec::new(),
                color: srgb(palette::GHOST, 0.28),
                tool: None,
                tool_joints: Vec::new(),
            }
        })
        .collect()
}

/// An arm's reach volume, translucent.
#[derive(Debug, Clone, PartialEq)]
pub enum ReachVolume {
    /// Sampled reachable points, each drawn as a small sphere.
    Points {
        /// Points, world, m.
        points: Vec<Point3<f64>>,
        /// Sphere radius, m.
        radius: f64,
    },
    /// A spherical shell around the shoulder.
    Shell {
        /// Centre, world, m.
        centre: Point3<f64>,
        /// Radius, m.
        radius: f64,
    },
}

/// A grounding hit: where a VLM reference landed in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundingMarker {
    /// Hit point, world, m.
    pub world: Point3<f64>,
    /// What was grounded (object label, phrase).
    pub label: Option<String>,
}

/// The translucent robot that follows the mouse before it is placed.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementGhost {
    /// Which robot.
    pub model: RobotModel,
    /// Proposed base pose, world.
    pub world_from_base: Isometry3<f64>,
    /// Whether it can be placed there.
    pub valid: bool,
    /// A note (support surface id, why not).
    pub note: Option<String>,
}

/// Everything drawn over the scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overlays {
    /// Waypoint markers.
    pub waypoints: Vec<WaypointMarker>,
    /// Splines, trails, routes.
    pub polylines: Vec<Polyline>,
    /// Ghost poses.
    pub ghosts: Vec<RobotGhost>,
    /// Reach volumes.
    pub reach_volumes: Vec<ReachVolume>,
    /// Grounding hits.
    pub grounding_markers: Vec<GroundingMarker>,
    /// Image-space boxes.
    pub image_boxes: Vec<OverlayBox>,
    /// The placement ghost.
    pub placement: Option<PlacementGhost>,
    /// The catalogue tool the placement ghost carries (the moved robot's), drawn open in
    /// the ghost's style.
    pub placement_tool: Option<ToolModel>,
}

impl Overlays {
    /// Whether nothing is to be drawn.
    pub fn is_empty(&self) -> bool {
        *self == Overlays::default()
    }
}
