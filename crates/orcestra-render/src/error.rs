//! Errors of the render crate.

use std::path::PathBuf;

/// Why a frame could not be prepared, drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (not even Mesa's software Vulkan, lavapipe) could be found.
    #[error(
        "no GPU adapter found ({0}); install Mesa's software Vulkan driver: \
         `apt-get install -y mesa-vulkan-drivers libvulkan1` (or set WGPU_BACKEND=gl with \
         `libegl-mesa0 libegl1 libgl1-mesa-dri libgles2`)"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("the GPU adapter refused a device: {0}")]
    Device(String),
    /// The requested image size is zero, beyond the device's texture limit, or more pixels
    /// than an offscreen picture may have ([`crate::offscreen::MAX_OFFSCREEN_PIXELS`]).
    #[error(
        "invalid image size {width}x{height} (each side 1..={max}, at most {} pixels)",
        crate::offscreen::MAX_OFFSCREEN_PIXELS
    )]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side the device supports.
        max: u32,
    },
    /// A camera that cannot produce a view: eye on target, up parallel to the view
    /// direction, non-finite numbers, bad clip planes or field of view.
    #[error("invalid camera: {0}")]
    InvalidCamera(String),
    /// The render target's format or sample count does not match the renderer's.
    #[error("render target mismatch: {0}")]
    TargetMismatch(String),
    /// A multiview (stereo) renderer was asked of a device that lacks what it needs.
    #[error(
        "the device cannot draw stereo in one multiview pass: missing features {missing:?}, \
         max_multiview_view_count {max_views} (needs 2); create the device with \
         `orcestra_render::stereo_features()` and `max_multiview_view_count >= 2`"
    )]
    MultiviewUnsupported {
        /// Features the device would have to enable (empty when only the limit is short).
        missing: wgpu::Features,
        /// The device's `max_multiview_view_count`.
        max_views: u32,
    },
    /// A panel texture the panel pass cannot sample.
    #[error("panel texture rejected: {0}")]
    PanelTexture(String),
    /// The GPU readback of the rendered image failed.
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
    /// A robot model could not be loaded.
    #[error("robot `{robot}`: model cannot be loaded")]
    Model {
        /// Robot id in the scene (or the model key).
        robot: String,
        /// The loader's error.
        #[source]
        source: orcestra_robot_model::ModelError,
    },
    /// A flange tool that cannot be loaded or does not fit its robot (the robot is then
    /// drawn without it, with this as a warning).
    #[error("robot `{robot}`: tool `{}` cannot be drawn on it", tool.key())]
    Tool {
        /// Robot id in the scene.
        robot: String,
        /// Which tool.
        tool: orcestra_plan::ToolModel,
        /// The registry's error.
        #[source]
        source: orcestra_robot_model::ModelError,
    },
    /// A model the renderer has no description for.
    #[error("robot model `{0}` has no description")]
    UnknownModel(String),
    /// A joint vector that does not fit its robot.
    #[error("robot `{robot}`: joint vector rejected")]
    Joints {
        /// Robot id in the scene.
        robot: String,
        /// The model's error.
        #[source]
        source: orcestra_robot_model::ModelError,
    },
    /// A mesh file that exists but cannot be read or parsed.
    #[error("mesh `{path}` cannot be loaded: {message}")]
    Mesh {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Writing or reading a PNG failed.
    #[error("image `{path}`: {message}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}
