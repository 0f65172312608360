//! Robot descriptions: URDF files loaded into a kinematic tree of links and joints.
//!
//! `urdf-rs` parses the XML; this crate turns it into index-based, validated data (one root,
//! no cycles, every parent present, finite numbers, unit axes), resolves `package://` and
//! relative mesh paths through a [`PackagePath`], and falls back to primitives (with a
//! warning) when a mesh file is missing. The four built-in robots are embedded in the binary
//! (see [`catalogue`]), so the headset needs no file system access to load them.
//!
//! [`ModelRegistry`] loads each model once (description, [`CollisionModel`] with the convex
//! hulls of collision meshes read by [`mesh`], base and tool links, default joints) for
//! physics, grounding, validation, the renderer and the operator alike.

pub mod catalogue;
pub mod collision;
mod error;
mod load;
pub mod mesh;
mod package_path;
mod registry;
pub mod tool;
mod tree;

pub use catalogue::{ModelInfo, NominalBody, builtin_description, model_info, nominal_body};
pub use collision::{CollisionGeometry, CollisionModel, CollisionShape, ConvexHull};
pub use error::ModelError;
pub use load::{load_urdf_file, parse_urdf_str};
pub use mesh::{MeshData, MeshError, MeshPart, load_mesh};
pub use package_path::PackagePath;
pub use registry::{LoadedModel, ModelRegistry, OffSurface, SURFACE_TOLERANCE_M};
pub use tool::{
    LoadedTool, ParallelJaw, ToolKind, VacuumPlate, carry_capacity_kg, check_tool_fits, tool_urdf,
};
pub use tree::{
    Geometry, Inertial, Joint, JointId, JointKind, JointLimits, LeftOutReason, Link, LinkId,
    ModelWarning, Rgba, RobotDescription, Shape,
};
