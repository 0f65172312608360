//! Offscreen rendering: a draw list and a camera → an image or a PNG file.

use std::path::PathBuf;
use std::time::Instant;

use crate::RenderError;
use crate::camera::{FrameView, ViewCamera};
use crate::draw::DrawList;
use crate::gpu::Gpu;
use crate::image::RgbaImage;
use crate::renderer::{FrameStats, Renderer};
use crate::targets::{FrameTargets, STEREO_LAYERS, StereoTargets};

/// Offscreen colour format (the PNG stores its sRGB bytes as they are).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// MSAA samples offscreen.
pub const OFFSCREEN_SAMPLES: u32 = 4;

/// Most pixels of one offscreen picture (8K UHD, 7680 × 4320): with 4× MSAA colour and
/// depth and the readback that is about 1.2 GB, which software Vulkan still manages.
pub const MAX_OFFSCREEN_PIXELS: u64 = 7680 * 4320;

/// One picture to render and write.
#[derive(Debug, Clone)]
pub struct OffscreenRequest {
    /// What to draw.
    pub draw: DrawList,
    /// From where.
    pub camera: ViewCamera,
    /// Image size `(width, height)`, pixels.
    pub size: (u32, u32),
    /// PNG file to write.
    pub out: PathBuf,
}

/// What a render did.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderStats {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// The adapter that drew it.
    pub adapter: String,
    /// Counts and CPU preparation time.
    pub frame: FrameStats,
    /// Submit → pixels back on the CPU, ms (GPU work plus readback).
    pub gpu_ms: f64,
    /// What the draw list builder worked around.
    pub warnings: Vec<String>,
}

/// Renders `request.draw` from `request.camera` and writes the PNG (a headless device is
/// opened for the call; keep an [`OffscreenRenderer`] to render many pictures).
pub fn render_png(request: &OffscreenRequest) -> Result<RenderStats, RenderError> {
    let mut r = OffscreenRenderer::new()?;
    let (image, stats) = r.render(&request.draw, &request.camera, request.size)?;
    image.save_png(&request.out)?;
    tracing::info!(out = %request.out.display(), width = stats.width, height = stats.height, "preview written");
    Ok(stats)
}

struct Sized {
    size: (u32, u32),
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    targets: FrameTargets,
    readback: wgpu::Buffer,
    padded_row: u32,
}

/// The stereo counterpart of [`Sized`]: a 2-layer colour array and its readback.
struct StereoSized {
    size: (u32, u32),
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    targets: StereoTargets,
    readback: wgpu::Buffer,
    padded_row: u32,
}

/// A headless device with a renderer and reusable offscreen targets; a multiview renderer
/// for stereo pictures is made on first use.
pub struct OffscreenRenderer {
    gpu: Gpu,
    renderer: Renderer,
    sized: Option<Sized>,
    stereo: Option<Renderer>,
    stereo_sized: Option<StereoSized>,
}

impl std::fmt::Debug for OffscreenRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OffscreenRenderer")
            .field("adapter", &self.gpu.adapter_description())
            .finish_non_exhaustive()
    }
}

impl OffscreenRenderer {
    /// Opens a headless device ([`Gpu::headless`]) with MSAA 4×.
    pub fn new() -> Result<Self, RenderError> {
        Self::with_gpu(Gpu::headless()?, OFFSCREEN_SAMPLES)
    }

    /// Uses an existing device.
    pub fn with_gpu(gpu: Gpu, sample_count: u32) -> Result<Self, RenderError> {
        let renderer = Renderer::new(&gpu.device, &gpu.queue, OFFSCREEN_FORMAT, sample_count);
        Ok(OffscreenRenderer {
            gpu,
            renderer,
            sized: None,
            stereo: None,
            stereo_sized: None,
        })
    }

    /// The device.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// The renderer (e.g. to change its lighting).
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// The multiview renderer of [`OffscreenRenderer::render_stereo_views`] (made on first
    /// use, same sample count; e.g. to set panel textures); fails where the device has no
    /// multiview.
    pub fn stereo_renderer_mut(&mut self) -> Result<&mut Renderer, RenderError> {
        if self.stereo.is_none() {
            let r = Renderer::new_multiview(
                &self.gpu.device,
                &self.gpu.queue,
                OFFSCREEN_FORMAT,
                self.renderer.sample_count(),
            )?;
            self.stereo = Some(r);
        }
        self.stereo
            .as_mut()
            .ok_or_else(|| RenderError::Readback("no stereo renderer".into()))
    }

    /// Renders both eyes (`views[0]` left) in one multiview pass into a 2-layer target and
    /// reads each layer back: `[left, right]`, each `size`.
    pub fn render_stereo_views(
        &mut self,
        draw: &DrawList,
        views: [&FrameView; 2],
        size: (u32, u32),
    ) -> Result<([RgbaImage; 2], RenderStats), RenderError> {
        self.check_size(size)?;
        self.stereo_renderer_mut()?;
        self.ensure_stereo_size(size);
        let (Some(s), Some(renderer)) = (self.stereo_sized.as_ref(), self.stereo.as_mut()) else {
            return Err(RenderError::Readback("no stereo target".into()));
        };
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("orcestra offscreen stereo"),
            });
        let frame =
            renderer.render_stereo(&mut encoder, &s.targets.target(&s.view), views, draw)?;
        let start = Instant::now();
        let mut layers = read_layers(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            &s.texture,
            &s.readback,
            s.padded_row,
            size,
            STEREO_LAYERS,
        )?
        .into_iter();
        let (Some(left), Some(right)) = (layers.next(), layers.next()) else {
            return Err(RenderError::Readback("missing stereo layer".into()));
        };
        let stats = RenderStats {
            width: size.0,
            height: size.1,
            adapter: self.gpu.adapter_description(),
            frame,
            gpu_ms: start.elapsed().as_secs_f64() * 1e3,
            warnings: draw.warnings.clone(),
        };
        Ok(([left, right], stats))
    }

    fn ensure_stereo_size(&mut self, size: (u32, u32)) {
        if self.stereo_sized.as_ref().is_some_and(|s| s.size == size) {
            return;
        }
        let device = &self.gpu.device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("orcestra offscreen stereo colour"),
            size: wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: STEREO_LAYERS,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = StereoTargets::array_view(&texture);
        let targets =
            StereoTargets::new(device, OFFSCREEN_FORMAT, self.renderer.sample_count(), size);
        let (readback, padded_row) = readback_buffer(device, size, STEREO_LAYERS);
        self.stereo_sized = Some(StereoSized {
            size,
            texture,
            view,
            targets,
            readback,
            padded_row,
        });
    }

    /// Renders and reads the image back.
    pub fn render(
        &mut self,
        draw: &DrawList,
        camera: &ViewCamera,
        size: (u32, u32),
    ) -> Result<(RgbaImage, RenderStats), RenderError> {
        self.check_size(size)?;
        let view = camera.frame(size)?;
        self.render_view(draw, &view, size)
    }

    fn check_size(&self, size: (u32, u32)) -> Result<(), RenderError> {
        let max = self.gpu.max_texture_side();
        if size.0 == 0
            || size.1 == 0
            || size.0 > max
            || size.1 > max
            || u64::from(size.0) * u64::from(size.1) > MAX_OFFSCREEN_PIXELS
        {
            return Err(RenderError::InvalidSize {
                width: size.0,
                height: size.1,
                max,
            });
        }
        Ok(())
    }

    /// Renders with explicit matrices and reads the image back.
    pub fn render_view(
        &mut self,
        draw: &DrawList,
        view: &FrameView,
        size: (u32, u32),
    ) -> Result<(RgbaImage, RenderStats), RenderError> {
        self.check_size(size)?;
        self.ensure_size(size);
        let Some(s) = self.sized.as_ref() else {
            return Err(RenderError::Readback("no offscreen target".into()));
        };
        let device = &self.gpu.device;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("orcestra offscreen"),
        });
        let frame = self
            .renderer
            .render(&mut encoder, &s.targets.target(&s.view), view, draw)?;
        let start = Instant::now();
        let image = read_layers(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            &s.texture,
            &s.readback,
            s.padded_row,
            size,
            1,
        )?
        .pop()
        .ok_or_else(|| RenderError::Readback("no image".into()))?;
        let gpu_ms = start.elapsed().as_secs_f64() * 1e3;
        let stats = RenderStats {
            width: size.0,
            height: size.1,
            adapter: self.gpu.adapter_description(),
            frame,
            gpu_ms,
            warnings: draw.warnings.clone(),
        };
        Ok((image, stats))
    }

    fn ensure_size(&mut self, size: (u32, u32)) {
        if self.sized.as_ref().is_some_and(|s| s.size == size) {
            return;
        }
        let device = &self.gpu.device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("orcestra offscreen colour"),
            size: wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let targets =
            FrameTargets::new(device, OFFSCREEN_FORMAT, self.renderer.sample_count(), size);
        let (readback, padded_row) = readback_buffer(device, size, 1);
        self.sized = Some(Sized {
            size,
            texture,
            view,
            targets,
            readback,
            padded_row,
        });
    }
}

/// A mappable buffer for `layers` RGBA8 images of `size`, and its padded row length.
fn readback_buffer(device: &wgpu::Device, size: (u32, u32), layers: u32) -> (wgpu::Buffer, u32) {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let padded_row = (size.0 * 4).div_ceil(align) * align;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("orcestra readback"),
        size: u64::from(padded_row) * u64::from(size.1) * u64::from(layers),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    (buffer, padded_row)
}

/// Reads the first `layers` array layers of an RGBA8 `texture` (`COPY_SRC`) back: the copy
/// is appended to `encoder`, which is submitted, and the call waits. One image per layer,
/// rows top to bottom — how offscreen renders, the headset's eye images and panel textures
/// are read back.
pub fn read_texture_layers(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    encoder: wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    size: (u32, u32),
    layers: u32,
) -> Result<Vec<RgbaImage>, RenderError> {
    let (readback, padded_row) = readback_buffer(device, size, layers);
    read_layers(
        device, queue, encoder, texture, &readback, padded_row, size, layers,
    )
}

/// Copies the first `layers` array layers of `texture` into `readback`, submits `encoder`
/// and waits: one image per layer.
#[allow(clippy::too_many_arguments)]
fn read_layers(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    readback: &wgpu::Buffer,
    padded_row: u32,
    size: (u32, u32),
    layers: u32,
) -> Result<Vec<RgbaImage>, RenderError> {
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row),
                rows_per_image: Some(size.1),
            },
        },
        wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: layers,
        },
    );
    queue.submit(Some(encoder.finish()));
    let (tx, rx) = std::sync::mpsc::channel();
    readback.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut images = Vec::with_capacity(layers as usize);
    {
        let mapped = readback
            .get_mapped_range(..)
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let row = (size.0 * 4) as usize;
        let image_bytes = padded_row as usize * size.1 as usize;
        for layer in 0..layers as usize {
            let mut data = Vec::with_capacity(row * size.1 as usize);
            for y in 0..size.1 as usize {
                let at = layer * image_bytes + y * padded_row as usize;
                data.extend_from_slice(&mapped[at..at + row]);
            }
            images.push(RgbaImage {
                width: size.0,
                height: size.1,
                data,
            });
        }
    }
    readback.unmap();
    Ok(images)
}
