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

/// Copies both layers of `texture` (RGBA8 or BGRA8, sRGB) into images, then records an empty
/// pass that loads and stores each layer so the image ends in the attachment layout.
pub fn read_layers(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    size: (u32, u32),
) -> Result<[RgbaImage; 2], XrError> {
    let (w, h) = size;
    let row = w * 4;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffers: Vec<wgpu::Buffer> = (0..2)
        .map(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("eye readback"),
                size: u64::from(padded) * u64::from(h),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        })
        .collect();
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("eye readback"),
    });
    for (layer, buffer) in buffers.iter().enumerate() {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer as u32,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
    // Back to COLOR_ATTACHMENT layout: a pass that keeps the pixels.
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
    let bgra = matches!(
        texture.format(),
        wgpu::TextureFormat::Bgra8UnormSrgb | wgpu::TextureFormat::Bgra8Unorm
    );
    let mut images = Vec::with_capacity(2);
    for buffer in &buffers {
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| XrError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| XrError::Readback(e.to_string()))?
            .map_err(|e| XrError::Readback(e.to_string()))?;
        let mapped = slice
            .get_mapped_range()
            .map_err(|e| XrError::Readback(e.to_string()))?;
        let mut data = Vec::with_capacity((row * h) as usize);
        for y in 0..h {
            let start = (y * padded) as usize;
            data.extend_from_slice(&mapped[start..start + row as usize]);
        }
        drop(mapped);
        buffer.unmap();
        if bgra {
            for px in data.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
        images.push(RgbaImage {
            width: w,
            height: h,
            data,
        });
    }
    let right = images
        .pop()
        .ok_or_else(|| XrError::Readback("no right eye".into()))?;
    let left = images
        .pop()
        .ok_or_else(|| XrError::Readback("no left eye".into()))?;
    Ok([left, right])
}
