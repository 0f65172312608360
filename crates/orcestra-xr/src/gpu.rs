//! The GPU of the headset: OpenXR creates the Vulkan instance and device
//! (`XR_KHR_vulkan_enable2`) from exactly the extensions and features wgpu-hal asks for, and
//! wgpu wraps them (`from_raw`, `device_from_raw`, `create_device_from_hal`), so the renderer
//! draws into the runtime's swapchains with the device the runtime chose.

use ash::vk::{self, Handle};
use openxr as xr;
use wgpu::hal::{self, api::Vulkan as VkApi};

use crate::error::{VulkanError, XrCall, XrError};

/// wgpu objects on the runtime's Vulkan device, and what the session must be bound to.
pub struct XrGpu {
    /// The wgpu instance (owns the VkInstance).
    pub instance: wgpu::Instance,
    /// The adapter of the runtime's physical device.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue: the one the session is bound to.
    pub queue: wgpu::Queue,
    /// The session binding (instance, physical device, device, queue family and index).
    pub binding: xr::vulkan::SessionCreateInfo,
    /// The wgpu features enabled.
    pub features: wgpu::Features,
}

/// The features the stereo renderer needs (the renderer's own list).
pub use orcestra_render::stereo_features;

fn vk_call<T>(call: &'static str, r: Result<T, vk::Result>) -> Result<T, VulkanError> {
    r.map_err(|result| VulkanError::Call { call, result })
}

/// The Vulkan API version to ask for: the loader's, capped at wgpu-hal's 1.3, checked
/// against the runtime's window.
fn api_version(
    entry: &ash::Entry,
    requirements: &xr::vulkan::Requirements,
) -> Result<u32, VulkanError> {
    // SAFETY: a plain query of the loader.
    let loader = unsafe { entry.try_enumerate_instance_version() };
    let api = vk_call("vkEnumerateInstanceVersion", loader)?
        .unwrap_or(vk::API_VERSION_1_0)
        .min(vk::API_VERSION_1_3);
    let (major, minor) = (vk::api_version_major(api), vk::api_version_minor(api));
    let offered = xr::Version::new(major as u16, minor as u16, 0);
    let min = requirements.min_api_version_supported;
    let max = requirements.max_api_version_supported;
    if offered < min || offered.major() > max.major() {
        return Err(VulkanError::Version {
            major,
            minor,
            min_major: min.major(),
            min_minor: min.minor(),
            max_major: max.major(),
        });
    }
    Ok(vk::make_api_version(0, major, minor, 0))
}

/// Opens the runtime's GPU for wgpu. `wanted` features are enabled where the device offers
/// them; `required` ones must be there.
///
/// # Safety
/// `instance` must have been created with `XR_KHR_vulkan_enable2` enabled.
pub unsafe fn open_xr_gpu(
    instance: &xr::Instance,
    system: xr::SystemId,
    required: wgpu::Features,
    android_sdk_version: u32,
) -> Result<XrGpu, XrError> {
    let requirements = instance
        .graphics_requirements::<xr::Vulkan>(system)
        .call("xrGetVulkanGraphicsRequirements2KHR")?;
    // SAFETY: dlopen of the system's Vulkan loader.
    let entry = unsafe { ash::Entry::load() }.map_err(VulkanError::Loader)?;
    let api = api_version(&entry, &requirements)?;
    let flags = wgpu::InstanceFlags::from_build_config().with_env();
    let extensions = <VkApi as hal::Api>::Instance::desired_extensions(&entry, api, flags)
        .map_err(|e| VulkanError::Hal(e.to_string()))?;
    let extension_names: Vec<_> = extensions.iter().map(|e| e.as_ptr()).collect();
    let app = vk::ApplicationInfo::default()
        .application_name(c"orcestra")
        .engine_name(c"orcestra")
        .api_version(api);
    let create_info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_extension_names(&extension_names);
    // SAFETY: the function pointer type of the loader's vkGetInstanceProcAddr is the one
    // OpenXR's sys crate declares (both are the Vulkan C signature).
    let get_instance_proc_addr = unsafe {
        std::mem::transmute::<vk::PFN_vkGetInstanceProcAddr, xr::sys::platform::VkGetInstanceProcAddr>(
            entry.static_fn().get_instance_proc_addr,
        )
    };
    // SAFETY: create_info and everything it points to live until the call returns.
    let raw_instance = unsafe {
        instance.create_vulkan_instance(
            system,
            get_instance_proc_addr,
            &create_info as *const _ as *const _,
        )
    }
    .call("xrCreateVulkanInstanceKHR")?
    .map_err(|r| VulkanError::Call {
        call: "vkCreateInstance (through OpenXR)",
        result: vk::Result::from_raw(r),
    })?;
    // SAFETY: the runtime created this instance with our loader.
    let vk_instance = unsafe {
        ash::Instance::load(
            entry.static_fn(),
            vk::Instance::from_raw(raw_instance as u64),
        )
    };
    // SAFETY: the instance was created with `extensions` and `api`; wgpu takes ownership.
    let hal_instance = unsafe {
        <VkApi as hal::Api>::Instance::from_raw(
            entry.clone(),
            vk_instance.clone(),
            api,
            android_sdk_version,
            None,
            extensions,
            flags,
            wgpu::MemoryBudgetThresholds::default(),
            false,
            None,
        )
    }
    .map_err(|e| VulkanError::Hal(e.to_string()))?;

    // SAFETY: raw_instance came from create_vulkan_instance.
    let raw_physical = unsafe { instance.vulkan_graphics_device(system, raw_instance) }
        .call("xrGetVulkanGraphicsDevice2KHR")?;
    let physical = vk::PhysicalDevice::from_raw(raw_physical as u64);
    let exposed = hal_instance
        .expose_adapter(physical)
        .ok_or(VulkanError::NoAdapter)?;
    if !exposed.features.contains(required) {
        return Err(VulkanError::MissingFeatures(required - exposed.features).into());
    }
    let features = required;
    let device_extensions = exposed.adapter.required_device_extensions(features);
    // SAFETY: physical is a device of vk_instance.
    let families = unsafe { vk_instance.get_physical_device_queue_family_properties(physical) };
    let family = families
        .iter()
        .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))
        .ok_or(VulkanError::NoGraphicsQueue)? as u32;
    let mut physical_features = exposed
        .adapter
        .physical_device_features(&device_extensions, features);
    let priorities = [1.0f32];
    let queues = [vk::DeviceQueueCreateInfo::default()
        .queue_family_index(family)
        .queue_priorities(&priorities)];
    let device_extension_names: Vec<_> = device_extensions.iter().map(|e| e.as_ptr()).collect();
    let device_info = physical_features
        .add_to_device_create(vk::DeviceCreateInfo::default().queue_create_infos(&queues))
        .enabled_extension_names(&device_extension_names);
    // SAFETY: device_info and its chain live until the call returns.
    let raw_device = unsafe {
        instance.create_vulkan_device(
            system,
            get_instance_proc_addr,
            raw_physical,
            &device_info as *const _ as *const _,
        )
    }
    .call("xrCreateVulkanDeviceKHR")?
    .map_err(|r| VulkanError::Call {
        call: "vkCreateDevice (through OpenXR)",
        result: vk::Result::from_raw(r),
    })?;
    // SAFETY: the runtime created the device on `physical` of `vk_instance`.
    let vk_device = unsafe {
        ash::Device::load(
            vk_instance.fp_v1_0(),
            vk::Device::from_raw(raw_device as u64),
        )
    };
    let limits = exposed.capabilities.limits.clone();
    let queue_index = 0;
    // SAFETY: the device was created with these extensions and features, one queue of
    // `family`; wgpu takes ownership.
    let open = unsafe {
        exposed.adapter.device_from_raw(
            vk_device,
            None,
            &device_extensions,
            features,
            &limits,
            &wgpu::MemoryHints::Performance,
            family,
            queue_index,
        )
    }
    .map_err(|e| VulkanError::Hal(e.to_string()))?;
    // SAFETY: hal objects of the Vulkan backend, created above.
    let wgpu_instance = unsafe { wgpu::Instance::from_hal::<VkApi>(hal_instance) };
    let adapter = unsafe { wgpu_instance.create_adapter_from_hal(exposed) };
    let (device, queue) = unsafe {
        adapter.create_device_from_hal(
            open,
            &wgpu::DeviceDescriptor {
                label: Some("orcestra xr"),
                required_features: features,
                required_limits: limits,
                ..Default::default()
            },
        )
    }
    .map_err(|e| VulkanError::Hal(e.to_string()))?;
    Ok(XrGpu {
        instance: wgpu_instance,
        adapter,
        device,
        queue,
        binding: xr::vulkan::SessionCreateInfo {
            instance: raw_instance,
            physical_device: raw_physical,
            device: raw_device,
            queue_family_index: family,
            queue_index,
        },
        features,
    })
}
