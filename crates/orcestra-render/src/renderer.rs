//! [`Renderer`]: draws a [`DrawList`] into any target view with a given view and projection.
//!
//! The renderer never creates a device: it takes the caller's `wgpu::Device` and
//! `wgpu::Queue` (a headless one from [`crate::gpu`], a window's, or one wgpu wraps around
//! the Vulkan device an OpenXR runtime created), so a stereo swapchain can be a target.
//!
//! Two kinds, fixed at construction: [`Renderer::new`] draws one view into a
//! [`RenderTarget`]; [`Renderer::new_multiview`] draws both eyes in one multiview pass into a
//! 2-layer [`crate::StereoTarget`] ([`Renderer::prepare_stereo`], [`Renderer::encode_stereo`],
//! in `stereo.rs`). Both draw the same draw list the same way, world-space panels included
//! (`panel_pass.rs`); only the image-space overlay boxes are mono-only.

mod panel_pass;
mod stereo;

pub(crate) use stereo::check_stereo_device;
pub use stereo::stereo_features;

use std::collections::HashMap;
use std::num::NonZeroU32;
use std::ops::Range;
use std::time::Instant;

use nalgebra::{Matrix3, Point3, Vector3};
use wgpu::util::DeviceExt;

use crate::RenderError;
use crate::camera::FrameView;
use crate::draw::{DrawItem, DrawList, MeshRef};
use crate::mesh::{CpuMesh, MeshId, Primitive};
use crate::pipelines::{GlobalsRaw, InstanceRaw, OverlayVertex, Pipelines};
use crate::targets::RenderTarget;

/// Frames a loaded mesh may go unused before its GPU buffers are dropped.
const MESH_EVICT_FRAMES: u64 = 600;

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    last_used: u64,
}

impl GpuMesh {
    fn upload(device: &wgpu::Device, mesh: &CpuMesh, frame: u64) -> Self {
        GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&mesh.name),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&mesh.name),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: mesh.indices.len() as u32,
            last_used: frame,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Primitive(Primitive),
    Mesh(MeshId),
}

#[derive(Debug, Clone)]
struct Batch {
    slot: Slot,
    instances: Range<u32>,
    translucent: bool,
}

/// Counts and CPU time of one prepared frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameStats {
    /// Mesh instances drawn.
    pub instances: usize,
    /// Of which translucent.
    pub translucent: usize,
    /// Draw calls issued.
    pub draw_calls: usize,
    /// Triangles submitted.
    pub triangles: u64,
    /// World-space panels drawn (those with a texture set).
    pub panels: usize,
    /// CPU time to sort, pack and upload the frame's data, ms.
    pub prepare_ms: f64,
}

/// Lighting of every frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Direction towards the sun, world (normalised when used).
    pub sun_direction_world: Vector3<f32>,
    /// Ambient strength.
    pub ambient: f32,
    /// Diffuse strength.
    pub diffuse: f32,
    /// Specular strength.
    pub specular: f32,
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting {
            sun_direction_world: Vector3::new(-0.35, -0.5, 0.8),
            ambient: 0.45,
            diffuse: 0.6,
            specular: 0.12,
        }
    }
}

/// Draws draw lists with the caller's device.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    sample_count: u32,
    /// `None`: one view; `Some(0b11)`: both eyes in one multiview pass.
    multiview_mask: Option<NonZeroU32>,
    pipelines: Pipelines,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    primitives: HashMap<Primitive, GpuMesh>,
    meshes: HashMap<MeshId, GpuMesh>,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    overlay: wgpu::Buffer,
    overlay_capacity: usize,
    overlay_vertices: u32,
    panels: panel_pass::PanelPass,
    batches: Vec<Batch>,
    scratch: Vec<InstanceRaw>,
    clear: wgpu::Color,
    frame: u64,
    /// Lighting used by the next frames.
    pub lighting: Lighting,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("format", &self.format)
            .field("sample_count", &self.sample_count)
            .field("multiview_mask", &self.multiview_mask)
            .field("meshes", &self.meshes.len())
            .finish_non_exhaustive()
    }
}

fn instance_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("orcestra instances"),
        size: (capacity * std::mem::size_of::<InstanceRaw>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn overlay_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("orcestra overlay"),
        size: (capacity * std::mem::size_of::<OverlayVertex>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl Renderer {
    /// A renderer drawing into targets of `color_format` with `sample_count` samples (4 for
    /// MSAA 4×, 1 for none). Any format works: for a non-sRGB one the shaders encode sRGB.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        Self::build(device, queue, color_format, sample_count, None)
    }

    fn build(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
        multiview_mask: Option<NonZeroU32>,
    ) -> Self {
        let pipelines = Pipelines::new(device, color_format, sample_count, multiview_mask);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("orcestra globals"),
            size: std::mem::size_of::<GlobalsRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("orcestra globals"),
            layout: &pipelines.globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let primitives = Primitive::ALL
            .into_iter()
            .map(|p| (p, GpuMesh::upload(device, &p.mesh(), 0)))
            .collect();
        Renderer {
            device: device.clone(),
            queue: queue.clone(),
            format: color_format,
            sample_count,
            multiview_mask,
            panels: panel_pass::PanelPass::new(device),
            pipelines,
            globals,
            bind_group,
            primitives,
            meshes: HashMap::new(),
            instances: instance_buffer(device, 1024),
            instance_capacity: 1024,
            overlay: overlay_buffer(device, 256),
            overlay_capacity: 256,
            overlay_vertices: 0,
            batches: Vec::new(),
            scratch: Vec::new(),
            clear: wgpu::Color::BLACK,
            frame: 0,
            lighting: Lighting::default(),
        }
    }

    /// The colour format targets must have.
    pub fn color_format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Samples per pixel targets must have.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Views drawn per pass: 1, or 2 for a multiview (stereo) renderer.
    pub fn view_count(&self) -> u32 {
        self.multiview_mask.map_or(1, |m| m.get().count_ones())
    }

    /// Number of file meshes held on the GPU.
    pub fn cached_meshes(&self) -> usize {
        self.meshes.len()
    }

    /// Prepares and encodes one frame: [`Renderer::prepare`] then [`Renderer::encode`].
    pub fn render(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &RenderTarget<'_>,
        view: &FrameView,
        draw: &DrawList,
    ) -> Result<FrameStats, RenderError> {
        let stats = self.prepare(target.size, view, draw);
        self.encode(encoder, target)?;
        Ok(stats)
    }

    /// Sorts the draw list (opaque by mesh, translucent back to front), packs instances,
    /// panel and overlay vertices and uploads them with the queue. CPU work only; nothing is
    /// drawn. On a multiview renderer both eyes get `view` and the overlay boxes are left
    /// out, as in [`Renderer::prepare_stereo`].
    pub fn prepare(&mut self, size: (u32, u32), view: &FrameView, draw: &DrawList) -> FrameStats {
        let head_locked = self.multiview_mask.is_none();
        self.prepare_views(size, [view, view], draw, head_locked)
    }

    /// [`Renderer::prepare`] for `views` (the same one twice for mono); sorting uses the
    /// midpoint of the eyes; `head_locked` adds the image-space overlay boxes.
    fn prepare_views(
        &mut self,
        size: (u32, u32),
        views: [&FrameView; 2],
        draw: &DrawList,
        head_locked: bool,
    ) -> FrameStats {
        let start = Instant::now();
        self.frame += 1;
        let eyes = views.map(FrameView::eye_world);
        let eye = Point3::from((eyes[0].coords + eyes[1].coords) * 0.5);
        self.write_globals(views, eyes);
        let bg = draw.background;
        // The clear colour is written as is: on a non-sRGB target it must be encoded like
        // everything the shaders write, or the background comes out darker than offscreen.
        let encode = |c: f32| {
            if self.format.is_srgb() {
                c
            } else {
                crate::draw::linear_to_srgb(c)
            }
        };
        self.clear = wgpu::Color {
            r: f64::from(encode(bg[0])),
            g: f64::from(encode(bg[1])),
            b: f64::from(encode(bg[2])),
            a: f64::from(bg[3]),
        };

        // Upload meshes seen for the first time.
        for item in &draw.items {
            if let MeshRef::Mesh(m) = &item.mesh {
                let frame = self.frame;
                self.meshes
                    .entry(m.id)
                    .and_modify(|g| g.last_used = frame)
                    .or_insert_with(|| GpuMesh::upload(&self.device, m, frame));
            }
        }
        let frame = self.frame;
        self.meshes
            .retain(|_, g| frame.saturating_sub(g.last_used) < MESH_EVICT_FRAMES);

        // Order: opaque grouped by mesh, then translucent far to near.
        let valid = |i: &&DrawItem| i.world_from_mesh.iter().all(|v| v.is_finite());
        let mut opaque: Vec<&DrawItem> = draw
            .items
            .iter()
            .filter(valid)
            .filter(|i| !i.is_translucent())
            .collect();
        opaque.sort_by_key(|i| i.mesh.key());
        let mut translucent: Vec<(f32, &DrawItem)> = draw
            .items
            .iter()
            .filter(valid)
            .filter(|i| i.is_translucent())
            .map(|i| {
                let c = i.world_from_mesh.column(3);
                let d = (Point3::new(c[0], c[1], c[2]) - eye).norm_squared();
                (d, i)
            })
            .collect();
        translucent.sort_by(|a, b| b.0.total_cmp(&a.0));

        self.scratch.clear();
        self.batches.clear();
        let mut stats = FrameStats::default();
        let ordered = opaque
            .iter()
            .map(|i| (*i, false))
            .chain(translucent.iter().map(|(_, i)| (*i, true)));
        for (item, is_translucent) in ordered {
            let slot = match &item.mesh {
                MeshRef::Primitive(p) => Slot::Primitive(*p),
                MeshRef::Mesh(m) => Slot::Mesh(m.id),
            };
            let index = self.scratch.len() as u32;
            self.scratch.push(instance_raw(item));
            match self.batches.last_mut() {
                Some(b) if b.slot == slot && b.translucent == is_translucent => {
                    b.instances.end = index + 1;
                }
                _ => self.batches.push(Batch {
                    slot,
                    instances: index..index + 1,
                    translucent: is_translucent,
                }),
            }
            stats.instances += 1;
            stats.translucent += usize::from(is_translucent);
        }
        for b in &self.batches {
            let count = match b.slot {
                Slot::Primitive(p) => self.primitives.get(&p).map_or(0, |g| g.index_count),
                Slot::Mesh(id) => self.meshes.get(&id).map_or(0, |g| g.index_count),
            };
            stats.triangles +=
                u64::from(count / 3) * u64::from(b.instances.end - b.instances.start);
        }
        stats.draw_calls = self.batches.len();

        if self.scratch.len() > self.instance_capacity {
            self.instance_capacity = self.scratch.len().next_power_of_two();
            self.instances = instance_buffer(&self.device, self.instance_capacity);
        }
        if !self.scratch.is_empty() {
            self.queue
                .write_buffer(&self.instances, 0, bytemuck::cast_slice(&self.scratch));
        }

        stats.panels = self.panels.prepare(&self.device, &self.queue, draw, eye);
        stats.draw_calls += stats.panels;

        let overlay = if head_locked {
            overlay_vertices(draw, size)
        } else {
            Vec::new()
        };
        self.overlay_vertices = overlay.len() as u32;
        if overlay.len() > self.overlay_capacity {
            self.overlay_capacity = overlay.len().next_power_of_two();
            self.overlay = overlay_buffer(&self.device, self.overlay_capacity);
        }
        if !overlay.is_empty() {
            self.queue
                .write_buffer(&self.overlay, 0, bytemuck::cast_slice(&overlay));
            stats.draw_calls += 1;
        }
        stats.prepare_ms = start.elapsed().as_secs_f64() * 1e3;
        stats
    }

    fn write_globals(&self, views: [&FrameView; 2], eyes: [Point3<f32>; 2]) {
        let l = self.lighting;
        let sun = l
            .sun_direction_world
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::z);
        let raw = GlobalsRaw {
            clip_from_world: views.map(|v| v.clip_from_world().into()),
            eye_world: eyes.map(|e| [e.x, e.y, e.z, 1.0]),
            light_dir: [sun.x, sun.y, sun.z, 0.0],
            params: [
                l.ambient,
                l.diffuse,
                l.specular,
                if self.format.is_srgb() { 0.0 } else { 1.0 },
            ],
        };
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&raw));
    }

    /// Records the render pass of the last prepared frame into `encoder`. A multiview
    /// renderer refuses (it draws into a [`crate::StereoTarget`] with
    /// [`Renderer::encode_stereo`]).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &RenderTarget<'_>,
    ) -> Result<(), RenderError> {
        if self.multiview_mask.is_some() {
            return Err(RenderError::TargetMismatch(
                "a multiview renderer draws into a StereoTarget (encode_stereo), not a RenderTarget"
                    .into(),
            ));
        }
        let (view, resolve) = match (self.sample_count > 1, target.msaa_color) {
            (true, Some(msaa)) => (msaa, Some(target.color)),
            (false, _) => (target.color, None),
            (true, None) => {
                return Err(RenderError::TargetMismatch(format!(
                    "the renderer draws with {} samples but the target has no multisampled view",
                    self.sample_count
                )));
            }
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("orcestra scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.draw_frame(&mut pass);
        Ok(())
    }

    /// The draw calls of the prepared frame: opaque meshes, panels, translucent meshes,
    /// then the overlay boxes (none in a stereo frame).
    fn draw_frame(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        let mut translucent_bound: Option<bool> = None;
        let mut panels_drawn = false;
        for b in &self.batches {
            if b.translucent && !panels_drawn {
                self.panels.draw(pass, &self.pipelines);
                pass.set_bind_group(0, &self.bind_group, &[]);
                pass.set_vertex_buffer(1, self.instances.slice(..));
                translucent_bound = None;
                panels_drawn = true;
            }
            let mesh = match b.slot {
                Slot::Primitive(p) => self.primitives.get(&p),
                Slot::Mesh(id) => self.meshes.get(&id),
            };
            let Some(mesh) = mesh else { continue };
            if translucent_bound != Some(b.translucent) {
                pass.set_pipeline(if b.translucent {
                    &self.pipelines.translucent
                } else {
                    &self.pipelines.opaque
                });
                translucent_bound = Some(b.translucent);
            }
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, b.instances.clone());
        }
        if !panels_drawn {
            self.panels.draw(pass, &self.pipelines);
        }
        if self.overlay_vertices > 0 {
            pass.set_pipeline(&self.pipelines.overlay);
            pass.set_vertex_buffer(0, self.overlay.slice(..));
            pass.draw(0..self.overlay_vertices, 0..1);
        }
    }
}

fn instance_raw(item: &DrawItem) -> InstanceRaw {
    let m = item.world_from_mesh;
    let upper: Matrix3<f32> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let normal = upper
        .try_inverse()
        .map(|inv| inv.transpose())
        .unwrap_or(upper);
    let col4 = |i: usize| [m[(0, i)], m[(1, i)], m[(2, i)], m[(3, i)]];
    let col3 = |i: usize| [normal[(0, i)], normal[(1, i)], normal[(2, i)], 0.0];
    InstanceRaw {
        model: [col4(0), col4(1), col4(2), col4(3)],
        normal: [col3(0), col3(1), col3(2)],
        color: item.color,
        extra: [item.shading.clamp(0.0, 1.0), 0.0, 0.0, 0.0],
    }
}

/// Outline quads of the image-space boxes, in normalised device coordinates.
fn overlay_vertices(draw: &DrawList, size: (u32, u32)) -> Vec<OverlayVertex> {
    let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
    let mut out = Vec::with_capacity(draw.overlay_boxes.len() * 24);
    let ndc = |x: f32, y: f32| [2.0 * x - 1.0, 1.0 - 2.0 * y];
    for b in &draw.overlay_boxes {
        let vals = [b.min[0], b.min[1], b.max[0], b.max[1], b.thickness_px];
        if vals.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let (x0, y0) = (b.min[0].min(b.max[0]), b.min[1].min(b.max[1]));
        let (x1, y1) = (b.min[0].max(b.max[0]), b.min[1].max(b.max[1]));
        let tx = b.thickness_px.max(1.0) / w;
        let ty = b.thickness_px.max(1.0) / h;
        // Four bars: top, bottom, left, right (fractions of the image).
        for (ax, ay, bx, by) in [
            (x0, y0, x1, y0 + ty),
            (x0, y1 - ty, x1, y1),
            (x0, y0, x0 + tx, y1),
            (x1 - tx, y0, x1, y1),
        ] {
            let (p0, p1, p2, p3) = (ndc(ax, ay), ndc(bx, ay), ndc(bx, by), ndc(ax, by));
            for p in [p0, p1, p2, p0, p2, p3] {
                out.push(OverlayVertex {
                    ndc: p,
                    color: b.color,
                });
            }
        }
    }
    out
}
