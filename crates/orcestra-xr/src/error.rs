//! What can go wrong on the headset path, typed: each variant is one sentence an operator (or
//! a CI log) can act on.

use openxr as xr;

/// An error of the XR front end.
#[derive(Debug, thiserror::Error)]
pub enum XrError {
    /// No OpenXR loader library could be opened.
    #[error("no OpenXR loader: {0} (install libopenxr-loader1, or the Khronos Android loader)")]
    Loader(String),
    /// The loader found no runtime, or the runtime refused to create an instance.
    #[error(
        "no OpenXR runtime is available ({0}); start one (Monado, SteamVR, the Quest) or set XR_RUNTIME_JSON"
    )]
    NoRuntime(xr::sys::Result),
    /// A runtime was found but refused to create an instance (its compositor could not
    /// start: no Vulkan driver, no display, ...).
    #[error(
        "the OpenXR runtime refused to start ({0}); see its log (a Vulkan driver must be installed: mesa-vulkan-drivers, VK_ICD_FILENAMES)"
    )]
    RuntimeRefused(xr::sys::Result),
    /// The runtime lacks an extension orcestra cannot run without.
    #[error("the OpenXR runtime does not offer {0}, which the headset front end needs")]
    MissingExtension(&'static str),
    /// No head-mounted display is connected.
    #[error("the OpenXR runtime has no head-mounted display ({0})")]
    NoHmd(xr::sys::Result),
    /// The system has no stereo view configuration.
    #[error("the headset offers no stereo views (PRIMARY_STEREO with two views)")]
    NoStereo,
    /// The runtime refused the session.
    #[error("the OpenXR runtime refused the session ({0})")]
    SessionRefused(xr::sys::Result),
    /// The swapchain formats offer no sRGB colour.
    #[error("the OpenXR runtime offers no sRGB swapchain format (formats: {0:?})")]
    NoSrgbFormat(Vec<u32>),
    /// The Vulkan runtime could not be set up for the headset.
    #[error("Vulkan for the headset: {0}")]
    Vulkan(#[from] VulkanError),
    /// An OpenXR call failed while running.
    #[error("OpenXR call {call} failed: {result}")]
    Call {
        /// Which call.
        call: &'static str,
        /// The runtime's result code.
        result: xr::sys::Result,
    },
    /// The renderer failed.
    #[error(transparent)]
    Render(#[from] orcestra_render::RenderError),
    /// A script or scene could not be used.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Writing an output file failed.
    #[error("writing {path}: {source}")]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The GPU failed while reading a frame back.
    #[error("reading the eye images back failed: {0}")]
    Readback(String),
}

/// Vulkan bring-up failures (through `XR_KHR_vulkan_enable2`).
#[derive(Debug, thiserror::Error)]
pub enum VulkanError {
    /// libvulkan could not be opened.
    #[error("no Vulkan loader: {0}")]
    Loader(#[from] ash::LoadingError),
    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Call {
        /// Which call.
        call: &'static str,
        /// The result.
        result: ash::vk::Result,
    },
    /// The Vulkan version the loader offers lies outside what the runtime accepts.
    #[error(
        "Vulkan {major}.{minor} is outside the runtime's window {min_major}.{min_minor}..{max_major}.x"
    )]
    Version {
        /// Offered major.
        major: u32,
        /// Offered minor.
        minor: u32,
        /// Required minimum major.
        min_major: u16,
        /// Required minimum minor.
        min_minor: u16,
        /// Accepted maximum major.
        max_major: u16,
    },
    /// wgpu-hal refused the instance or device.
    #[error("wgpu-hal: {0}")]
    Hal(String),
    /// The physical device the runtime picked cannot be used by wgpu.
    #[error("wgpu cannot use the Vulkan device the runtime chose")]
    NoAdapter,
    /// The device lacks features the stereo renderer needs.
    #[error("the GPU lacks {0:?}, which stereo rendering needs")]
    MissingFeatures(wgpu::Features),
    /// No graphics queue family.
    #[error("the GPU has no graphics queue")]
    NoGraphicsQueue,
}

/// Unusable input (exit 2 on the command line).
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The scene file.
    #[error("scene: {0}")]
    Scene(String),
    /// A script step the headset cannot perform.
    #[error("script step {index} ({step}) makes no sense on the headset: {why}")]
    StepNotInXr {
        /// 1-based index.
        index: usize,
        /// The step's name.
        step: &'static str,
        /// Why.
        why: &'static str,
    },
    /// An unknown mode name.
    #[error("unknown mode `{0}` (expected vr or mr)")]
    UnknownMode(String),
}

impl XrError {
    /// The command line's exit code: 2 for unusable input or an unusable runtime, 1 for
    /// failures while running.
    pub fn exit_code(&self) -> u8 {
        match self {
            XrError::Loader(_)
            | XrError::NoRuntime(_)
            | XrError::RuntimeRefused(_)
            | XrError::MissingExtension(_)
            | XrError::NoHmd(_)
            | XrError::NoStereo
            | XrError::SessionRefused(_)
            | XrError::NoSrgbFormat(_)
            | XrError::Vulkan(_)
            | XrError::Input(_) => 2,
            _ => 1,
        }
    }
}

/// Maps an OpenXR result to [`XrError::Call`].
pub(crate) trait XrCall<T> {
    /// Names the failed call.
    fn call(self, call: &'static str) -> Result<T, XrError>;
}

impl<T> XrCall<T> for xr::Result<T> {
    fn call(self, call: &'static str) -> Result<T, XrError> {
        self.map_err(|result| XrError::Call { call, result })
    }
}
