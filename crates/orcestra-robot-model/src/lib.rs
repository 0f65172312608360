//! Robot descriptions: URDF files loaded into a kinematic tree of links and joints.
//!
//! `urdf-rs` parses the XML; this crate turns it into index-based, validated data (one root,
//! no cycles, every parent present, finite numbers, unit axes), resolves `package://` and
//! relative mesh paths through a [`PackagePath`], and falls back to primitives (with a
//! warning) when a mesh file is missing. The four built-in robots are embedded in the binary
//! (see [`catalogue`]), so the headset needs no file system access to load them.

pub mod catalogue;
mod error;
mod load;
mod package_path;
mod tree;

pub use catalogue::{ModelInfo, builtin_description, model_info};
pub use error::ModelError;
pub use load::{load_urdf_file, parse_urdf_str};
pub use package_path::PackagePath;
pub use tree::{
    Geometry, Inertial, Joint, JointId, JointKind, JointLimits, Link, LinkId, ModelWarning, Rgba,
    RobotDescription, Shape,
};
