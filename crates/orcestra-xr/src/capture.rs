//! Reading the eye images back: both array layers of the swapchain image the last frame drew,
//! copied before the image is released (the null compositor discards submitted frames), then
//! the image is returned to the colour-attachment layout the runtime expects.

use orcestra_render::{FrameView, RgbaImage};

use crate::error::XrError;

/// The two eye images of one frame and the views they were drawn with.
#[derive(Debug, Clone)]
pub struct StereoCapture {
    /// Left, right.
    pub eyes: [RgbaImage; 2],
    /// The eyes' views (world → view, projection).
    pub views: [FrameView; 2],
}

impl StereoCapture {
    /// Both eyes side by side (left | right), one image.
    pub fn side_by_side(&self) -> RgbaImage {
        let [l, r] = &self.eyes;
        let (w, h) = (l.width + r.width, l.height.max(r.height));
        let mut data = vec![0u8; (w * h * 4) as usize];
        for (x0, img) in [(0, l), (l.width, r)] {
            for y in 0..img.height {
                let src =
                    &img.data[(y * img.width * 4) as usize..((y + 1) * img.width * 4) as usize];
                let start = ((y * w + x0) * 4) as usize;
                data[start..start + src.len()].copy_from_slice(src);
            }
        }
        RgbaImage {
            width: w,
            height: h,
            data,
        }
    }
}

/// Reads both layers of `texture` (RGBA8 or BGRA8, sRGB) back, then records an empty pass
/// that loads and stores each layer so the image ends in the attachment layout the runtime
/// expects at release.
pub fn read_layers(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    size: (u32, u32),
) -> Result<[RgbaImage; 2], XrError> {
    let encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("eye readback"),
    });
    let mut images =
        orcestra_render::read_texture_layers(device, queue, encoder, texture, size, 2)?;
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("eye layout back to attachment"),
    });
    for layer in 0..2u32 {
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2),
            base_array_layer: layer,
            array_layer_count: Some(1),
            ..Default::default()
        });
        let _pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("layout back to attachment"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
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
        });
    }
    queue.submit([encoder.finish()]);
    if matches!(
        texture.format(),
        wgpu::TextureFormat::Bgra8UnormSrgb | wgpu::TextureFormat::Bgra8Unorm
    ) {
        for image in &mut images {
            for px in image.data.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
    }
    let right = images
        .pop()
        .ok_or_else(|| XrError::Readback("no right eye".into()))?;
    let left = images
        .pop()
        .ok_or_else(|| XrError::Readback("no left eye".into()))?;
    Ok([left, right])
}
