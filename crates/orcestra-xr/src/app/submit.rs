//! One frame of the headset: wait, input, views, draw both eyes, compose the layers
//! (passthrough first in MR) and end the frame.

use std::time::Instant;

use nalgebra::Isometry3;
use openxr as xr;
use orcestra_render::FrameView;

use super::{EYE_CLIP_M, FrameEvent, XrApp};
use crate::capture::StereoCapture;
use crate::error::{XrCall, XrError};
use crate::frames::{isometry_of_pose, view_from_world};

impl XrApp {
    pub(super) fn submit_frame(&mut self) -> Result<FrameEvent, XrError> {
        let Some(session) = self.session.as_mut() else {
            return Ok(FrameEvent::Exited);
        };
        let state = session.waiter.wait().call("xrWaitFrame")?;
        session.stream.begin().call("xrBeginFrame")?;
        let now = Instant::now();
        let dt = self
            .last_frame
            .map_or(1.0 / 90.0, |t| (now - t).as_secs_f64().min(0.1));
        self.last_frame = Some(now);
        if !state.should_render {
            session
                .stream
                .end(state.predicted_display_time, self.decision.blend_mode, &[])
                .call("xrEndFrame")?;
            self.stats.frames_submitted += 1;
            return Ok(FrameEvent::Submitted { rendered: false });
        }
        let time = state.predicted_display_time;
        self.last_time = time;
        if session.lifecycle.focused() {
            self.input = self.actions.read(&session.session, &session.space, time)?;
        }
        let (_, views) = session
            .session
            .locate_views(
                xr::ViewConfigurationType::PRIMARY_STEREO,
                time,
                &session.space,
            )
            .call("xrLocateViews")?;
        if views.len() != 2 {
            return Err(XrError::NoStereo);
        }
        if let Ok(head) = session.view_space.locate(&session.space, time) {
            self.last_head = Some(self.anchor * isometry_of_pose(&head.pose));
        }
        let eye_views = [0, 1].map(|e| eye_frame_view(&views[e], &self.anchor));
        self.apply_controllers(dt);
        let session = self.session.as_mut().ok_or(XrError::NoStereo)?;
        let record_start = Instant::now();
        let draw = crate::overlay::draw_list(
            &mut self.drawer,
            &self.view,
            &self.interaction,
            self.input.right.aim_stage.map(|aim| self.anchor * aim),
            self.decision.transparent_background,
        );
        let mut draw = draw;
        self.panels.draw(&mut draw);
        let capture = std::mem::take(&mut self.capture_next);
        let image = self
            .stereo
            .render_frame(&self.gpu, session, &eye_views, &draw, capture)?;
        self.stats.last_record_ms = record_start.elapsed().as_secs_f64() * 1e3;
        if let Some(eyes) = image {
            self.stats.captures += 1;
            self.last_capture = Some(StereoCapture {
                eyes,
                views: eye_views,
            });
        }
        let rect = xr::Rect2Di {
            offset: xr::Offset2Di { x: 0, y: 0 },
            extent: xr::Extent2Di {
                width: session.color.size.0 as i32,
                height: session.color.size.1 as i32,
            },
        };
        let projection_views = [0usize, 1].map(|e| {
            xr::CompositionLayerProjectionView::new()
                .pose(views[e].pose)
                .fov(views[e].fov)
                .sub_image(
                    xr::SwapchainSubImage::new()
                        .swapchain(&session.color.swapchain)
                        .image_array_index(e as u32)
                        .image_rect(rect),
                )
        });
        let mut flags = xr::CompositionLayerFlags::EMPTY;
        if self.decision.transparent_background {
            flags |= xr::CompositionLayerFlags::BLEND_TEXTURE_SOURCE_ALPHA;
        }
        let projection = xr::CompositionLayerProjection::new()
            .space(&session.space)
            .layer_flags(flags)
            .views(&projection_views);
        let passthrough = session
            .passthrough
            .as_ref()
            .filter(|p| self.decision.passthrough_layer && p.running);
        match passthrough {
            Some(pt) => {
                // openxr 0.22 does not export its CompositionLayerPassthroughFB builder: the
                // raw struct, whose header is the base every layer starts with.
                let raw = xr::sys::CompositionLayerPassthroughFB {
                    ty: xr::sys::CompositionLayerPassthroughFB::TYPE,
                    next: std::ptr::null(),
                    flags: xr::CompositionLayerFlags::BLEND_TEXTURE_SOURCE_ALPHA,
                    space: <xr::sys::Space as xr::sys::Handle>::NULL,
                    layer_handle: pt.layer.as_raw(),
                };
                // SAFETY: CompositionLayerBase is repr(transparent) over the layer header,
                // and the passthrough layer struct begins with that header (the OpenXR
                // layer-struct convention); `raw` lives until end() returns.
                let layer = unsafe {
                    &*(&raw as *const xr::sys::CompositionLayerPassthroughFB
                        as *const xr::CompositionLayerBase<'_, xr::Vulkan>)
                };
                session
                    .stream
                    .end(time, self.decision.blend_mode, &[layer, &projection])
                    .call("xrEndFrame")?;
                self.stats.passthrough_frames += 1;
            }
            None => session
                .stream
                .end(time, self.decision.blend_mode, &[&projection])
                .call("xrEndFrame")?,
        }
        self.stats.frames_submitted += 1;
        self.stats.frames_rendered += 1;
        self.last_views = Some(eye_views);
        Ok(FrameEvent::Submitted { rendered: true })
    }
}

/// One eye's renderer view from `xrLocateViews` (asymmetric FOV).
pub fn eye_frame_view(view: &xr::View, anchor: &Isometry3<f64>) -> FrameView {
    let stage_from_eye = isometry_of_pose(&view.pose);
    let f = view.fov;
    FrameView {
        view_from_world: view_from_world(&stage_from_eye, anchor),
        projection: orcestra_render::camera::perspective_from_fov(
            f.angle_left as f64,
            f.angle_right as f64,
            f.angle_up as f64,
            f.angle_down as f64,
            EYE_CLIP_M.0,
            EYE_CLIP_M.1,
        )
        .cast::<f32>(),
    }
}
