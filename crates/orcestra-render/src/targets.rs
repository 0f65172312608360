//! Render targets: the caller's colour view plus the multisampled colour and depth
//! attachments the renderer draws into.

/// Depth format of every orcestra render pass.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What one frame is drawn into. With `sample_count > 1` the renderer draws into
/// `msaa_color` and resolves into `color`; with 1 it draws into `color` directly.
#[derive(Debug, Clone, Copy)]
pub struct RenderTarget<'a> {
    /// The final, single-sample colour view (a swapchain image, an offscreen texture, one
    /// eye of an OpenXR swapchain).
    pub color: &'a wgpu::TextureView,
    /// Multisampled colour view of the same size and format (`None` when not multisampling).
    pub msaa_color: Option<&'a wgpu::TextureView>,
    /// Depth view ([`DEPTH_FORMAT`], the renderer's sample count).
    pub depth: &'a wgpu::TextureView,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// Owns the multisampled colour and the depth attachments for one target size; recreate it
/// (or call [`FrameTargets::resize`]) when the window or swapchain size changes.
#[derive(Debug)]
pub struct FrameTargets {
    msaa: Option<(wgpu::Texture, wgpu::TextureView)>,
    depth: (wgpu::Texture, wgpu::TextureView),
    format: wgpu::TextureFormat,
    sample_count: u32,
    size: (u32, u32),
}

impl FrameTargets {
    /// Attachments for a `size` target of `format` at `sample_count` samples.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        size: (u32, u32),
    ) -> Self {
        let size = (size.0.max(1), size.1.max(1));
        let make = |label: &str, fmt: wgpu::TextureFormat| {
            let t = device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format: fmt,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let v = t.create_view(&wgpu::TextureViewDescriptor::default());
            (t, v)
        };
        let msaa = (sample_count > 1).then(|| make("orcestra msaa colour", format));
        let depth = make("orcestra depth", DEPTH_FORMAT);
        FrameTargets {
            msaa,
            depth,
            format,
            sample_count,
            size,
        }
    }

    /// Recreates the attachments if `size` differs from the current one.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        let size = (size.0.max(1), size.1.max(1));
        if size != self.size {
            *self = FrameTargets::new(device, self.format, self.sample_count, size);
        }
    }

    /// Current size.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The target for a colour view of this size.
    pub fn target<'a>(&'a self, color: &'a wgpu::TextureView) -> RenderTarget<'a> {
        RenderTarget {
            color,
            msaa_color: self.msaa.as_ref().map(|(_, v)| v),
            depth: &self.depth.1,
            size: self.size,
        }
    }
}
