//! Headless GPU device creation for offscreen rendering and tests. Drawing never depends on
//! this module: a window or an OpenXR session brings its own device.

use crate::RenderError;

/// A headless adapter, device and queue.
#[derive(Debug)]
pub struct Gpu {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter (on machines without a GPU: Mesa's lavapipe, "llvmpipe").
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// Opens the default adapter with no surface (backends from `WGPU_BACKEND`, adapter
    /// choice from `WGPU_ADAPTER_NAME`, as wgpu reads them), enabling those of
    /// [`crate::stereo_features`] the adapter offers (none is required).
    pub fn headless() -> Result<Gpu, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        tracing::info!(adapter = %info.name, backend = ?info.backend, device_type = ?info.device_type, "GPU adapter");
        // Stereo where the adapter can (lavapipe can): offscreen stereo previews and tests.
        let features = adapter.features() & crate::stereo_features();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("orcestra headless"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)" of the adapter.
    pub fn adapter_description(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    /// Whether the device can hold a [`crate::Renderer::new_multiview`] renderer at
    /// `sample_count`; `Err` says what is missing.
    pub fn check_stereo(&self, sample_count: u32) -> Result<(), RenderError> {
        crate::renderer::check_stereo_device(&self.device, sample_count)
    }

    /// Largest texture side the device supports.
    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }
}
