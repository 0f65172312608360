//! Stereo: both eyes of a headset in one multiview render pass.
//!
//! A multiview renderer's pipelines and pass carry `multiview_mask = 0b11`; the shaders
//! pick `clip_from_world[view_index]` and `eye_world[view_index]` from the one globals
//! buffer holding both eyes, so a single `queue.write_buffer` serves the frame (two mono
//! `render` calls in one submit would both see the last eye's matrices). The image-space
//! overlay boxes are head-locked and left out; panels and meshes are drawn in both eyes.
//!
//! Frame cost on the CPU is [`Renderer::prepare_stereo`] (returns [`FrameStats`], with
//! `prepare_ms`) plus [`Renderer::encode_stereo`]; a bench can time them separately.

use std::num::NonZeroU32;

use super::{FrameStats, Renderer};
use crate::RenderError;
use crate::camera::FrameView;
use crate::draw::DrawList;
use crate::targets::{DEPTH_FORMAT, STEREO_LAYERS, StereoTarget};

/// Both eyes: array layers 0 and 1.
const STEREO_MASK: u32 = 0b11;

/// Features a device must enable for [`Renderer::new_multiview`]: `MULTIVIEW`, and
/// `MULTISAMPLE_ARRAY` for multisampled stereo (not needed at one sample). The device also
/// needs `max_multiview_view_count >= 2` (the adapter's limits usually have it).
pub fn stereo_features() -> wgpu::Features {
    wgpu::Features::MULTIVIEW | wgpu::Features::MULTISAMPLE_ARRAY
}

/// What a multiview renderer at `sample_count` needs of a device.
fn required_features(sample_count: u32) -> wgpu::Features {
    if sample_count > 1 {
        stereo_features()
    } else {
        wgpu::Features::MULTIVIEW
    }
}

/// `Ok` when `device` can hold a multiview renderer at `sample_count`.
pub(crate) fn check_stereo_device(
    device: &wgpu::Device,
    sample_count: u32,
) -> Result<(), RenderError> {
    let missing = required_features(sample_count) - device.features();
    let max_views = device.limits().max_multiview_view_count;
    if !missing.is_empty() || max_views < STEREO_LAYERS {
        return Err(RenderError::MultiviewUnsupported { missing, max_views });
    }
    Ok(())
}

impl Renderer {
    /// A renderer drawing both eyes in one multiview pass into 2-layer
    /// [`StereoTarget`]s of `color_format` (an OpenXR swapchain: `Rgba8UnormSrgb`) at
    /// `sample_count` samples. Fails with [`RenderError::MultiviewUnsupported`] when the
    /// device lacks [`stereo_features`] (only `MULTIVIEW` at one sample) or two views.
    pub fn new_multiview(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        color_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Result<Self, RenderError> {
        check_stereo_device(device, sample_count)?;
        let mask = NonZeroU32::new(STEREO_MASK);
        Ok(Self::build(device, queue, color_format, sample_count, mask))
    }

    /// Whether this renderer draws both eyes at once ([`Renderer::new_multiview`]).
    pub fn is_multiview(&self) -> bool {
        self.multiview_mask.is_some()
    }

    /// [`Renderer::prepare`] for both eyes (`views[0]` left, layer 0): both eyes'
    /// matrices go into one globals buffer; translucent items and panels are sorted from
    /// the midpoint of the eyes; image-space overlay boxes are left out. CPU work only.
    pub fn prepare_stereo(
        &mut self,
        size: (u32, u32),
        views: [&FrameView; 2],
        draw: &DrawList,
    ) -> FrameStats {
        self.prepare_views(size, views, draw, false)
    }

    /// Records the multiview pass of the last prepared stereo frame into `encoder`. Fails
    /// with [`RenderError::TargetMismatch`] on a mono renderer or a target whose textures do
    /// not fit (format, sample count, layers, size).
    pub fn encode_stereo(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &StereoTarget<'_>,
    ) -> Result<(), RenderError> {
        let Some(mask) = self.multiview_mask else {
            return Err(RenderError::TargetMismatch(
                "a mono renderer cannot draw a StereoTarget; use Renderer::new_multiview".into(),
            ));
        };
        let (view, resolve) = match (self.sample_count > 1, target.msaa_color) {
            (true, Some(msaa)) => (msaa, Some(target.color)),
            (false, _) => (target.color, None),
            (true, None) => {
                return Err(RenderError::TargetMismatch(format!(
                    "the renderer draws with {} samples but the stereo target has no \
                     multisampled view",
                    self.sample_count
                )));
            }
        };
        self.check_layer_texture("colour", target.color, self.format, 1, target.size)?;
        if let Some(msaa) = resolve.and(target.msaa_color) {
            let n = self.sample_count;
            self.check_layer_texture("msaa colour", msaa, self.format, n, target.size)?;
        }
        let n = self.sample_count;
        self.check_layer_texture("depth", target.depth, DEPTH_FORMAT, n, target.size)?;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("orcestra stereo scene"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.clear),
                    // The multisampled array only feeds the resolve.
                    store: if resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: if target.store_depth {
                        wgpu::StoreOp::Store
                    } else {
                        wgpu::StoreOp::Discard
                    },
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: Some(mask),
        });
        self.draw_frame(&mut pass);
        Ok(())
    }

    /// [`Renderer::prepare_stereo`] then [`Renderer::encode_stereo`].
    pub fn render_stereo(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &StereoTarget<'_>,
        views: [&FrameView; 2],
        draw: &DrawList,
    ) -> Result<FrameStats, RenderError> {
        let stats = self.prepare_stereo(target.size, views, draw);
        self.encode_stereo(encoder, target)?;
        Ok(stats)
    }

    /// Checks the texture behind one stereo attachment (the view's own layer range cannot
    /// be read back from wgpu; it must be [`crate::StereoTargets::array_view`]'s).
    fn check_layer_texture(
        &self,
        what: &str,
        view: &wgpu::TextureView,
        format: wgpu::TextureFormat,
        samples: u32,
        size: (u32, u32),
    ) -> Result<(), RenderError> {
        let t = view.texture();
        let problem = if t.format() != format {
            Some(format!("format {:?}, expected {format:?}", t.format()))
        } else if t.sample_count() != samples {
            Some(format!("{} samples, expected {samples}", t.sample_count()))
        } else if t.depth_or_array_layers() < STEREO_LAYERS {
            Some(format!(
                "{} array layers, expected {STEREO_LAYERS}",
                t.depth_or_array_layers()
            ))
        } else if (t.width(), t.height()) != size {
            Some(format!(
                "{}x{} pixels, the target says {}x{}",
                t.width(),
                t.height(),
                size.0,
                size.1
            ))
        } else {
            None
        };
        match problem {
            Some(p) => Err(RenderError::TargetMismatch(format!("stereo {what}: {p}"))),
            None => Ok(()),
        }
    }
}
