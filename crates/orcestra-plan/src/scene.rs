//! Scene snapshots: what stands where — placed robots, labelled objects, tables, floor,
//! and the camera the operator sees through.

use nalgebra::{Isometry3, Point3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::RobotModel;

/// A scene snapshot: everything grounding, validation and the twin need to know.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Format version, [`Scene::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scene name.
    pub name: String,
    /// Robots placed in the scene.
    #[serde(default)]
    pub robots: Vec<PlacedRobot>,
    /// Labelled objects the operator and the VLM can refer to.
    #[serde(default)]
    pub objects: Vec<LabelledObject>,
    /// Horizontal support surfaces (tables, benches) robots and objects stand on.
    #[serde(default)]
    pub surfaces: Vec<SupportSurface>,
    /// The floor.
    pub floor: Floor,
    /// The operator's camera (headset or desktop view), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<Camera>,
}

impl Scene {
    /// Makes the scene's relative file paths — custom robot URDFs, mesh objects — absolute
    /// against `dir`, the folder of the scene file, so that the pipeline, the twin and the
    /// renderer find the same files wherever the program runs. URLs (`package://…`) and
    /// absolute paths stay as they are.
    pub fn resolve_paths_against(&mut self, dir: &std::path::Path) {
        let resolve = |path: &mut String| {
            if path.contains("://") || std::path::Path::new(path.as_str()).is_absolute() {
                return;
            }
            *path = dir.join(path.as_str()).to_string_lossy().into_owned();
        };
        for robot in &mut self.robots {
            if let RobotModel::Custom { urdf, .. } = &mut robot.model {
                resolve(urdf);
            }
        }
        for object in &mut self.objects {
            if let ObjectShape::Mesh { path, .. } = &mut object.shape {
                resolve(path);
            }
        }
    }

    /// Current format version.
    pub const SCHEMA_VERSION: u32 = 1;

    /// An empty scene with a floor of the given half extents, m.
    pub fn empty(name: impl Into<String>, floor_half_extents: [f64; 2]) -> Self {
        Scene {
            schema_version: Self::SCHEMA_VERSION,
            name: name.into(),
            robots: Vec::new(),
            objects: Vec::new(),
            surfaces: Vec::new(),
            floor: Floor {
                height: 0.0,
                half_extents: floor_half_extents,
            },
            camera: None,
        }
    }

    /// The placed robot with this id.
    pub fn robot(&self, id: &str) -> Option<&PlacedRobot> {
        self.robots.iter().find(|r| r.id == id)
    }

    /// Mutable access to the placed robot with this id.
    pub fn robot_mut(&mut self, id: &str) -> Option<&mut PlacedRobot> {
        self.robots.iter_mut().find(|r| r.id == id)
    }

    /// Height a robot or object placed at world `(x, y)` stands on: the highest support
    /// surface whose top face covers the point, else the floor. Returns the surface id too
    /// (`None` for the floor).
    pub fn support_at(&self, x: f64, y: f64) -> (f64, Option<&str>) {
        self.surfaces
            .iter()
            .filter(|s| s.contains_xy(x, y))
            .max_by(|a, b| a.height.total_cmp(&b.height))
            .map_or((self.floor.height, None), |s| {
                (s.height, Some(s.id.as_str()))
            })
    }

    /// Robot ids that occur more than once.
    pub fn duplicate_robot_ids(&self) -> Vec<String> {
        let mut seen = std::collections::BTreeSet::new();
        let mut dups = std::collections::BTreeSet::new();
        for r in &self.robots {
            if !seen.insert(r.id.as_str()) {
                dups.insert(r.id.clone());
            }
        }
        dups.into_iter().collect()
    }
}

/// Largest plausible distance of anything from the world origin and largest size, m.
pub const MAX_EXTENT_M: f64 = 1000.0;
/// How far a quaternion's norm may be from 1 and still count as a rotation.
pub const UNIT_QUATERNION_TOLERANCE: f64 = 1e-6;

/// What is wrong with a scene: the offending field (`robots[2].id`,
/// `objects[0].shape.half_extents`, `camera.intrinsics`) and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("scene field `{field}`{}: {problem}", name.as_ref().map(|n| format!(" ({n})")).unwrap_or_default())]
pub struct SceneError {
    /// Path of the offending field.
    pub field: String,
    /// Id or label of the robot, object or surface it belongs to.
    pub name: Option<String>,
    /// What is wrong with it.
    pub problem: SceneProblem,
}

impl SceneError {
    fn named(mut self, name: &str) -> SceneError {
        self.name = Some(name.to_owned());
        self
    }
}

/// The problem [`SceneError`] names.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneProblem {
    /// A NaN or infinite number.
    #[error("holds a NaN or an infinite number")]
    NotFinite,
    /// A size that must be positive (and at most [`MAX_EXTENT_M`]).
    #[error("{value} must be positive and at most {MAX_EXTENT_M} m")]
    NotPositive {
        /// The value.
        value: f64,
    },
    /// A position farther than [`MAX_EXTENT_M`] from the origin.
    #[error("lies {distance} m from the origin, more than {MAX_EXTENT_M} m")]
    TooFar {
        /// Its distance, m.
        distance: f64,
    },
    /// A rotation quaternion far from unit length.
    #[error("the orientation has norm {norm}, not a unit quaternion")]
    NotUnit {
        /// Its norm.
        norm: f64,
    },
    /// An empty id or label.
    #[error("is empty")]
    Empty,
    /// An id or label used twice (references to it would be ambiguous).
    #[error("`{value}` is used more than once")]
    Duplicate {
        /// The repeated value.
        value: String,
    },
    /// A robot whose base stands outside the floor's area.
    #[error("the base at ({x}, {y}) stands outside the floor's area")]
    OffFloor {
        /// World x, m.
        x: f64,
        /// World y, m.
        y: f64,
    },
    /// An unusable camera.
    #[error("{0}")]
    Camera(#[from] crate::image::CameraError),
}

fn scene_error(field: impl Into<String>, problem: SceneProblem) -> SceneError {
    SceneError {
        field: field.into(),
        name: None,
        problem,
    }
}

fn check_finite(field: &str, values: &[f64]) -> Result<(), SceneError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(scene_error(field, SceneProblem::NotFinite))
    }
}

fn check_sizes(field: &str, values: &[f64]) -> Result<(), SceneError> {
    check_finite(field, values)?;
    match values.iter().find(|v| !(**v > 0.0 && **v <= MAX_EXTENT_M)) {
        Some(&value) => Err(scene_error(field, SceneProblem::NotPositive { value })),
        None => Ok(()),
    }
}

fn check_position(field: &str, p: &[f64]) -> Result<(), SceneError> {
    check_finite(field, p)?;
    let distance = p.iter().map(|v| v * v).sum::<f64>().sqrt();
    if distance > MAX_EXTENT_M {
        return Err(scene_error(field, SceneProblem::TooFar { distance }));
    }
    Ok(())
}

fn check_pose(field: &str, pose: &Isometry3<f64>) -> Result<(), SceneError> {
    let t = pose.translation.vector;
    check_position(field, &[t.x, t.y, t.z])?;
    let q = pose.rotation.coords;
    check_finite(field, q.as_slice())?;
    let norm = q.norm();
    if (norm - 1.0).abs() > UNIT_QUATERNION_TOLERANCE {
        return Err(scene_error(field, SceneProblem::NotUnit { norm }));
    }
    Ok(())
}

fn check_name<'a>(
    field: String,
    name: &'a str,
    seen: &mut std::collections::BTreeSet<&'a str>,
) -> Result<(), SceneError> {
    if name.trim().is_empty() {
        return Err(scene_error(field, SceneProblem::Empty));
    }
    if !seen.insert(name) {
        return Err(scene_error(
            field,
            SceneProblem::Duplicate {
                value: name.to_owned(),
            },
        ));
    }
    Ok(())
}

impl Scene {
    /// Scene sanity, the one set of thresholds every loader applies (files, the gateway's
    /// input, the interpreter, the pipeline): finite numbers and unit rotations; positive
    /// sizes; everything within [`MAX_EXTENT_M`] of the origin; unique, non-empty robot ids,
    /// object labels and surface ids; robot bases over the floor's area; a usable camera.
    pub fn check(&self) -> Result<(), SceneError> {
        let floor = &self.floor;
        check_finite("floor.height", &[floor.height])?;
        check_sizes("floor.half_extents", &floor.half_extents)?;
        let mut ids = std::collections::BTreeSet::new();
        for (i, robot) in self.robots.iter().enumerate() {
            check_name(format!("robots[{i}].id"), &robot.id, &mut ids)?;
            Self::check_robot(floor, i, robot).map_err(|e| e.named(&robot.id))?;
        }
        let mut labels = std::collections::BTreeSet::new();
        for (i, object) in self.objects.iter().enumerate() {
            check_name(format!("objects[{i}].label"), &object.label, &mut labels)?;
            Self::check_object(i, object).map_err(|e| e.named(&object.label))?;
        }
        let mut surface_ids = std::collections::BTreeSet::new();
        for (i, surface) in self.surfaces.iter().enumerate() {
            check_name(format!("surfaces[{i}].id"), &surface.id, &mut surface_ids)?;
            Self::check_surface(i, surface).map_err(|e| e.named(&surface.id))?;
        }
        if let Some(camera) = &self.camera {
            check_pose("camera.world_from_camera", &camera.world_from_camera)?;
            crate::image::check_camera(camera)
                .map_err(|e| scene_error("camera.intrinsics", SceneProblem::Camera(e)))?;
        }
        Ok(())
    }

    fn check_robot(floor: &Floor, i: usize, robot: &PlacedRobot) -> Result<(), SceneError> {
        {
            check_pose(
                &format!("robots[{i}].world_from_base"),
                &robot.world_from_base,
            )?;
            check_finite(
                &format!("robots[{i}].joint_positions"),
                &robot.joint_positions,
            )?;
            let t = robot.world_from_base.translation.vector;
            if !floor.contains_xy(t.x, t.y) {
                return Err(scene_error(
                    format!("robots[{i}].world_from_base"),
                    SceneProblem::OffFloor { x: t.x, y: t.y },
                ));
            }
        }
        Ok(())
    }

    fn check_object(i: usize, object: &LabelledObject) -> Result<(), SceneError> {
        {
            check_pose(
                &format!("objects[{i}].world_from_object"),
                &object.world_from_object,
            )?;
            let field = format!("objects[{i}].shape");
            match &object.shape {
                ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
                    check_sizes(&format!("{field}.half_extents"), half_extents)?
                }
                ObjectShape::Sphere { radius } => {
                    check_sizes(&format!("{field}.radius"), &[*radius])?
                }
                ObjectShape::Cylinder {
                    radius,
                    half_height,
                } => check_sizes(&field, &[*radius, *half_height])?,
            }
            if let Some(g) = &object.grasp_point {
                check_position(&format!("objects[{i}].grasp_point"), g)?;
            }
            if let Some(mass) = object.mass {
                check_sizes(&format!("objects[{i}].mass"), &[mass])?;
            }
        }
        Ok(())
    }

    fn check_surface(i: usize, surface: &SupportSurface) -> Result<(), SceneError> {
        {
            check_position(
                &format!("surfaces[{i}].centre"),
                &[surface.centre[0], surface.centre[1], surface.height],
            )?;
            check_finite(&format!("surfaces[{i}].yaw"), &[surface.yaw])?;
            check_sizes(
                &format!("surfaces[{i}].half_extents"),
                &surface.half_extents,
            )?;
            check_sizes(&format!("surfaces[{i}].thickness"), &[surface.thickness])?;
        }
        Ok(())
    }
}

/// A robot twin placed in the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlacedRobot {
    /// Unique id in the scene, e.g. `ur3_1`.
    pub id: String,
    /// Which robot it is.
    pub model: RobotModel,
    /// Base link pose in the world.
    #[serde(with = "crate::pose::serde_pose")]
    #[schemars(with = "crate::pose::PoseJson")]
    pub world_from_base: Isometry3<f64>,
    /// Current joint positions in the model's movable-joint order (empty: the model's
    /// default configuration; the mobile base's wheels are not tracked).
    #[serde(default)]
    pub joint_positions: Vec<f64>,
    /// The tool on an arm's flange: none, or a catalogue gripper (arms only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<crate::ToolModel>,
    /// Label of the object the tool holds (after a pick), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub holding: Option<String>,
}

/// An object the operator or the VLM can refer to by label, alias or colour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LabelledObject {
    /// Unique label, e.g. `orange cube`.
    pub label: String,
    /// Other names for it (`milk`, `bottle of milk`).
    #[serde(default)]
    pub aliases: Vec<String>,
    /// Its colour.
    pub colour: Colour,
    /// Its shape, in the object frame.
    pub shape: ObjectShape,
    /// Object frame in the world (the shape is centred on it).
    #[serde(with = "crate::pose::serde_pose")]
    #[schemars(with = "crate::pose::PoseJson")]
    pub world_from_object: Isometry3<f64>,
    /// Preferred grasp/approach point in the object frame, m (default: top centre).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grasp_point: Option<[f64; 3]>,
    /// Category for statistics (`simple_geometric`, `everyday`, `unconventional`, `large`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub category: Option<ObjectCategory>,
    /// Mass, kg; objects with a mass are dynamic bodies in the twin, others static.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
}

impl LabelledObject {
    /// Grasp point in the world frame: the stored one, or the top centre of the shape.
    pub fn world_grasp_point(&self) -> Point3<f64> {
        let local = self
            .grasp_point
            .map(Point3::from)
            .unwrap_or_else(|| Point3::new(0.0, 0.0, self.shape.half_height()));
        self.world_from_object * local
    }

    /// Whether `name` is this object's label or one of its aliases (case-insensitive).
    pub fn answers_to(&self, name: &str) -> bool {
        let name = name.trim();
        self.label.eq_ignore_ascii_case(name)
            || self.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    }
}

/// Object categories of the seed's grounding study (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectCategory {
    /// Cube, ball.
    SimpleGeometric,
    /// Water bottle, cup.
    Everyday,
    /// Hand tools.
    Unconventional,
    /// Boxes and other large, voluminous objects.
    Large,
}

/// A named colour with its sRGB value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Colour {
    /// Name the operator would say (`orange`, `black`).
    pub name: String,
    /// sRGB, 0..1.
    pub rgb: [f32; 3],
}

/// Object geometry, centred on the object frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectShape {
    /// Box with half side lengths, m.
    Box {
        /// Half extents along x, y, z.
        half_extents: [f64; 3],
    },
    /// Sphere.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// Upright cylinder along the object's z axis.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Half of the height, m.
        half_height: f64,
    },
    /// Triangle mesh from a file, with its bounding half extents for quick checks.
    Mesh {
        /// Mesh file (STL/OBJ), relative to the scene file.
        path: String,
        /// Axis-aligned half extents of the mesh, m.
        half_extents: [f64; 3],
    },
}

impl ObjectShape {
    /// Half of the vertical size, m (the grasp default sits this far above the centre).
    pub fn half_height(&self) -> f64 {
        match self {
            ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
                half_extents[2]
            }
            ObjectShape::Sphere { radius } => *radius,
            ObjectShape::Cylinder { half_height, .. } => *half_height,
        }
    }

    /// Half extents of an axis-aligned bounding box in the object frame, m.
    pub fn half_extents(&self) -> [f64; 3] {
        match self {
            ObjectShape::Box { half_extents } | ObjectShape::Mesh { half_extents, .. } => {
                *half_extents
            }
            ObjectShape::Sphere { radius } => [*radius; 3],
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => [*radius, *radius, *half_height],
        }
    }
}

/// A horizontal support surface: a table top, bench or shelf.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SupportSurface {
    /// Unique id, e.g. `table_a`.
    pub id: String,
    /// Centre of the top face in the world, `[x, y]`, m.
    pub centre: [f64; 2],
    /// Height of the top face above the world origin, m.
    pub height: f64,
    /// Half side lengths of the top face along its own x and y, m.
    pub half_extents: [f64; 2],
    /// Rotation about world z, rad.
    #[serde(default)]
    pub yaw: f64,
    /// Thickness of the top slab, m (the twin and the collision checks model the table as
    /// a solid block from the floor up to the top face).
    #[serde(default = "default_thickness")]
    pub thickness: f64,
}

fn default_thickness() -> f64 {
    0.04
}

impl SupportSurface {
    /// Whether the world point `(x, y)` lies over the top face.
    pub fn contains_xy(&self, x: f64, y: f64) -> bool {
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (x - self.centre[0], y - self.centre[1]);
        let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
        lx.abs() <= self.half_extents[0] && ly.abs() <= self.half_extents[1]
    }
}

/// The floor: the plane z = `height`, usable within its half extents around the origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Floor {
    /// Height of the floor plane, m (normally 0).
    pub height: f64,
    /// Half extents of the usable floor area around the world origin, `[x, y]`, m.
    pub half_extents: [f64; 2],
}

impl Floor {
    /// Whether the world point `(x, y)` lies on the usable floor area.
    pub fn contains_xy(&self, x: f64, y: f64) -> bool {
        x.abs() <= self.half_extents[0] && y.abs() <= self.half_extents[1]
    }
}

/// A pinhole camera: the operator's view the VLM sees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Pinhole intrinsics in pixels.
    pub intrinsics: PinholeIntrinsics,
    /// Image size in pixels.
    pub image_size: ImageSize,
    /// Optical frame in the world: z forward (viewing direction), x right, y down in the
    /// image (REP-103 camera optical frame).
    #[serde(with = "crate::pose::serde_pose")]
    #[schemars(with = "crate::pose::PoseJson")]
    pub world_from_camera: Isometry3<f64>,
}

/// Pinhole intrinsics, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PinholeIntrinsics {
    /// Focal length along x.
    pub fx: f64,
    /// Focal length along y.
    pub fy: f64,
    /// Principal point x.
    pub cx: f64,
    /// Principal point y.
    pub cy: f64,
}

/// Image size, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImageSize {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}
