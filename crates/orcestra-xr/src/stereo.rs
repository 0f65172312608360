//! Drawing both eyes into the swapchain image: the renderer (the one drawing everything)
//! gets the image's two array layers as targets and one camera per eye; this module only
//! acquires, wraps, submits and releases.

use orcestra_render::{DrawList, FrameTargets, FrameView, Renderer, RgbaImage};

use crate::error::{XrCall, XrError};
use crate::gpu::XrGpu;
use crate::session::XrSession;

/// Renderer and per-eye attachments for the swapchain size.
pub struct StereoRenderer {
    renderer: Renderer,
    targets: FrameTargets,
    format: wgpu::TextureFormat,
}

impl StereoRenderer {
    /// A renderer for swapchain images of `format` and per-eye `size`.
    pub fn new(
        gpu: &XrGpu,
        format: wgpu::TextureFormat,
        size: (u32, u32),
    ) -> Result<Self, XrError> {
        let renderer = Renderer::new(&gpu.device, &gpu.queue, format, 1);
        let targets = FrameTargets::new(&gpu.device, format, 1, size);
        Ok(StereoRenderer {
            renderer,
            targets,
            format,
        })
    }

    /// The colour format.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// The mono renderer (for the view sent to the VLM).
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// New per-eye size (a replaced session).
    pub fn resize(&mut self, gpu: &XrGpu, size: (u32, u32)) {
        self.targets.resize(&gpu.device, size);
    }

    /// Acquires the colour image, draws both eyes, optionally reads them back, submits and
    /// releases.
    pub fn render_frame(
        &mut self,
        gpu: &XrGpu,
        session: &mut XrSession,
        views: &[FrameView; 2],
        draw: &DrawList,
        capture: bool,
    ) -> Result<Option<[RgbaImage; 2]>, XrError> {
        let index = session
            .color
            .swapchain
            .acquire_image()
            .call("xrAcquireSwapchainImage")? as usize;
        session
            .color
            .swapchain
            .wait_image(openxr::Duration::INFINITE)
            .call("xrWaitSwapchainImage")?;
        let texture = &session.color.textures[index];
        let size = session.color.size;
        for (eye, view) in views.iter().enumerate() {
            let color = texture.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: eye as u32,
                array_layer_count: Some(1),
                ..Default::default()
            });
            let mut encoder = gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("eye") });
            self.renderer
                .render(&mut encoder, &self.targets.target(&color), view, draw)?;
            gpu.queue.submit([encoder.finish()]);
        }
        let image = if capture {
            Some(crate::capture::read_layers(
                &gpu.device,
                &gpu.queue,
                texture,
                size,
            )?)
        } else {
            None
        };
        session
            .color
            .swapchain
            .release_image()
            .call("xrReleaseSwapchainImage")?;
        Ok(image)
    }
}
