//! The GPU side of world-space panels: the per-id textures, the quads of a frame and
//! their draw calls (the geometry convention lives in [`crate::panels`]).

use std::collections::HashMap;
use std::ops::Range;

use nalgebra::Point3;

use super::Renderer;
use crate::RenderError;
use crate::draw::DrawList;
use crate::panels::{PanelId, PanelQuad};
use crate::pipelines::{PanelVertex, Pipelines};

/// Panel textures, the frame's panel vertices and which texture draws which range.
pub(super) struct PanelPass {
    sampler: wgpu::Sampler,
    textures: HashMap<PanelId, wgpu::BindGroup>,
    vertices: wgpu::Buffer,
    capacity: usize,
    draws: Vec<(PanelId, Range<u32>)>,
    scratch: Vec<PanelVertex>,
}

fn vertex_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("orcestra panels"),
        size: (capacity * std::mem::size_of::<PanelVertex>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Two triangles of a panel, corners with their texture coordinates.
fn quad_vertices(panel: &PanelQuad) -> [PanelVertex; 6] {
    let [tl, tr, br, bl] = panel.corners_world().map(|(p, uv)| PanelVertex {
        position: [p.x as f32, p.y as f32, p.z as f32],
        uv: [uv[0] as f32, uv[1] as f32],
    });
    [tl, bl, br, tl, br, tr]
}

impl PanelPass {
    pub(super) fn new(device: &wgpu::Device) -> Self {
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("orcestra panel sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        PanelPass {
            sampler,
            textures: HashMap::new(),
            vertices: vertex_buffer(device, 64),
            capacity: 64,
            draws: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Packs and uploads the frame's drawable panels (valid, texture set), far to near from
    /// `eye`; returns how many.
    pub(super) fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draw: &DrawList,
        eye: Point3<f32>,
    ) -> usize {
        let eye = eye.cast::<f64>();
        let mut panels: Vec<(f64, &PanelQuad)> = draw
            .panels
            .iter()
            .filter(|p| p.is_valid() && self.textures.contains_key(&p.id))
            .map(|p| {
                let centre = Point3::from(p.world_from_panel.translation.vector);
                ((centre - eye).norm_squared(), p)
            })
            .collect();
        panels.sort_by(|a, b| b.0.total_cmp(&a.0));
        self.scratch.clear();
        self.draws.clear();
        for (_, p) in &panels {
            let at = self.scratch.len() as u32;
            self.scratch.extend(quad_vertices(p));
            self.draws.push((p.id, at..at + 6));
        }
        if self.scratch.len() > self.capacity {
            self.capacity = self.scratch.len().next_power_of_two();
            self.vertices = vertex_buffer(device, self.capacity);
        }
        if !self.scratch.is_empty() {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&self.scratch));
        }
        self.draws.len()
    }

    /// Draws the prepared panels (binds the panel pipeline; the caller rebinds its own).
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pipelines: &Pipelines) {
        if self.draws.is_empty() {
            return;
        }
        pass.set_pipeline(&pipelines.panel);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        for (id, range) in &self.draws {
            // A texture removed between prepare and encode is skipped.
            if let Some(group) = self.textures.get(id) {
                pass.set_bind_group(1, group, &[]);
                pass.draw(range.clone(), 0..1);
            }
        }
    }
}

impl Renderer {
    /// Shows `view` on every panel with this `id` from the next prepared frame on (replacing
    /// any texture set before). The view must be a single-sample 2-D view of a texture with
    /// `TEXTURE_BINDING` usage and a filterable float format — normally `Rgba8UnormSrgb`,
    /// filled by an egui painter; colours are read as premultiplied alpha.
    pub fn set_panel_texture(
        &mut self,
        id: PanelId,
        view: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let texture = view.texture();
        if !texture
            .usage()
            .contains(wgpu::TextureUsages::TEXTURE_BINDING)
        {
            return Err(RenderError::PanelTexture(format!(
                "panel {}: the texture lacks TEXTURE_BINDING usage ({:?})",
                id.0,
                texture.usage()
            )));
        }
        if texture.sample_count() != 1 || texture.dimension() != wgpu::TextureDimension::D2 {
            return Err(RenderError::PanelTexture(format!(
                "panel {}: needs a single-sample 2-D texture ({} samples, {:?})",
                id.0,
                texture.sample_count(),
                texture.dimension()
            )));
        }
        let sample = texture
            .format()
            .sample_type(None, Some(self.device.features()));
        if sample != Some(wgpu::TextureSampleType::Float { filterable: true }) {
            return Err(RenderError::PanelTexture(format!(
                "panel {}: format {:?} is not a filterable float format (use Rgba8UnormSrgb)",
                id.0,
                texture.format()
            )));
        }
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("orcestra panel texture"),
            layout: &self.pipelines.panel_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.panels.sampler),
                },
            ],
        });
        self.panels.textures.insert(id, group);
        Ok(())
    }

    /// Forgets the texture of `id` (its panels are no longer drawn); whether one was set.
    pub fn remove_panel_texture(&mut self, id: PanelId) -> bool {
        self.panels.textures.remove(&id).is_some()
    }

    /// Whether a texture is set for `id`.
    pub fn has_panel_texture(&self, id: PanelId) -> bool {
        self.panels.textures.contains_key(&id)
    }
}
