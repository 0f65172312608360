//! One OpenXR session on the headset's GPU: the reference space (LOCAL_FLOOR, else STAGE,
//! else LOCAL lifted by a standing height), the eye swapchains, the passthrough layer where
//! the runtime has one, and the frame calls. Everything the operator made lives outside it,
//! so a lost session is replaced without losing work.

use openxr as xr;

use crate::error::{XrCall, XrError};
use crate::gpu::XrGpu;
use crate::lifecycle::Lifecycle;
use crate::runtime::XrRuntime;
use crate::swapchain::{EyeSwapchain, pick_color_format, pick_depth_format};

/// Standing eye height assumed when only a LOCAL space (origin at the head) exists, m.
pub const LOCAL_FLOOR_OFFSET_M: f32 = 1.6;

/// Which reference space the world is anchored in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReferenceKind {
    /// `XR_EXT_local_floor`.
    LocalFloor,
    /// STAGE (the room's floor).
    Stage,
    /// LOCAL, its origin lowered by [`LOCAL_FLOOR_OFFSET_M`] to the floor.
    LocalWithOffset,
}

/// The FB passthrough feature and its layer (MR on Quest).
pub struct Passthrough {
    /// The feature (created running; never paused: openxr 0.22's `start` pauses).
    pub feature: xr::Passthrough,
    /// The reconstruction layer, paused in VR.
    pub layer: xr::PassthroughLayerFB,
    /// Whether the layer runs.
    pub running: bool,
}

/// A session and what hangs on it.
pub struct XrSession {
    /// The session.
    pub session: xr::Session<xr::Vulkan>,
    /// Frame pacing.
    pub waiter: xr::FrameWaiter,
    /// Frame submission.
    pub stream: xr::FrameStream<xr::Vulkan>,
    /// The world's reference space.
    pub space: xr::Space,
    /// Which one it is.
    pub space_kind: ReferenceKind,
    /// The view space (the head), for placing panels.
    pub view_space: xr::Space,
    /// Colour, 2 layers.
    pub color: EyeSwapchain,
    /// Depth, 2 layers, when the runtime offers a depth format.
    pub depth: Option<EyeSwapchain>,
    /// Where in its life the session is.
    pub lifecycle: Lifecycle,
    /// FB passthrough, when the runtime has it.
    pub passthrough: Option<Passthrough>,
}

impl XrSession {
    /// Creates the session bound to the GPU's queue, its spaces and swapchains.
    pub fn new(runtime: &XrRuntime, gpu: &XrGpu) -> Result<XrSession, XrError> {
        // SAFETY: the binding's handles were created through this instance (enable2).
        let (session, waiter, stream) = unsafe {
            runtime
                .instance
                .create_session::<xr::Vulkan>(runtime.system, &gpu.binding)
        }
        .map_err(XrError::SessionRefused)?;
        let spaces = session
            .enumerate_reference_spaces()
            .call("xrEnumerateReferenceSpaces")?;
        let (kind, ty, offset) = if runtime.capabilities.local_floor
            && spaces.contains(&xr::ReferenceSpaceType::LOCAL_FLOOR_EXT)
        {
            (
                ReferenceKind::LocalFloor,
                xr::ReferenceSpaceType::LOCAL_FLOOR_EXT,
                0.0,
            )
        } else if spaces.contains(&xr::ReferenceSpaceType::STAGE) {
            (ReferenceKind::Stage, xr::ReferenceSpaceType::STAGE, 0.0)
        } else {
            (
                ReferenceKind::LocalWithOffset,
                xr::ReferenceSpaceType::LOCAL,
                LOCAL_FLOOR_OFFSET_M,
            )
        };
        let pose = xr::Posef {
            orientation: xr::Quaternionf::IDENTITY,
            position: xr::Vector3f {
                x: 0.0,
                y: offset,
                z: 0.0,
            },
        };
        let space = session
            .create_reference_space(ty, pose)
            .call("xrCreateReferenceSpace")?;
        let view_space = session
            .create_reference_space(xr::ReferenceSpaceType::VIEW, xr::Posef::IDENTITY)
            .call("xrCreateReferenceSpace")?;
        let formats = session
            .enumerate_swapchain_formats()
            .call("xrEnumerateSwapchainFormats")?;
        let color = EyeSwapchain::new(
            &session,
            &gpu.device,
            pick_color_format(&formats)?,
            runtime.eye_size,
            false,
        )?;
        let depth = match pick_depth_format(&formats) {
            Some(f) => Some(EyeSwapchain::new(
                &session,
                &gpu.device,
                f,
                runtime.eye_size,
                true,
            )?),
            None => None,
        };
        let passthrough = if runtime.capabilities.fb_passthrough {
            create_passthrough(&session)
        } else {
            None
        };
        tracing::info!(?kind, eye = ?runtime.eye_size, depth = depth.is_some(),
            passthrough = passthrough.is_some(), "OpenXR session");
        Ok(XrSession {
            session,
            waiter,
            stream,
            space,
            space_kind: kind,
            view_space,
            color,
            depth,
            lifecycle: Lifecycle::default(),
            passthrough,
        })
    }

    /// Pauses or resumes the passthrough layer (MR ↔ VR); false when there is none.
    pub fn set_passthrough(&mut self, on: bool) -> bool {
        let Some(pt) = self.passthrough.as_mut() else {
            return false;
        };
        if pt.running != on {
            let r = if on {
                pt.layer.resume()
            } else {
                pt.layer.pause()
            };
            if let Err(result) = r {
                tracing::warn!(%result, on, "passthrough layer toggle failed");
                return false;
            }
            pt.running = on;
        }
        true
    }
}

/// The passthrough feature and a paused reconstruction layer, or `None` (logged) where the
/// runtime refuses them.
fn create_passthrough(session: &xr::Session<xr::Vulkan>) -> Option<Passthrough> {
    let feature = session
        .create_passthrough(xr::PassthroughFlagsFB::IS_RUNNING_AT_CREATION)
        .map_err(|r| tracing::warn!(result = %r, "xrCreatePassthroughFB"))
        .ok()?;
    let layer = session
        .create_passthrough_layer(
            &feature,
            // Created running (an empty flag set is refused by some runtimes), then paused
            // until MR is chosen.
            xr::PassthroughFlagsFB::IS_RUNNING_AT_CREATION,
            xr::PassthroughLayerPurposeFB::RECONSTRUCTION,
        )
        .map_err(|r| tracing::warn!(result = %r, "xrCreatePassthroughLayerFB"))
        .ok()?;
    let mut pt = Passthrough {
        feature,
        layer,
        running: true,
    };
    if let Err(result) = pt.layer.pause() {
        tracing::warn!(%result, "xrPassthroughLayerPauseFB");
    } else {
        pt.running = false;
    }
    Some(pt)
}
