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

/// Array layers of a stereo target: layer 0 the left eye, layer 1 the right eye.
pub const STEREO_LAYERS: u32 = 2;

/// What one stereo frame is drawn into, every view a `D2Array` view of [`STEREO_LAYERS`]
/// layers (layer 0 left eye, 1 right eye). With `sample_count > 1` the renderer draws into
/// `msaa_color` and resolves into `color`; with 1 it draws into `color` directly.
#[derive(Debug, Clone, Copy)]
pub struct StereoTarget<'a> {
    /// Final, single-sample colour (the OpenXR swapchain image, `array_size: 2`, viewed with
    /// [`StereoTargets::array_view`]).
    pub color: &'a wgpu::TextureView,
    /// Multisampled colour array (`None` when not multisampling).
    pub msaa_color: Option<&'a wgpu::TextureView>,
    /// Depth array ([`DEPTH_FORMAT`], the renderer's sample count): the renderer's own, or a
    /// depth swapchain image of the XR runtime.
    pub depth: &'a wgpu::TextureView,
    /// Keep the depth after the pass (an XR depth layer the compositor reads); `false`
    /// discards it.
    pub store_depth: bool,
    /// Size of one layer in pixels.
    pub size: (u32, u32),
}

/// Owns the 2-layer multisampled colour and depth arrays of a stereo target; the final
/// colour (and optionally the depth) comes from the caller per frame.
#[derive(Debug)]
pub struct StereoTargets {
    msaa: Option<(wgpu::Texture, wgpu::TextureView)>,
    depth: (wgpu::Texture, wgpu::TextureView),
    format: wgpu::TextureFormat,
    sample_count: u32,
    size: (u32, u32),
}

impl StereoTargets {
    /// Attachments for a `size`-per-eye target of `format` at `sample_count` samples (the
    /// device needs `MULTISAMPLE_ARRAY` when `sample_count > 1`, see
    /// [`crate::stereo_features`]). Neither is read after the pass
    /// (the MSAA colour is resolved and discarded, the depth discarded).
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
                    depth_or_array_layers: STEREO_LAYERS,
                },
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format: fmt,
                // Not TRANSIENT_ATTACHMENT: wgpu 30 allows that on single-layer textures only.
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let v = Self::array_view(&t);
            (t, v)
        };
        let msaa = (sample_count > 1).then(|| make("orcestra stereo msaa colour", format));
        let depth = make("orcestra stereo depth", DEPTH_FORMAT);
        StereoTargets {
            msaa,
            depth,
            format,
            sample_count,
            size,
        }
    }

    /// The `D2Array` view of both layers of a 2-layer texture, as every stereo attachment
    /// must be viewed (the swapchain image included).
    pub fn array_view(texture: &wgpu::Texture) -> wgpu::TextureView {
        texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("orcestra stereo layers"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            base_array_layer: 0,
            array_layer_count: Some(STEREO_LAYERS),
            ..Default::default()
        })
    }

    /// Recreates the attachments if `size` differs from the current one.
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) {
        let size = (size.0.max(1), size.1.max(1));
        if size != self.size {
            *self = StereoTargets::new(device, self.format, self.sample_count, size);
        }
    }

    /// Current size of one layer.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The target for a 2-layer colour array view of this size, with the own depth
    /// (discarded after the pass).
    pub fn target<'a>(&'a self, color: &'a wgpu::TextureView) -> StereoTarget<'a> {
        StereoTarget {
            color,
            msaa_color: self.msaa.as_ref().map(|(_, v)| v),
            depth: &self.depth.1,
            store_depth: false,
            size: self.size,
        }
    }

    /// The target with an external depth array (an XR depth swapchain image: 2 layers,
    /// [`DEPTH_FORMAT`], the renderer's sample count — so single-sample renderers only,
    /// since runtimes hand out single-sample depth), kept after the pass.
    pub fn target_with_depth<'a>(
        &'a self,
        color: &'a wgpu::TextureView,
        depth: &'a wgpu::TextureView,
    ) -> StereoTarget<'a> {
        StereoTarget {
            depth,
            store_depth: true,
            ..self.target(color)
        }
    }
}
