//! Paints headset panels into textures: one sRGB texture and one `egui_wgpu::Renderer` per
//! [`PanelKind`] (each panel's egui context has its own font atlas and texture ids), so a
//! renderer can draw each texture on a world-space quad.

use orcestra_render::RgbaImage;

use crate::{PanelKind, PanelOutput};

/// Format of the panel textures: sampled as sRGB, they give linear colours to a shader.
pub const PANEL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Why a panel texture could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum PainterError {
    /// Reading the texture back failed.
    #[error("reading the panel texture back")]
    Readback(#[source] orcestra_render::RenderError),
}

struct Target {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    egui: egui_wgpu::Renderer,
}

/// The panel textures and their egui renderers.
pub struct PanelPainter {
    targets: [Target; 4],
}

impl std::fmt::Debug for PanelPainter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PanelPainter").finish_non_exhaustive()
    }
}

impl PanelPainter {
    /// Creates a texture ([`PanelKind::size_px`], [`PANEL_FORMAT`]) and an egui renderer per
    /// panel.
    pub fn new(device: &wgpu::Device) -> PanelPainter {
        PanelPainter {
            targets: PanelKind::ALL.map(|kind| {
                let [width, height] = kind.size_px();
                let texture = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("orcestra panel"),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: PANEL_FORMAT,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::COPY_SRC,
                    view_formats: &[],
                });
                let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
                let egui = egui_wgpu::Renderer::new(
                    device,
                    PANEL_FORMAT,
                    egui_wgpu::RendererOptions {
                        msaa_samples: 1,
                        depth_stencil_format: None,
                        dithering: true,
                        predictable_texture_filtering: false,
                    },
                );
                Target {
                    texture,
                    view,
                    egui,
                }
            }),
        }
    }

    /// Paints a panel's output into its texture with the caller's `encoder`: uploads egui's
    /// texture changes (buffer uploads that need their own command buffers are submitted on
    /// `queue` at once), clears and draws the primitives, then frees what egui freed.
    pub fn paint(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        output: PanelOutput,
    ) {
        let kind = output.kind;
        let target = &mut self.targets[kind.index()];
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: kind.size_px(),
            pixels_per_point: output.pixels_per_point,
        };
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                target.egui.update_texture(device, queue, *id, delta);
            }
        }
        let extra = target
            .egui
            .update_buffers(device, queue, encoder, &output.primitives, &screen);
        if !extra.is_empty() {
            queue.submit(extra);
        }
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("orcestra panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        target.egui.render(&mut pass, &output.primitives, &screen);
        drop(pass);
        for id in &output.textures_delta.free {
            target.egui.free_texture(id);
        }
        // Applied above: epaint asserts (debug builds) that no delta is dropped unapplied.
        let mut output = output;
        output.textures_delta.clear();
    }

    /// The panel's texture view (sRGB), for drawing it on a quad.
    pub fn texture_view(&self, kind: PanelKind) -> &wgpu::TextureView {
        &self.targets[kind.index()].view
    }

    /// The panel's texture.
    pub fn texture(&self, kind: PanelKind) -> &wgpu::Texture {
        &self.targets[kind.index()].texture
    }

    /// Reads a panel's texture back (sRGB-encoded RGBA8), waiting for the GPU: for tests
    /// and screenshots, not for every frame.
    pub fn read_back(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        kind: PanelKind,
    ) -> Result<RgbaImage, PainterError> {
        let [width, height] = kind.size_px();
        let encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("orcestra panel read-back"),
        });
        orcestra_render::read_texture_layers(
            device,
            queue,
            encoder,
            self.texture(kind),
            (width, height),
            1,
        )
        .map_err(PainterError::Readback)?
        .pop()
        .ok_or(PainterError::Readback(
            orcestra_render::RenderError::Readback("no image".into()),
        ))
    }
}
