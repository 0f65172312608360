//! What the window draws: the desktop state and a pipeline preview → render overlays.

use std::collections::HashMap;

use nalgebra::Point3;
use orcestra_pipeline::{Preview, Validation};
use orcestra_plan::{MetricPlan, RejectionReason, Scene, ValidationReport};
use orcestra_render::overlays::{base_ghosts_along, ghosts_along};
use orcestra_render::{
    Overlays, PathKind, PlacementGhost, Polyline, ReachVolume, RobotState, WaypointMarker,
    WaypointState,
};

use crate::state::{AppState, PlanStage};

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
                );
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

impl AppState {
    /// Everything drawn over the scene this frame.
    pub fn overlays(&mut self) -> Overlays {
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
                        reason: reason.clone(),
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
            && !matches!(self.stage, PlanStage::Executing | PlanStage::Rejected(_))
        {
            o.polylines.push(Polyline {
                points: accepted,
                kind: PathKind::Spline,
            });
        }
        o.grounding_markers = self.groundings.clone();
        o.image_boxes = self.image_boxes.clone();
        let ids: Vec<String> = self.reach_shown.iter().cloned().collect();
        for id in ids {
            if let Some((centre, radius)) = self.reach_shell(&id) {
                o.reach_volumes.push(ReachVolume::Shell { centre, radius });
            }
        }
        if let Some(p) = &self.placement {
            o.placement = Some(PlacementGhost {
                model: p.model.clone(),
                world_from_base: p.pose(),
                valid: p.problem.is_none(),
                note: Some(
                    p.problem
                        .clone()
                        .unwrap_or_else(|| p.surface.clone().unwrap_or_else(|| "floor".into())),
                ),
            });
        }
        o
    }

    /// Robot poses this frame: the animation while executing, else the scene's.
    pub fn robot_states(&self) -> HashMap<String, RobotState> {
        let mut states = self.animation.clone();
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
