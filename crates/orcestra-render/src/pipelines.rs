//! Pipeline and bind-group creation for the renderer.

use std::num::NonZeroU32;

use crate::mesh::Vertex;
use crate::targets::DEPTH_FORMAT;

/// Per-instance data as the mesh shader reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct InstanceRaw {
    pub model: [[f32; 4]; 4],
    pub normal: [[f32; 4]; 3],
    pub color: [f32; 4],
    pub extra: [f32; 4],
}

/// The per-frame uniforms (see `common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct GlobalsRaw {
    /// Per view (index 0 is the mono view).
    pub clip_from_world: [[[f32; 4]; 4]; 2],
    /// Per view.
    pub eye_world: [[f32; 4]; 2],
    pub light_dir: [f32; 4],
    pub params: [f32; 4],
}

/// One overlay vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct OverlayVertex {
    pub ndc: [f32; 2],
    pub color: [f32; 4],
}

/// One panel vertex (world position, texture coordinate).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct PanelVertex {
    pub position: [f32; 3],
    pub uv: [f32; 2],
}

pub(crate) struct Pipelines {
    pub globals_layout: wgpu::BindGroupLayout,
    pub panel_layout: wgpu::BindGroupLayout,
    pub opaque: wgpu::RenderPipeline,
    pub translucent: wgpu::RenderPipeline,
    pub overlay: wgpu::RenderPipeline,
    pub panel: wgpu::RenderPipeline,
}

const MESH_SHADER: &str = concat!(
    include_str!("shaders/common.wgsl"),
    include_str!("shaders/mesh.wgsl")
);
const OVERLAY_SHADER: &str = concat!(
    include_str!("shaders/common.wgsl"),
    include_str!("shaders/overlay.wgsl")
);
const PANEL_SHADER: &str = concat!(
    include_str!("shaders/common.wgsl"),
    include_str!("shaders/panel.wgsl")
);

/// How the vertex shaders declare the view index (see `common.wgsl`).
const VIEW_INDEX_PARAM: &str = ", @builtin(view_index) view_index: u32";

/// The WGSL a pipeline compiles: as written for multiview; for one view without the
/// `view_index` builtin (which needs the MULTIVIEW feature), reading view 0 instead.
pub(crate) fn shader_source(source: &str, multiview: bool) -> String {
    if multiview {
        source.to_owned()
    } else {
        format!(
            "const view_index: u32 = 0u;\n{}",
            source.replace(VIEW_INDEX_PARAM, "")
        )
    }
}

const VERTEX_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
const INSTANCE_ATTRS: [wgpu::VertexAttribute; 9] = wgpu::vertex_attr_array![
    2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
    6 => Float32x4, 7 => Float32x4, 8 => Float32x4,
    9 => Float32x4, 10 => Float32x4
];
const OVERLAY_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x4];
const PANEL_ATTRS: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2];

impl Pipelines {
    /// Pipelines for `format` at `sample_count`; `multiview_mask` is `None` for one view or
    /// the mask of the array layers drawn at once (`0b11`: both eyes).
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        multiview_mask: Option<NonZeroU32>,
    ) -> Self {
        let multiview = multiview_mask.is_some();
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("orcestra globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<GlobalsRaw>() as u64
                    ),
                },
                count: None,
            }],
        });
        let panel_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("orcestra panel texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("orcestra layout"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let panel_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("orcestra panel layout"),
                bind_group_layouts: &[Some(&globals_layout), Some(&panel_layout)],
                immediate_size: 0,
            });
        let module = |label: &str, source: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(shader_source(source, multiview).into()),
            })
        };
        let mesh_module = module("orcestra mesh shader", MESH_SHADER);
        let overlay_module = module("orcestra overlay shader", OVERLAY_SHADER);
        let panel_module = module("orcestra panel shader", PANEL_SHADER);
        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &VERTEX_ATTRS,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<InstanceRaw>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &INSTANCE_ATTRS,
            }),
        ];
        let mesh_pipeline = |label: &str, translucent: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &mesh_module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &mesh_buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    // Opaque: two-sided (vendor meshes are not always closed or consistently
                    // wound). Translucent: front faces only, so a shell is not doubled.
                    cull_mode: translucent.then_some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!translucent),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &mesh_module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: Some(if translucent {
                            wgpu::BlendState::ALPHA_BLENDING
                        } else {
                            wgpu::BlendState::REPLACE
                        }),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask,
                cache: None,
            })
        };
        let opaque = mesh_pipeline("orcestra opaque", false);
        let translucent = mesh_pipeline("orcestra translucent", true);
        let overlay = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("orcestra overlay"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &overlay_module,
                entry_point: Some("vs_overlay"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<OverlayVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &OVERLAY_ATTRS,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &overlay_module,
                entry_point: Some("fs_overlay"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask,
            cache: None,
        });
        let panel = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("orcestra panel"),
            layout: Some(&panel_pipeline_layout),
            vertex: wgpu::VertexState {
                module: &panel_module,
                entry_point: Some("vs_panel"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<PanelVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &PANEL_ATTRS,
                })],
            },
            // Double-sided: a panel reads (mirrored) from behind too.
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                ..Default::default()
            },
            // Drawn after the opaque meshes and before the translucent ones; writes depth so
            // translucent items behind a panel are hidden by it (transparent texels discard).
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &panel_module,
                entry_point: Some("fs_panel"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask,
            cache: None,
        });
        Pipelines {
            globals_layout,
            panel_layout,
            opaque,
            translucent,
            overlay,
            panel,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mono_shaders_lose_the_view_index_builtin() {
        for source in [MESH_SHADER, OVERLAY_SHADER, PANEL_SHADER] {
            let mono = shader_source(source, false);
            assert!(!mono.contains("@builtin(view_index)"), "{mono}");
            assert!(mono.starts_with("const view_index: u32 = 0u;"));
            assert_eq!(shader_source(source, true), source);
        }
        // The vertex shader that reads per-view globals declares the builtin the one way
        // the mono substitution removes (the other occurrence is common.wgsl's comment).
        for source in [MESH_SHADER, PANEL_SHADER] {
            assert_eq!(source.matches("@builtin(view_index)").count(), 2);
            assert_eq!(source.matches(VIEW_INDEX_PARAM).count(), 2);
        }
    }
}
