//! The OpenXR instance and system: which runtime answered, which extensions it offers and
//! which orcestra enables, the stereo view configuration and the blend modes.

use openxr as xr;

use crate::error::{XrCall, XrError};

/// What orcestra enabled of what the runtime offers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Capabilities {
    /// `XR_EXT_local_floor`.
    pub local_floor: bool,
    /// `XR_FB_passthrough`.
    pub fb_passthrough: bool,
    /// `XR_EXT_hand_tracking`.
    pub hand_tracking: bool,
    /// `XR_META_touch_controller_plus` (bindings for Touch Plus may be suggested).
    pub touch_controller_plus: bool,
    /// `XR_FB_scene` + `XR_FB_spatial_entity` + `_query` (Quest's scene model).
    pub fb_scene: bool,
    /// The runtime lists `ALPHA_BLEND` among the stereo blend modes.
    pub alpha_blend: bool,
}

/// An OpenXR instance with an HMD system, ready for a Vulkan session.
pub struct XrRuntime {
    /// The instance.
    pub instance: xr::Instance,
    /// The HMD system.
    pub system: xr::SystemId,
    /// The runtime's name and version.
    pub runtime_name: String,
    /// The system's name.
    pub system_name: String,
    /// What is enabled.
    pub capabilities: Capabilities,
    /// Recommended per-eye image size.
    pub eye_size: (u32, u32),
    /// Blend modes of the stereo view configuration, runtime's order of preference.
    pub blend_modes: Vec<xr::EnvironmentBlendMode>,
}

/// Opens the loader (the system's `libopenxr_loader.so.1` on Linux), creates the instance
/// with `XR_KHR_vulkan_enable2` (API version 1.0: Debian's loader refuses 1.1) and the
/// optional extensions the runtime offers, and finds the HMD's stereo views.
pub fn open_runtime(layers: &[&str]) -> Result<XrRuntime, XrError> {
    #[cfg(not(target_os = "android"))]
    let platform = ();
    #[cfg(target_os = "android")]
    let platform = crate::android::platform_info();
    // SAFETY: the loader is the Khronos loader (or one that conforms to the spec).
    let entry =
        unsafe { xr::Entry::load(&platform) }.map_err(|e| XrError::Loader(e.to_string()))?;
    let offered = match entry.enumerate_extensions() {
        Ok(offered) => offered,
        Err(xr::sys::Result::ERROR_RUNTIME_UNAVAILABLE) => {
            return Err(XrError::NoRuntime(
                xr::sys::Result::ERROR_RUNTIME_UNAVAILABLE,
            ));
        }
        Err(result) => return Err(XrError::RuntimeRefused(result)),
    };
    if !offered.khr_vulkan_enable2 {
        return Err(XrError::MissingExtension("XR_KHR_vulkan_enable2"));
    }
    let mut wanted = xr::ExtensionSet::default();
    wanted.khr_vulkan_enable2 = true;
    // An API layer older than XR_EXT_local_floor (OpenXR 1.0.29; Debian 12's validation
    // layer is 1.0.20) rejects its reference space as an unknown enum: with such a layer
    // the world is anchored in STAGE instead.
    let old_layer = old_api_layer(&entry, layers, xr::Version::new(1, 0, 29));
    if let Some(name) = &old_layer {
        tracing::info!(layer = %name, "XR_EXT_local_floor left off: the layer predates it");
    }
    wanted.ext_local_floor = offered.ext_local_floor && old_layer.is_none();
    wanted.fb_passthrough = offered.fb_passthrough;
    wanted.ext_hand_tracking = offered.ext_hand_tracking;
    wanted.meta_touch_controller_plus = offered.meta_touch_controller_plus;
    let fb_scene = offered.fb_scene && offered.fb_spatial_entity && offered.fb_spatial_entity_query;
    wanted.fb_scene = fb_scene;
    wanted.fb_spatial_entity = fb_scene;
    wanted.fb_spatial_entity_query = fb_scene;
    #[cfg(target_os = "android")]
    {
        wanted.khr_android_create_instance = offered.khr_android_create_instance;
    }
    let app = xr::ApplicationInfo {
        application_name: "orcestra",
        application_version: 1,
        engine_name: "orcestra",
        engine_version: 1,
        api_version: xr::Version::new(1, 0, 34),
    };
    let instance = entry
        .create_instance(&app, &wanted, layers, &platform)
        .map_err(|r| match r {
            xr::sys::Result::ERROR_RUNTIME_UNAVAILABLE => XrError::NoRuntime(r),
            other => XrError::RuntimeRefused(other),
        })?;
    let properties = instance.properties().call("xrGetInstanceProperties")?;
    let system = instance
        .system(xr::FormFactor::HEAD_MOUNTED_DISPLAY)
        .map_err(XrError::NoHmd)?;
    let system_name = instance
        .system_properties(system)
        .call("xrGetSystemProperties")?
        .system_name;
    let configs = instance
        .enumerate_view_configurations(system)
        .call("xrEnumerateViewConfigurations")?;
    if !configs.contains(&xr::ViewConfigurationType::PRIMARY_STEREO) {
        return Err(XrError::NoStereo);
    }
    let views = instance
        .enumerate_view_configuration_views(system, xr::ViewConfigurationType::PRIMARY_STEREO)
        .call("xrEnumerateViewConfigurationViews")?;
    if views.len() != 2 {
        return Err(XrError::NoStereo);
    }
    let eye_size = (
        views[0].recommended_image_rect_width,
        views[0].recommended_image_rect_height,
    );
    let blend_modes = instance
        .enumerate_environment_blend_modes(system, xr::ViewConfigurationType::PRIMARY_STEREO)
        .call("xrEnumerateEnvironmentBlendModes")?;
    let capabilities = Capabilities {
        local_floor: wanted.ext_local_floor,
        fb_passthrough: wanted.fb_passthrough,
        hand_tracking: wanted.ext_hand_tracking,
        touch_controller_plus: wanted.meta_touch_controller_plus,
        fb_scene,
        alpha_blend: blend_modes.contains(&xr::EnvironmentBlendMode::ALPHA_BLEND),
    };
    tracing::info!(
        runtime = %properties.runtime_name,
        system = %system_name,
        ?capabilities,
        ?eye_size,
        "OpenXR runtime"
    );
    Ok(XrRuntime {
        instance,
        system,
        runtime_name: format!("{} {}", properties.runtime_name, properties.runtime_version),
        system_name,
        capabilities,
        eye_size,
        blend_modes,
    })
}

/// The first of `layers` whose OpenXR version is older than `version`.
/// Layers the loader enables from `XR_ENABLE_API_LAYERS` count too.
fn old_api_layer(entry: &xr::Entry, layers: &[&str], version: xr::Version) -> Option<String> {
    let from_env = std::env::var("XR_ENABLE_API_LAYERS").unwrap_or_default();
    let mut names: Vec<&str> = layers.to_vec();
    names.extend(from_env.split([':', ';', ',']).filter(|s| !s.is_empty()));
    if names.is_empty() {
        return None;
    }
    let known = entry.enumerate_layers().unwrap_or_default();
    known
        .into_iter()
        .find(|l| names.contains(&l.layer_name.as_str()) && l.spec_version < version)
        .map(|l| l.layer_name)
}
