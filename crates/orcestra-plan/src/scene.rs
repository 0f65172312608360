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
