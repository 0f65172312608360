//! The window's GPU side: surface, the orcestra renderer, egui's renderer, and screenshots
//! (the frame rendered into a texture and read back).

use std::sync::Arc;

use orcestra_render::{DrawList, FrameTargets, FrameView, Renderer, RgbaImage};
use winit::window::Window;

use crate::DesktopError;

/// MSAA samples of the 3-D view.
pub const SAMPLES: u32 = 4;

/// egui's paint data for one frame.
pub struct EguiFrame {
    /// Tessellated primitives.
    pub jobs: Vec<egui::ClippedPrimitive>,
    /// Texture changes.
    pub textures: egui::TexturesDelta,
    /// Points → pixels.
    pub pixels_per_point: f32,
}

/// Surface, device and renderers of the window.
pub struct Gfx {
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    targets: FrameTargets,
    egui: egui_wgpu::Renderer,
    adapter: String,
}

impl Gfx {
    /// Opens the GPU for a window.
    pub fn new(window: Arc<Window>) -> Result<Gfx, DesktopError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| DesktopError::Gpu(format!("surface: {e}")))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            apply_limit_buckets: false,
        }))
        .map_err(|e| {
            DesktopError::Gpu(format!(
                "no adapter: {e}; install mesa-vulkan-drivers libvulkan1"
            ))
        })?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("orcestra desktop"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| DesktopError::Gpu(format!("device: {e}")))?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&adapter);
        // egui wants a non-sRGB target; the orcestra renderer encodes sRGB itself there.
        // Screenshots read 8-bit RGBA/BGRA back: take one of those (10-bit or float surfaces
        // only when nothing else is offered).
        let eight_bit = [
            wgpu::TextureFormat::Bgra8Unorm,
            wgpu::TextureFormat::Rgba8Unorm,
        ];
        let format = eight_bit
            .into_iter()
            .find(|f| caps.formats.contains(f))
            .or_else(|| caps.formats.iter().copied().find(|f| !f.is_srgb()))
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| DesktopError::Gpu("the surface supports no format".into()))?;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: Default::default(),
        };
        surface.configure(&device, &config);
        let renderer = Renderer::new(&device, &queue, format, SAMPLES);
        let targets = FrameTargets::new(&device, format, SAMPLES, (config.width, config.height));
        let egui = egui_wgpu::Renderer::new(
            &device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: true,
                predictable_texture_filtering: false,
            },
        );
        tracing::info!(adapter = %info.name, ?format, "desktop window GPU");
        Ok(Gfx {
            surface,
            device,
            queue,
            config,
            renderer,
            targets,
            egui,
            adapter: format!("{} ({:?})", info.name, info.backend),
        })
    }

    /// The adapter's name.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Max texture side (for egui).
    pub fn max_texture_side(&self) -> usize {
        self.device.limits().max_texture_dimension_2d as usize
    }

    /// Current size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Follows the window size.
    pub fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.device, &self.config);
        self.targets.resize(&self.device, (width, height));
    }

    fn encode(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        frame: &FrameView,
        draw: &DrawList,
        egui: &mut EguiFrame,
    ) -> Result<(), DesktopError> {
        self.renderer
            .render(encoder, &self.targets.target(view), frame, draw)
            .map_err(|e| DesktopError::Gpu(e.to_string()))?;
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: egui.pixels_per_point,
        };
        for (id, deltas) in egui.textures.set.drain() {
            for delta in &deltas {
                self.egui
                    .update_texture(&self.device, &self.queue, id, delta);
            }
        }
        let extra =
            self.egui
                .update_buffers(&self.device, &self.queue, encoder, &egui.jobs, &screen);
        if !extra.is_empty() {
            self.queue.submit(extra);
        }
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        self.egui.render(&mut pass, &egui.jobs, &screen);
        drop(pass);
        Ok(())
    }

    /// A frame that is not drawn still uploads and frees egui's textures exactly once (the
    /// font atlas arrives in one frame's delta only).
    fn upload_only(&mut self, egui: &mut EguiFrame) {
        for (id, deltas) in egui.textures.set.drain() {
            for delta in &deltas {
                self.egui
                    .update_texture(&self.device, &self.queue, id, delta);
            }
        }
        self.free(egui);
    }

    fn free(&mut self, egui: &mut EguiFrame) {
        for id in egui.textures.free.drain() {
            self.egui.free_texture(&id);
        }
    }

    /// Draws a frame into the window.
    pub fn present(
        &mut self,
        frame: &FrameView,
        draw: &DrawList,
        egui: &mut EguiFrame,
    ) -> Result<(), DesktopError> {
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                self.upload_only(egui);
                return Ok(());
            }
            // Occluded, minimised, timed out: nothing to draw into this frame.
            _ => {
                self.upload_only(egui);
                return Ok(());
            }
        };
        let view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        self.encode(&mut encoder, &view, frame, draw, egui)?;
        self.queue.submit(Some(encoder.finish()));
        self.queue.present(texture);
        self.free(egui);
        Ok(())
    }

    /// Draws the same frame into a texture and reads it back: the screenshot.
    pub fn offscreen(
        &mut self,
        frame: &FrameView,
        draw: &DrawList,
        egui: &mut EguiFrame,
    ) -> Result<RgbaImage, DesktopError> {
        let size = self.size();
        let image = self.capture(size, |gfx, encoder, view| {
            gfx.encode(encoder, view, frame, draw, egui)
        });
        self.free(egui);
        image
    }

    /// The 3-D view alone (no panels) at `size` pixels, which need not be the window's: what
    /// the language path sends to the gateway, rendered at the size the VLM takes so that
    /// nothing is resampled on the way.
    pub fn view_image(
        &mut self,
        frame: &FrameView,
        draw: &DrawList,
        size: (u32, u32),
    ) -> Result<RgbaImage, DesktopError> {
        let targets = FrameTargets::new(&self.device, self.config.format, SAMPLES, size);
        self.capture(size, |gfx, encoder, view| {
            gfx.renderer
                .render(encoder, &targets.target(view), frame, draw)
                .map(|_| ())
                .map_err(|e| DesktopError::Gpu(e.to_string()))
        })
    }

    /// Records `record` into a fresh texture of `size` and reads the pixels back (RGBA).
    fn capture(
        &mut self,
        (w, h): (u32, u32),
        record: impl FnOnce(
            &mut Self,
            &mut wgpu::CommandEncoder,
            &wgpu::TextureView,
        ) -> Result<(), DesktopError>,
    ) -> Result<RgbaImage, DesktopError> {
        use wgpu::TextureFormat as F;
        if !matches!(
            self.config.format,
            F::Bgra8Unorm | F::Bgra8UnormSrgb | F::Rgba8Unorm | F::Rgba8UnormSrgb
        ) {
            return Err(DesktopError::Gpu(format!(
                "screenshots need an 8-bit surface format, the window has {:?}",
                self.config.format
            )));
        }
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("screenshot"),
            size: wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: self.config.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let row = (w * 4).div_ceil(align) * align;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("screenshot readback"),
            size: u64::from(row) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("screenshot"),
            });
        record(self, &mut encoder, &view)?;
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit(Some(encoder.finish()));
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| DesktopError::Gpu(e.to_string()))?;
        rx.recv()
            .map_err(|e| DesktopError::Gpu(e.to_string()))?
            .map_err(|e| DesktopError::Gpu(e.to_string()))?;
        let bgra = matches!(
            self.config.format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let mut data = Vec::with_capacity((w * h * 4) as usize);
        {
            let mapped = buffer
                .get_mapped_range(..)
                .map_err(|e| DesktopError::Gpu(e.to_string()))?;
            for y in 0..h as usize {
                let line = &mapped[y * row as usize..y * row as usize + (w * 4) as usize];
                for px in line.chunks_exact(4) {
                    if bgra {
                        data.extend_from_slice(&[px[2], px[1], px[0], 255]);
                    } else {
                        data.extend_from_slice(&[px[0], px[1], px[2], 255]);
                    }
                }
            }
        }
        buffer.unmap();
        Ok(RgbaImage {
            width: w,
            height: h,
            data,
        })
    }
}
