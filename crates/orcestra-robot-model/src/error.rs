use std::path::PathBuf;

/// Why a robot description could not be loaded or queried.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The URDF file could not be read.
    #[error("cannot read URDF {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The XML is not a valid URDF.
    #[error("invalid URDF {origin}: {message}")]
    Urdf {
        /// The file, or `<string>`.
        origin: String,
        /// What urdf-rs reported.
        message: String,
    },
    /// Two links share a name.
    #[error("URDF has two links named `{0}`")]
    DuplicateLink(String),
    /// Two joints share a name.
    #[error("URDF has two joints named `{0}`")]
    DuplicateJoint(String),
    /// A joint names a parent or child link that does not exist.
    #[error("joint `{joint}` refers to missing link `{link}`")]
    MissingLink {
        /// The joint.
        joint: String,
        /// The link it names.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` has two parent joints (`{first}` and `{second}`)")]
    TwoParents {
        /// The link.
        link: String,
        /// First parent joint.
        first: String,
        /// Second parent joint.
        second: String,
    },
    /// The joints form a cycle, so there is no tree.
    #[error("URDF joints form a cycle through link `{0}`")]
    Cycle(String),
    /// Not exactly one link without a parent.
    #[error("URDF must have exactly one root link, found {0:?}")]
    RootCount(Vec<String>),
    /// A joint type orcestra does not simulate (floating, planar, spherical).
    #[error("joint `{joint}` has unsupported type {kind}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A joint axis of zero length.
    #[error("joint `{0}` has a zero-length axis")]
    ZeroAxis(String),
    /// A non-finite number in the file.
    #[error("non-finite value in {0}")]
    NonFinite(String),
    /// A joint with lower limit above upper limit.
    #[error("joint `{joint}` has lower limit {lower} above upper limit {upper}")]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A link name that the description does not have.
    #[error("unknown link `{name}`; links are: {known}")]
    UnknownLink {
        /// The requested name.
        name: String,
        /// Comma-separated list of link names.
        known: String,
    },
    /// A model that is neither a built-in nor a custom URDF the registry can read.
    #[error("unknown robot model `{0}`")]
    UnknownModel(String),
    /// A tool on a robot that cannot carry it (not an arm, or heavier than its payload).
    #[error("tool `{tool}` cannot be mounted on `{model}`: {detail}")]
    ToolUnsupported {
        /// The tool.
        tool: String,
        /// The robot model.
        model: String,
        /// Why.
        detail: String,
    },
    /// A joint name that the description does not have.
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    /// `base` is not an ancestor of `tip`.
    #[error("link `{base}` is not an ancestor of `{tip}`")]
    NotAnAncestor {
        /// Requested chain base.
        base: String,
        /// Requested chain tip.
        tip: String,
    },
    /// A joint vector of the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// Number of movable joints.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A NaN or infinite joint value.
    #[error("joint value {index} is not finite ({value})")]
    NonFiniteJoint {
        /// Position in the joint vector.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A joint value outside the joint's limits.
    #[error("joint `{joint}` value {value} is outside its limits [{lower}, {upper}]")]
    OutOfLimits {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}
