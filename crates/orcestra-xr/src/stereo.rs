//! Drawing both eyes into the swapchain image in one multiview pass: the renderer (the one
//! drawing everything) gets the image's two array layers as its target and both eyes'
//! cameras; this module only acquires, wraps, submits and releases (colour, and depth where
//! the runtime gave a depth swapchain).

use orcestra_render::{DrawList, FrameStats, FrameView, Renderer, RgbaImage, StereoTargets};

use crate::error::{XrCall, XrError};
use crate::gpu::XrGpu;
use crate::session::XrSession;

/// Samples per pixel of the eye images. One: the runtime's depth swapchain is single-sample
/// and is used as the depth attachment (the compositor may reproject with it).
pub const EYE_SAMPLES: u32 = 1;

/// Multiview renderer and per-eye attachments for the swapchain size.
pub struct StereoRenderer {
    renderer: Renderer,
    targets: StereoTargets,
}

impl StereoRenderer {
    /// A multiview renderer for swapchain images of `format`, `size` per eye.
    pub fn new(
        gpu: &XrGpu,
        format: wgpu::TextureFormat,
        size: (u32, u32),
    ) -> Result<Self, XrError> {
        let renderer = Renderer::new_multiview(&gpu.device, &gpu.queue, format, EYE_SAMPLES)?;
        let targets = StereoTargets::new(&gpu.device, format, EYE_SAMPLES, size);
        Ok(StereoRenderer { renderer, targets })
    }

    /// The renderer (panel textures are registered on it).
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// New per-eye size (a replaced session).
    pub fn resize(&mut self, gpu: &XrGpu, size: (u32, u32)) {
        self.targets.resize(&gpu.device, size);
    }

    /// Prepares and records one stereo frame into `color` (a 2-layer array view) — the CPU
    /// work the frame budget counts; nothing is submitted.
    pub fn record(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::TextureView,
        depth: Option<&wgpu::TextureView>,
        views: &[FrameView; 2],
        draw: &DrawList,
    ) -> Result<FrameStats, XrError> {
        let target = match depth {
            Some(d) => self.targets.target_with_depth(color, d),
            None => self.targets.target(color),
        };
        Ok(self
            .renderer
            .render_stereo(encoder, &target, [&views[0], &views[1]], draw)?)
    }

    /// Acquires the images, draws both eyes, optionally reads them back, submits and
    /// releases.
    pub fn render_frame(
        &mut self,
        gpu: &XrGpu,
        session: &mut XrSession,
        views: &[FrameView; 2],
        draw: &DrawList,
        capture: bool,
    ) -> Result<Option<[RgbaImage; 2]>, XrError> {
        let index = acquire(&mut session.color.swapchain)?;
        let depth_index = match session.depth.as_mut() {
            Some(d) => Some(acquire(&mut d.swapchain)?),
            None => None,
        };
        let texture = &session.color.textures[index];
        let color = StereoTargets::array_view(texture);
        let depth = session
            .depth
            .as_ref()
            .zip(depth_index)
            .map(|(d, i)| StereoTargets::array_view(&d.textures[i]));
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("orcestra eyes"),
            });
        let recorded = self.record(&mut encoder, &color, depth.as_ref(), views, draw);
        // Submit even after a recording error: the acquired images must be released.
        gpu.queue.submit([encoder.finish()]);
        let image = match (&recorded, capture) {
            (Ok(_), true) => Some(crate::capture::read_layers(
                &gpu.device,
                &gpu.queue,
                texture,
                session.color.size,
            )?),
            _ => None,
        };
        session
            .color
            .swapchain
            .release_image()
            .call("xrReleaseSwapchainImage")?;
        if let Some(d) = session.depth.as_mut() {
            d.swapchain
                .release_image()
                .call("xrReleaseSwapchainImage")?;
        }
        recorded?;
        Ok(image)
    }
}

fn acquire(swapchain: &mut openxr::Swapchain<openxr::Vulkan>) -> Result<usize, XrError> {
    let index = swapchain.acquire_image().call("xrAcquireSwapchainImage")? as usize;
    swapchain
        .wait_image(openxr::Duration::INFINITE)
        .call("xrWaitSwapchainImage")?;
    Ok(index)
}
