//! The headset application: the operator workflow (the same `Operator` the desktop drives)
//! in an OpenXR frame loop — controllers and panels turned into operator steps, the scene
//! drawn for both eyes, MR/VR switching, scripts, the gateway, session loss without losing
//! the operator's work.

use std::path::PathBuf;
use std::time::Instant;

use nalgebra::{Isometry3, Point3};
use openxr as xr;
use orcestra_operator::{Level, Operator, OperatorStep, OperatorView, StepOutcome};
use orcestra_plan::Scene;
use orcestra_render::{FrameView, SceneDrawer};

use crate::capture::StereoCapture;

mod controllers;
mod submit;

use crate::error::{XrCall, XrError};
use crate::frames::world_from_stage;
use crate::gpu::{XrGpu, open_xr_gpu};
use crate::input::{Actions, ControllerInput};
use crate::interaction::{Interaction, Ray};
use crate::lifecycle::LifecycleAction;
use crate::mode::{Mode, ModeDecision, decide};
use crate::panels::XrPanels;
use crate::runtime::{XrRuntime, open_runtime};
use crate::session::XrSession;
use crate::stereo::StereoRenderer;
use crate::surfaces::SurfaceSource;
pub use submit::eye_frame_view;

/// Near and far clip planes of the eyes, m.
pub const EYE_CLIP_M: (f64, f64) = (0.05, 100.0);

/// How the headset app starts.
pub struct XrOptions {
    /// The scene (placed robots, tables, objects).
    pub scene: Scene,
    /// Folder the scene's relative paths resolve against.
    pub scene_dir: Option<PathBuf>,
    /// VR or MR at start.
    pub mode: Mode,
    /// The gateway (`None`: the embedded interpreter).
    pub gateway: Option<String>,
    /// OpenXR API layers to enable (e.g. the core-validation layer).
    pub api_layers: Vec<String>,
    /// Where support surfaces come from (Quest scene model, scripted, virtual floor).
    pub surfaces: Box<dyn SurfaceSource>,
    /// Execution plays as fast as the twin computes (tests).
    pub fast_playback: bool,
    /// Folder the episode panel saves into and loads from (`None`: the working folder).
    pub episodes_dir: Option<PathBuf>,
}

/// What one call of [`XrApp::frame`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameEvent {
    /// The session is not running yet (or paused): nothing submitted.
    Idle,
    /// A frame was submitted (`rendered`: with the projection layer).
    Submitted {
        /// Whether the eyes were drawn (`shouldRender`).
        rendered: bool,
    },
    /// The session ended (EXITING or instance loss).
    Exited,
}

/// Counters for tests and logs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct XrStats {
    /// Frames submitted with `xrEndFrame`.
    pub frames_submitted: u64,
    /// Of those, with the eyes drawn.
    pub frames_rendered: u64,
    /// Frames whose layers included the passthrough layer.
    pub passthrough_frames: u64,
    /// Sessions created (more than one: a lost session was replaced).
    pub sessions: u32,
    /// Frames whose eye images were read back.
    pub captures: u64,
    /// CPU time of the last frame's draw-list + record, ms.
    pub last_record_ms: f64,
}

/// The headset app. Field order is drop order: the session before the GPU before the
/// instance.
pub struct XrApp {
    session: Option<XrSession>,
    panels: XrPanels,
    stereo: StereoRenderer,
    vlm_view: Option<orcestra_render::OffscreenRenderer>,
    actions: Actions,
    gpu: XrGpu,
    runtime: XrRuntime,
    /// The operator workflow (kept across sessions).
    pub operator: Operator,
    view: OperatorView,
    drawer: SceneDrawer,
    /// The controller mapping state.
    pub interaction: Interaction,
    choice: Mode,
    decision: ModeDecision,
    surfaces: Box<dyn SurfaceSource>,
    anchor: Isometry3<f64>,
    input: ControllerInput,
    last_frame: Option<Instant>,
    capture_next: bool,
    last_capture: Option<StereoCapture>,
    exit_requested: bool,
    stats: XrStats,
    push_to_talk: bool,
    gateway_job: Option<orcestra_gateway_client::GatewayJob>,
    last_views: Option<[FrameView; 2]>,
    last_head: Option<Isometry3<f64>>,
    last_time: xr::Time,
    completed_requests: Vec<u64>,
}

impl XrApp {
    /// Opens the runtime, the GPU through it and a session; the operator starts on the
    /// scene.
    pub fn new(options: XrOptions) -> Result<XrApp, XrError> {
        let XrOptions {
            scene,
            scene_dir,
            mode,
            gateway,
            api_layers,
            surfaces,
            fast_playback,
            episodes_dir,
        } = options;
        let mut operator = Operator::new(scene, scene_dir.clone())
            .map_err(|e| crate::error::InputError::Scene(e.chain()))?;
        operator.set_gateway(gateway);
        operator.set_fast_playback(fast_playback);
        let layers: Vec<&str> = api_layers.iter().map(String::as_str).collect();
        let runtime = open_runtime(&layers)?;
        #[cfg(target_os = "android")]
        let sdk = crate::android::sdk_version();
        #[cfg(not(target_os = "android"))]
        let sdk = 0;
        // SAFETY: the instance was created with XR_KHR_vulkan_enable2.
        let gpu = unsafe {
            open_xr_gpu(
                &runtime.instance,
                runtime.system,
                crate::gpu::stereo_features(),
                sdk,
            )
        }?;
        let (mut actions, bound) = Actions::new(
            &runtime.instance,
            runtime.capabilities.touch_controller_plus,
        )?;
        tracing::info!(profiles = ?bound.accepted, "controller bindings");
        let session = XrSession::new(&runtime, &gpu)?;
        actions.attach(&session.session, runtime.capabilities.hand_tracking)?;
        let mut stereo = StereoRenderer::new(&gpu, session.color.format, session.color.size)?;
        let anchor = default_anchor(operator.scene());
        let panels = XrPanels::new(
            &gpu.device,
            stereo.renderer_mut(),
            &anchor,
            episodes_dir.as_deref(),
        );
        let decision = decide(mode, &runtime.capabilities, session.passthrough.is_some());
        let surfaces: Box<dyn SurfaceSource> =
            if runtime.capabilities.fb_scene && surfaces.is_fallback() {
                Box::new(crate::fb_scene::FbSceneSource::default())
            } else {
                surfaces
            };
        if let Some(note) = decision.note {
            operator.say(Level::Warn, note);
        }
        let view = operator.view();
        Ok(XrApp {
            session: Some(session),
            panels,
            stereo,
            vlm_view: None,
            actions,
            gpu,
            runtime,
            operator,
            view,
            drawer: SceneDrawer::new(scene_dir),
            interaction: Interaction::default(),
            choice: mode,
            decision,
            surfaces,
            anchor,
            input: ControllerInput::default(),
            last_frame: None,
            capture_next: false,
            last_capture: None,
            exit_requested: false,
            stats: XrStats {
                sessions: 1,
                ..XrStats::default()
            },
            push_to_talk: false,
            gateway_job: None,
            last_views: None,
            last_head: None,
            last_time: xr::Time::from_nanos(0),
            completed_requests: Vec::new(),
        })
    }

    /// The runtime's and system's names.
    pub fn runtime_description(&self) -> String {
        format!(
            "{} ({})",
            self.runtime.runtime_name, self.runtime.system_name
        )
    }

    /// Counters.
    pub fn stats(&self) -> XrStats {
        self.stats
    }

    /// The mode in effect and why, if the choice was not honoured.
    pub fn mode(&self) -> &ModeDecision {
        &self.decision
    }

    /// The session's state (None before the first event).
    pub fn session_state(&self) -> Option<xr::SessionState> {
        self.session.as_ref().and_then(|s| s.lifecycle.state)
    }

    /// FOCUSED was reached in this session.
    pub fn was_focused(&self) -> bool {
        self.session
            .as_ref()
            .is_some_and(|s| s.lifecycle.was_focused)
    }

    /// The world's pose in the room (`world_from_stage`).
    pub fn anchor(&self) -> Isometry3<f64> {
        self.anchor
    }

    /// The last controller input read.
    pub fn input(&self) -> &ControllerInput {
        &self.input
    }

    /// The right aim ray in the world, from the last input.
    pub fn right_ray(&self) -> Option<Ray> {
        let aim = self.input.right.aim_stage?;
        let world_from_aim = self.anchor * aim;
        let origin = world_from_aim * Point3::origin();
        let dir = nalgebra::Unit::new_normalize(world_from_aim * -nalgebra::Vector3::z());
        Some((origin, dir))
    }

    /// The head pose in the world from the last frame.
    pub fn head_world(&self) -> Option<Isometry3<f64>> {
        self.last_head
    }

    /// The eye views of the last rendered frame.
    pub fn last_views(&self) -> Option<[FrameView; 2]> {
        self.last_views
    }

    /// Switches VR ↔ MR (MR falls back to VR with a note where it cannot be shown).
    pub fn set_mode(&mut self, mode: Mode) {
        self.choice = mode;
        let passthrough = self
            .session
            .as_ref()
            .is_some_and(|s| s.passthrough.is_some());
        self.decision = decide(mode, &self.runtime.capabilities, passthrough);
        if let Some(s) = self.session.as_mut() {
            s.set_passthrough(self.decision.passthrough_layer);
        }
        match self.decision.note {
            Some(note) => self.operator.say(Level::Warn, note),
            None => self.operator.say(
                Level::Info,
                format!("mode: {}", crate::mode::mode_name(self.decision.effective)),
            ),
        }
    }

    /// Reads back the eye images of the next rendered frame.
    pub fn capture_next_frame(&mut self) {
        self.capture_next = true;
    }

    /// The last captured frame.
    pub fn last_capture(&self) -> Option<&StereoCapture> {
        self.last_capture.as_ref()
    }

    /// Asks the runtime to end the session (the loop then sees STOPPING, EXITING).
    pub fn request_exit(&mut self) {
        if self.exit_requested {
            return;
        }
        self.exit_requested = true;
        if let Some(s) = self.session.as_ref().filter(|s| s.lifecycle.running)
            && let Err(result) = s.session.request_exit()
        {
            tracing::warn!(%result, "xrRequestExitSession");
        }
    }

    /// Performs an operator step as a panel click would, keeping the view current.
    pub fn step(
        &mut self,
        step: OperatorStep,
    ) -> Result<StepOutcome, orcestra_operator::OperatorError> {
        let result = self.operator.apply(step);
        if let Err(e) = &result {
            self.operator.say(Level::Warn, e.chain());
        }
        self.view = self.operator.view();
        result
    }

    /// The operator's snapshot as last drawn.
    pub fn view(&self) -> &OperatorView {
        &self.view
    }

    /// Handles events, then waits for, draws and submits one frame.
    pub fn frame(&mut self) -> Result<FrameEvent, XrError> {
        if self.handle_events()? {
            return Ok(FrameEvent::Exited);
        }
        let Some(session) = self.session.as_ref() else {
            return Ok(FrameEvent::Exited);
        };
        if !session.lifecycle.running {
            std::thread::sleep(std::time::Duration::from_millis(2));
            return Ok(FrameEvent::Idle);
        }
        self.operator.poll();
        self.drive_gateway();
        self.poll_surfaces();
        self.view = self.operator.view();
        self.submit_frame()
    }

    /// Polls OpenXR events; true when the app must stop.
    fn handle_events(&mut self) -> Result<bool, XrError> {
        let mut buffer = xr::EventDataBuffer::new();
        loop {
            let event = self
                .runtime
                .instance
                .poll_event(&mut buffer)
                .call("xrPollEvent")?;
            let Some(event) = event else { return Ok(false) };
            match event {
                xr::Event::SessionStateChanged(e) => {
                    let Some(session) = self.session.as_mut() else {
                        continue;
                    };
                    let action = session.lifecycle.on_state(e.state());
                    tracing::debug!(state = ?e.state(), ?action, "session state");
                    match action {
                        LifecycleAction::Begin => {
                            session
                                .session
                                .begin(xr::ViewConfigurationType::PRIMARY_STEREO)
                                .call("xrBeginSession")?;
                            session.set_passthrough(self.decision.passthrough_layer);
                            if self.exit_requested {
                                let _ = session.session.request_exit();
                            }
                        }
                        LifecycleAction::End => {
                            session.session.end().call("xrEndSession")?;
                        }
                        LifecycleAction::Exit => return Ok(true),
                        LifecycleAction::Recreate => self.replace_session()?,
                        LifecycleAction::None => {}
                    }
                }
                xr::Event::SpaceQueryResultsAvailableFB(e) => {
                    self.completed_requests.push(e.request_id().into_raw());
                }
                xr::Event::InstanceLossPending(_) => {
                    self.operator.say(
                        Level::Error,
                        "the OpenXR runtime is going away; the operator's work is kept",
                    );
                    return Ok(true);
                }
                _ => {}
            }
        }
    }

    /// A lost session: drop it and make a new one; the operator's work stays as it was.
    fn replace_session(&mut self) -> Result<(), XrError> {
        self.operator.say(
            Level::Warn,
            "the headset session was lost; reconnecting (placed robots and taught waypoints are kept)",
        );
        self.session = None;
        let session = XrSession::new(&self.runtime, &self.gpu)?;
        self.actions
            .attach(&session.session, self.runtime.capabilities.hand_tracking)?;
        self.stereo.resize(&self.gpu, session.color.size);
        self.session = Some(session);
        self.stats.sessions += 1;
        Ok(())
    }

    fn poll_surfaces(&mut self) {
        let requests = std::mem::take(&mut self.completed_requests);
        let frame = crate::surfaces::SurfaceFrame {
            session: self.session.as_ref().map(|s| &s.session),
            space: self.session.as_ref().map(|s| &s.space),
            time: self.last_time,
            world_from_stage: self.anchor,
            completed_requests: &requests,
        };
        if let Some(detected) = self.surfaces.poll(&frame) {
            let source = self.surfaces.name();
            match self
                .operator
                .set_detected_surfaces(detected.tables, detected.floor_height)
            {
                Ok(()) => self
                    .operator
                    .say(Level::Info, format!("surfaces from the {source} source")),
                Err(e) => self.operator.say(Level::Warn, e.chain()),
            }
        }
    }

    /// Sends a pending language command with the head's view, or hands the answer over.
    fn drive_gateway(&mut self) {
        crate::language::drive(self);
    }

    pub(crate) fn gateway_parts(&mut self) -> GatewayParts<'_> {
        GatewayParts {
            operator: &mut self.operator,
            job: &mut self.gateway_job,
            offscreen: &mut self.vlm_view,
            gpu: &self.gpu,
            drawer: &mut self.drawer,
            head: self.last_head,
        }
    }

    /// The choice the operator made (before fallback).
    pub fn chosen_mode(&self) -> Mode {
        self.choice
    }

    /// The world-space panels.
    pub fn panels(&self) -> &XrPanels {
        &self.panels
    }

    /// The push-to-talk recording: on Linux the WAV file named by `ORCESTRA_XR_AUDIO`.
    pub fn audio_input(&self) -> Option<Vec<u8>> {
        let path = std::env::var_os("ORCESTRA_XR_AUDIO")?;
        match std::fs::read(&path) {
            Ok(bytes) => Some(bytes),
            Err(e) => {
                tracing::warn!(path = ?path, "audio input: {e}");
                None
            }
        }
    }

    /// Push-to-talk is held on the command panel.
    pub fn push_to_talk(&self) -> bool {
        self.push_to_talk
    }
}

/// What the language path uses of the app, borrowed at once.
pub(crate) struct GatewayParts<'a> {
    pub operator: &'a mut Operator,
    pub job: &'a mut Option<orcestra_gateway_client::GatewayJob>,
    pub offscreen: &'a mut Option<orcestra_render::OffscreenRenderer>,
    pub gpu: &'a XrGpu,
    pub drawer: &'a mut SceneDrawer,
    pub head: Option<Isometry3<f64>>,
}

/// Where the operator stands at start: at the scene camera's eye (on the floor), facing its
/// target; without a camera, 2 m back from the origin looking along +x.
pub fn default_anchor(scene: &Scene) -> Isometry3<f64> {
    let floor = scene.floor.height;
    match &scene.camera {
        Some(c) => {
            let eye = Point3::from(c.world_from_camera.translation.vector);
            let forward = c.world_from_camera.rotation * nalgebra::Vector3::z();
            let yaw = forward.y.atan2(forward.x);
            world_from_stage(eye, floor, yaw)
        }
        None => world_from_stage(Point3::new(-2.0, 0.0, floor), floor, 0.0),
    }
}
