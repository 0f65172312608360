//! [`SceneDrawer`]: a scene, the robots' current poses and the overlays → a [`DrawList`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use orcestra_plan::{LabelledObject, ObjectShape, Scene, SupportSurface};

use crate::RenderError;
use crate::builder::{DrawListBuilder, MARKER_SHADING, yaw};
use crate::draw::{DrawList, LabelKind, LinearRgba, srgb};
use crate::mesh_load::MeshLibrary;
use crate::overlays::{Overlays, ReachVolume, WaypointState, palette};
use crate::robot_draw::RobotDrawing;
use crate::robots::ModelCache;

/// Floor colour, sRGB.
pub const FLOOR_SRGB: [f32; 3] = [0.60, 0.58, 0.52];
/// Floor grid line colour, sRGB.
pub const GRID_SRGB: [f32; 3] = [0.40, 0.39, 0.36];
/// Table top colour, sRGB.
pub const TABLE_SRGB: [f32; 3] = [0.70, 0.58, 0.42];
/// Table leg colour, sRGB.
pub const TABLE_LEG_SRGB: [f32; 3] = [0.30, 0.30, 0.32];
/// Colour of URDF visuals that name none, sRGB.
pub const DEFAULT_VISUAL_SRGB: [f32; 3] = [0.7, 0.7, 0.7];

/// A robot's pose for one frame: overrides what the scene says.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotState {
    /// Base pose, world.
    pub world_from_base: Isometry3<f64>,
    /// Joint vector in model order (empty: the model's default pose).
    pub joint_positions: Vec<f64>,
    /// The tool's joint vector in `LoadedTool` order (jaw openings; empty: the tool open).
    pub tool_joints: Vec<f64>,
}

/// How a robot is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobotStyle {
    /// Its own colours, opaque.
    Solid,
    /// Its colours mixed half-way with a tint whose alpha sets the translucency.
    Ghost(LinearRgba),
}

/// Options of the scene drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawOptions {
    /// Floor grid spacing, m (0: no grid).
    pub grid_spacing: f64,
    /// Labels for objects and robots.
    pub labels: bool,
    /// The floor slab and its grid (off in MR passthrough: the real floor shows).
    pub floor: bool,
}

impl Default for DrawOptions {
    fn default() -> Self {
        DrawOptions {
            grid_spacing: 0.5,
            labels: true,
            floor: true,
        }
    }
}

/// Turns scenes into draw lists; keeps robot descriptions and mesh files loaded between
/// frames.
#[derive(Debug, Default)]
pub struct SceneDrawer {
    pub(crate) models: ModelCache,
    pub(crate) meshes: MeshLibrary,
    base_dir: Option<PathBuf>,
    /// Drawing options.
    pub options: DrawOptions,
}

impl SceneDrawer {
    /// A drawer resolving relative paths (custom URDFs, object meshes) against `base_dir`,
    /// normally the scene file's folder.
    pub fn new(base_dir: Option<PathBuf>) -> Self {
        SceneDrawer {
            models: ModelCache::new(base_dir.clone()),
            meshes: MeshLibrary::new(),
            base_dir,
            options: DrawOptions::default(),
        }
    }

    /// A drawer with an explicit `package://` search path for custom URDFs.
    pub fn with_packages(
        base_dir: Option<PathBuf>,
        packages: orcestra_robot_model::PackagePath,
    ) -> Self {
        SceneDrawer {
            models: ModelCache::with_packages(base_dir.clone(), packages),
            meshes: MeshLibrary::new(),
            base_dir,
            options: DrawOptions::default(),
        }
    }

    /// The robot model cache.
    pub fn models(&mut self) -> &mut ModelCache {
        &mut self.models
    }

    /// The whole frame: floor, surfaces, objects, every placed robot (posed by `states`
    /// where given, else by the scene), then the overlays.
    pub fn draw_list(
        &mut self,
        scene: &Scene,
        states: &HashMap<String, RobotState>,
        overlays: &Overlays,
    ) -> Result<DrawList, RenderError> {
        let mut b = DrawListBuilder::new();
        self.add_statics(&mut b, scene);
        for robot in &scene.robots {
            let (pose, joints, tool_joints) = match states.get(&robot.id) {
                Some(s) => (
                    s.world_from_base,
                    s.joint_positions.as_slice(),
                    s.tool_joints.as_slice(),
                ),
                None => (
                    robot.world_from_base,
                    robot.joint_positions.as_slice(),
                    &[][..],
                ),
            };
            self.draw_robot(
                &mut b,
                &RobotDrawing {
                    id: &robot.id,
                    model: &robot.model,
                    world_from_base: pose,
                    joints,
                    tool: robot.tool,
                    tool_joints,
                    style: RobotStyle::Solid,
                },
            )?;
            if self.options.labels {
                let p = pose.translation.vector;
                b.label(
                    Point3::new(p.x, p.y, p.z + 0.05),
                    robot.id.clone(),
                    LabelKind::Robot,
                    srgb([0.1, 0.1, 0.1], 1.0),
                );
            }
        }
        self.add_overlays(&mut b, scene, overlays)?;
        Ok(b.build())
    }

    /// Floor with its grid, support surfaces (tables) and labelled objects.
    pub fn add_statics(&mut self, b: &mut DrawListBuilder, scene: &Scene) {
        let floor = &scene.floor;
        if !self.options.floor {
            self.add_surfaces(b, scene);
            return;
        }
        let [hx, hy] = floor.half_extents.map(|v| v.abs());
        b.cuboid(
            &Isometry3::translation(0.0, 0.0, floor.height - 0.01),
            [hx, hy, 0.01],
            srgb(FLOOR_SRGB, 1.0),
        );
        let spacing = self.options.grid_spacing;
        if spacing > 0.0 && spacing.is_finite() {
            let grid = srgb(GRID_SRGB, 1.0);
            let z = floor.height + 0.0012;
            // At most this many lines each side of the centre: a huge floor widens the
            // spacing instead of asking for millions of lines.
            const MAX_LINES_PER_SIDE: f64 = 200.0;
            let spacing = spacing.max(hx.max(hy) / MAX_LINES_PER_SIDE);
            let lines = |half: f64| (half / spacing).floor().min(MAX_LINES_PER_SIDE) as i64;
            for i in -lines(hx)..=lines(hx) {
                let x = i as f64 * spacing;
                let w = if i % 2 == 0 { 0.008 } else { 0.004 };
                b.primitive(
                    crate::mesh::Primitive::Cube,
                    &Isometry3::translation(x, 0.0, z),
                    Vector3::new(w, hy, 0.001),
                    grid,
                    1.0,
                );
            }
            for j in -lines(hy)..=lines(hy) {
                let y = j as f64 * spacing;
                let w = if j % 2 == 0 { 0.008 } else { 0.004 };
                b.primitive(
                    crate::mesh::Primitive::Cube,
                    &Isometry3::translation(0.0, y, z),
                    Vector3::new(hx, w, 0.001),
                    grid,
                    1.0,
                );
            }
        }
        self.add_surfaces(b, scene);
    }

    /// Tables and objects.
    fn add_surfaces(&mut self, b: &mut DrawListBuilder, scene: &Scene) {
        for s in &scene.surfaces {
            add_table(b, s, scene.floor.height);
        }
        for o in &scene.objects {
            self.add_object(b, o);
        }
    }

    fn add_object(&mut self, b: &mut DrawListBuilder, o: &LabelledObject) {
        let color = srgb(o.colour.rgb, 1.0);
        let pose = &o.world_from_object;
        match &o.shape {
            ObjectShape::Box { half_extents } => {
                b.cuboid(pose, *half_extents, color);
            }
            ObjectShape::Sphere { radius } => {
                b.primitive(
                    crate::mesh::Primitive::Sphere,
                    pose,
                    Vector3::repeat(*radius),
                    color,
                    1.0,
                );
            }
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => {
                b.cylinder(pose, *radius, *half_height, color);
            }
            ObjectShape::Mesh { path, half_extents } => {
                let full = self.resolve(path);
                match self.meshes.get(&full) {
                    Ok(mesh) => {
                        for part in &mesh.parts {
                            b.mesh(part.mesh.clone(), pose, Vector3::repeat(1.0), color);
                        }
                    }
                    Err(e) => {
                        b.warn(format!(
                            "object `{}`: {e}; drawn as its bounding box",
                            o.label
                        ));
                        b.cuboid(pose, *half_extents, color);
                    }
                }
            }
        }
        if self.options.labels {
            let top = pose * Point3::new(0.0, 0.0, o.shape.half_height() + 0.04);
            b.label(
                top,
                o.label.clone(),
                LabelKind::Object,
                srgb([0.05, 0.05, 0.05], 1.0),
            );
        }
    }

    fn resolve(&self, path: &str) -> PathBuf {
        match &self.base_dir {
            Some(dir) if Path::new(path).is_relative() => dir.join(path),
            _ => PathBuf::from(path),
        }
    }

    /// Waypoints, paths, ghosts, reach volumes, grounding hits, image boxes, placement ghost.
    pub fn add_overlays(
        &mut self,
        b: &mut DrawListBuilder,
        scene: &Scene,
        overlays: &Overlays,
    ) -> Result<(), RenderError> {
        for p in &overlays.polylines {
            let (color, radius) = p.kind.style();
            b.polyline(&p.points, radius, color, MARKER_SHADING);
        }
        for w in &overlays.waypoints {
            match &w.state {
                WaypointState::Rejected { reason } => {
                    let red = srgb(palette::REJECTED, 1.0);
                    b.sphere(&w.world, 0.018, red, MARKER_SHADING);
                    b.cross(&w.world, 0.11, 0.006, red);
                    b.label(
                        w.world + Vector3::new(0.0, 0.0, 0.07),
                        reason.clone(),
                        LabelKind::Rejection,
                        red,
                    );
                }
                state => {
                    let rgb = if *state == WaypointState::Selected {
                        palette::WAYPOINT_SELECTED
                    } else {
                        palette::WAYPOINT
                    };
                    b.sphere(&w.world, 0.022, srgb(rgb, 1.0), MARKER_SHADING);
                    if let Some(text) = &w.label {
                        b.label(
                            w.world + Vector3::new(0.0, 0.0, 0.04),
                            text.clone(),
                            LabelKind::Waypoint,
                            srgb(rgb, 1.0),
                        );
                    }
                }
            }
        }
        for g in &overlays.grounding_markers {
            let c = srgb(palette::GROUNDING, 1.0);
            b.sphere(&g.world, 0.012, c, MARKER_SHADING);
            b.cone(
                &(g.world + Vector3::new(0.0, 0.0, 0.09)),
                &(g.world + Vector3::new(0.0, 0.0, 0.015)),
                0.02,
                c,
                MARKER_SHADING,
            );
            if let Some(text) = &g.label {
                b.label(
                    g.world + Vector3::new(0.0, 0.0, 0.11),
                    text.clone(),
                    LabelKind::Grounding,
                    c,
                );
            }
        }
        for g in &overlays.ghosts {
            self.draw_robot(
                b,
                &RobotDrawing {
                    id: "ghost",
                    model: &g.model,
                    world_from_base: g.world_from_base,
                    joints: &g.joint_positions,
                    tool: g.tool,
                    tool_joints: &g.tool_joints,
                    style: RobotStyle::Ghost(g.color),
                },
            )?;
        }
        for r in &overlays.reach_volumes {
            match r {
                ReachVolume::Points { points, radius } => {
                    let c = srgb(palette::REACH, 0.22);
                    for p in points {
                        b.primitive(
                            crate::mesh::Primitive::CoarseSphere,
                            &Isometry3::translation(p.x, p.y, p.z),
                            Vector3::repeat(*radius),
                            c,
                            0.6,
                        );
                    }
                }
                ReachVolume::Shell { centre, radius } => {
                    b.sphere(centre, *radius, srgb(palette::REACH, 0.14), 0.6);
                }
            }
        }
        for ob in &overlays.image_boxes {
            b.overlay_box(ob.clone());
        }
        if let Some(p) = &overlays.placement {
            let rgb = if p.valid {
                palette::PLACEMENT_OK
            } else {
                palette::PLACEMENT_BAD
            };
            self.draw_robot(
                b,
                &RobotDrawing {
                    id: "placement",
                    model: &p.model,
                    world_from_base: p.world_from_base,
                    joints: &[],
                    tool: overlays.placement_tool,
                    tool_joints: &[],
                    style: RobotStyle::Ghost(srgb(rgb, 0.4)),
                },
            )?;
            let base = Point3::from(p.world_from_base.translation.vector);
            let (support, _) = scene.support_at(base.x, base.y);
            b.disc(
                &Point3::new(base.x, base.y, support),
                0.25,
                0.004,
                srgb(rgb, 0.5),
            );
            if let Some(note) = &p.note {
                b.label(
                    base + Vector3::new(0.0, 0.0, 0.1),
                    note.clone(),
                    LabelKind::Placement,
                    srgb(rgb, 1.0),
                );
            }
        }
        Ok(())
    }
}

fn add_table(b: &mut DrawListBuilder, s: &SupportSurface, floor: f64) {
    let rot = yaw(s.yaw);
    let t = s.thickness.max(0.005);
    let top = Isometry3::from_parts(
        Translation3::new(s.centre[0], s.centre[1], s.height - 0.5 * t),
        rot,
    );
    let [hx, hy] = s.half_extents.map(|v| v.abs());
    b.cuboid(&top, [hx, hy, 0.5 * t], srgb(TABLE_SRGB, 1.0));
    let leg_h = s.height - t - floor;
    if leg_h > 0.01 {
        let leg = 0.025f64.min(0.2 * hx).min(0.2 * hy);
        let inset = 2.0 * leg;
        for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let local = Vector3::new(sx * (hx - inset), sy * (hy - inset), 0.0);
            let c = rot * local;
            let pose =
                Isometry3::translation(s.centre[0] + c.x, s.centre[1] + c.y, floor + 0.5 * leg_h);
            b.cuboid(
                &Isometry3::from_parts(pose.translation, rot),
                [leg, leg, 0.5 * leg_h],
                srgb(TABLE_LEG_SRGB, 1.0),
            );
        }
    }
}
