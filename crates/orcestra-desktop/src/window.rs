//! The winit application: events → camera, click tools and egui → operator steps; one
//! frame per redraw.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::Point3;
use orcestra_render::{DrawList, SceneDrawer};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use orcestra_operator::picking::{point_at_depth, support_hit};
use orcestra_operator::script::{ScriptEvent, ScriptRunner};
use orcestra_operator::{Level, Operator, OperatorStep, OperatorView, StepOutcome};

use crate::DesktopError;
use crate::gfx::{EguiFrame, Gfx};
use crate::orbit::OrbitCamera;
use crate::ui::{ClickTool, UiScratch};
use orcestra_gateway_client::{GatewayJob, PlanRequest};

#[derive(Debug, Default)]
struct Mouse {
    pos: Option<(f64, f64)>,
    left: bool,
    right: bool,
    press_at: Option<(f64, f64)>,
    dragged: bool,
    shift: bool,
    ctrl: bool,
}

/// Frames drawn before a script's first step (the window shows itself first).
const SCRIPT_WARMUP_FRAMES: u32 = 3;

/// The application driven by winit: a thin shell over the [`Operator`].
pub struct App {
    operator: Operator,
    view: OperatorView,
    drawer: SceneDrawer,
    camera: OrbitCamera,
    window: Option<Arc<Window>>,
    gfx: Option<Gfx>,
    egui_ctx: egui::Context,
    egui_state: Option<egui_winit::State>,
    scratch: UiScratch,
    mouse: Mouse,
    script: Option<ScriptRunner>,
    frames: u32,
    screenshot: Option<PathBuf>,
    gateway_job: Option<GatewayJob>,
    /// How the run ended (an error ends the event loop).
    pub outcome: Result<(), DesktopError>,
}

impl App {
    /// An app over an operator; `script` drives it when given, `screenshot` is written at
    /// exit.
    pub fn new(
        operator: Operator,
        script: Option<ScriptRunner>,
        screenshot: Option<PathBuf>,
    ) -> App {
        let drawer = SceneDrawer::new(operator.scene_dir().map(PathBuf::from));
        App {
            view: operator.view(),
            operator,
            drawer,
            camera: OrbitCamera::default(),
            window: None,
            gfx: None,
            egui_ctx: egui::Context::default(),
            egui_state: None,
            scratch: UiScratch::default(),
            mouse: Mouse::default(),
            script,
            frames: 0,
            screenshot,
            gateway_job: None,
            outcome: Ok(()),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: DesktopError) {
        tracing::error!("{e}");
        self.outcome = Err(e);
        event_loop.exit();
    }

    fn size(&self) -> (u32, u32) {
        self.gfx.as_ref().map_or((1, 1), Gfx::size)
    }

    /// Performs a step the operator clicked; a refusal becomes a status line. The click
    /// tool follows placement.
    fn step(&mut self, step: OperatorStep) -> Option<StepOutcome> {
        match self.operator.apply(step) {
            Ok(outcome) => {
                self.tool_follows(&outcome);
                self.view = self.operator.view();
                Some(outcome)
            }
            Err(e) => {
                self.operator.say(Level::Warn, e.chain());
                self.view = self.operator.view();
                None
            }
        }
    }

    fn tool_follows(&mut self, outcome: &StepOutcome) {
        match outcome {
            StepOutcome::PlacementStarted(_) => self.scratch.tool = ClickTool::Place,
            StepOutcome::Placed { .. } | StepOutcome::PlacementCancelled => {
                self.scratch.tool = ClickTool::Navigate;
            }
            _ => {}
        }
    }

    fn click(&mut self, x: f64, y: f64) {
        let size = self.size();
        let Some((origin, dir)) = self.camera.view().pixel_ray([x, y], size) else {
            return;
        };
        match self.scratch.tool {
            ClickTool::Place => {
                // The ghost goes where the click lands (not where the last hover was).
                let Some(hit) = support_hit(&self.view.scene, &origin, &dir) else {
                    self.operator.say(
                        Level::Warn,
                        "click on the floor or a table to place the robot",
                    );
                    return;
                };
                let yaw = self.view.placement.as_ref().map_or(0.0, |p| p.yaw);
                let (x, y) = (hit.point.x, hit.point.y);
                if self
                    .step(OperatorStep::AimPlacement { x, y, yaw })
                    .is_some()
                {
                    self.step(OperatorStep::ConfirmPlacement);
                }
            }
            ClickTool::Teach => {
                let base = self.view.selected.as_ref().is_some_and(|s| {
                    s.robot.model.embodiment() == orcestra_plan::Embodiment::MobileBase
                });
                let point = if base {
                    support_hit(&self.view.scene, &origin, &dir).map(|h| h.point)
                } else {
                    Some(point_at_depth(&origin, &dir, self.scratch.teach_depth))
                };
                if let Some(p) = point {
                    self.step(OperatorStep::AddWaypoint([p.x, p.y, p.z]));
                }
            }
            ClickTool::Navigate => {}
        }
    }

    fn hover(&mut self, x: f64, y: f64) {
        if self.scratch.tool != ClickTool::Place || self.view.placement.is_none() {
            return;
        }
        let size = self.size();
        let Some((origin, dir)) = self.camera.view().pixel_ray([x, y], size) else {
            return;
        };
        if let Some(hit) = support_hit(&self.view.scene, &origin, &dir) {
            let yaw = self.view.placement.as_ref().map_or(0.0, |p| p.yaw);
            self.step(OperatorStep::AimPlacement {
                x: hit.point.x,
                y: hit.point.y,
                yaw,
            });
        }
    }

    /// The camera moved: boxes over the image sent with the last command no longer apply.
    fn view_moved(&mut self) {
        if !self.view.overlays.image_boxes.is_empty() {
            self.step(OperatorStep::ViewMoved);
        }
    }

    /// Sends the pending language command to the gateway (the current view without
    /// overlays, the scene with that view's camera), or hands a finished request's answer
    /// to the operator.
    fn drive_gateway(&mut self) {
        if let Some(job) = &self.gateway_job {
            let Some(result) = job.poll() else { return };
            let job = self.gateway_job.take().expect("a job is running");
            self.step(match result {
                Ok(response) => OperatorStep::AcceptResponse {
                    command: job.command,
                    response: Box::new(response),
                    camera: Some(Box::new(job.camera)),
                },
                Err(e) => OperatorStep::GatewayFailed(e.to_string()),
            });
            return;
        }
        if self.view.pending_command.is_none() || self.gfx.is_none() {
            return;
        }
        // The size the gateway sends to the VLM (sides multiples of 32 within its pixel
        // budget): rendered at that size, the view goes through without resampling.
        let (w, h) = self.size();
        let size = orcestra_gateway_client::target_size(
            w,
            h,
            orcestra_gateway_client::DEFAULT_MAX_IMAGE_PIXELS,
        );
        let view = self.camera.view();
        let camera = match view.to_scene_camera(size) {
            Ok(c) => c,
            Err(e) => {
                self.step(OperatorStep::GatewayFailed(format!("camera: {e}")));
                return;
            }
        };
        let Some(request) = self.operator.take_gateway_request(camera) else {
            return;
        };
        let Some(gfx) = self.gfx.as_mut() else { return };
        let image = view
            .frame(size)
            .map_err(|e| e.to_string())
            .and_then(|frame| {
                let draw = self
                    .drawer
                    .draw_list(&request.scene, &self.view.robot_states, &Default::default())
                    .map_err(|e| e.to_string())?;
                gfx.view_image(&frame, &draw, size)
                    .map_err(|e| e.to_string())
            })
            .and_then(|img| img.encode_png());
        match image {
            Ok(png) => {
                tracing::info!(url = %request.url, command = %request.command, bytes = png.len(), "language command sent to the gateway");
                let mut scene = request.scene;
                scene.camera = Some(request.camera.clone());
                let plan = PlanRequest::new(scene, &request.command).with_image(png, "image/png");
                self.gateway_job = Some(GatewayJob::spawn(&request.url, plan, request.camera));
            }
            Err(e) => {
                self.step(OperatorStep::GatewayFailed(format!(
                    "rendering the view: {e}"
                )));
            }
        }
    }

    /// Advances the script by a step; `Some(path)` asks for a screenshot this frame, `Err`
    /// ends the run.
    fn drive_script(&mut self, event_loop: &ActiveEventLoop) -> Result<Option<PathBuf>, ()> {
        let Some(script) = self.script.as_mut() else {
            return Ok(None);
        };
        if self.frames < SCRIPT_WARMUP_FRAMES {
            return Ok(None);
        }
        match script.advance(&mut self.operator) {
            ScriptEvent::Waiting => Ok(None),
            ScriptEvent::Performed {
                index,
                step,
                result,
            } => match *result {
                Ok(StepOutcome::CameraRequested { eye, target }) => {
                    self.camera = OrbitCamera::looking(Point3::from(eye), Point3::from(target));
                    Ok(None)
                }
                Ok(StepOutcome::ScreenshotRequested(path)) => Ok(Some(path)),
                Ok(outcome) => {
                    self.tool_follows(&outcome);
                    Ok(None)
                }
                Err(error) => {
                    let e = DesktopError::ScriptStep {
                        step: index + 1,
                        what: format!("{step:?}"),
                        error: Box::new(error),
                    };
                    self.fail(event_loop, e);
                    Err(())
                }
            },
            ScriptEvent::Done => {
                self.script = None;
                let view = self.operator.view();
                if let Some(e) = view.errors().first() {
                    let e = DesktopError::ScriptFailed(format!("error state: {e}"));
                    self.fail(event_loop, e);
                    return Err(());
                }
                match self.screenshot.take() {
                    Some(p) => Ok(Some(p)),
                    None => {
                        event_loop.exit();
                        Ok(None)
                    }
                }
            }
        }
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        self.frames = self.frames.saturating_add(1);
        self.operator.poll();
        self.view = self.operator.view();
        self.drive_gateway();
        let Ok(shot) = self.drive_script(event_loop) else {
            return;
        };
        self.view = self.operator.view();
        let (Some(window), Some(egui_state)) = (self.window.clone(), self.egui_state.as_mut())
        else {
            return;
        };
        let size = self.gfx.as_ref().map_or((1, 1), Gfx::size);
        let camera = self.camera.view();
        let draw = match self.drawer.draw_list(
            &self.view.scene,
            &self.view.robot_states,
            &self.view.overlays,
        ) {
            Ok(d) => d,
            Err(e) => {
                self.operator.say(Level::Error, format!("drawing: {e}"));
                DrawList::default()
            }
        };
        let raw = egui_state.take_egui_input(&window);
        let ppp = self.egui_ctx.pixels_per_point();
        let (view, scratch) = (&self.view, &mut self.scratch);
        let mut steps = Vec::new();
        let out = self.egui_ctx.run_ui(raw, |ui| {
            // Input events reach the first pass only: a click is kept when egui lays out
            // again.
            steps.extend(crate::ui::draw(
                ui, view, scratch, &draw, &camera, size, ppp,
            ));
        });
        egui_state.handle_platform_output(&window, out.platform_output);
        for step in steps {
            self.step(step);
        }
        let mut egui = EguiFrame {
            jobs: self.egui_ctx.tessellate(out.shapes, out.pixels_per_point),
            textures: out.textures_delta,
            pixels_per_point: out.pixels_per_point,
        };
        let view = match camera.frame(size) {
            Ok(v) => v,
            Err(e) => {
                // Never skip a frame (egui's texture uploads would be lost with it): back to
                // the default view, and say why.
                self.operator.say(Level::Warn, format!("camera reset: {e}"));
                self.camera = OrbitCamera::default();
                match self.camera.view().frame(size) {
                    Ok(v) => v,
                    Err(e) => return self.fail(event_loop, DesktopError::Gpu(e.to_string())),
                }
            }
        };
        let Some(gfx) = self.gfx.as_mut() else {
            egui.textures.clear();
            return;
        };
        let result = match &shot {
            Some(path) => gfx.offscreen(&view, &draw, &mut egui).and_then(|img| {
                img.save_png(path)
                    .map_err(|e| DesktopError::Gpu(e.to_string()))?;
                tracing::info!(path = %path.display(), "screenshot written");
                Ok(())
            }),
            None => gfx.present(&view, &draw, &mut egui),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
            return;
        }
        if shot.is_some() && self.script.is_none() {
            event_loop.exit();
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title("orcestra — desktop")
            .with_inner_size(winit::dpi::PhysicalSize::new(1280u32, 800u32));
        let window = match event_loop.create_window(attrs) {
            Ok(w) => Arc::new(w),
            Err(e) => return self.fail(event_loop, DesktopError::Window(e.to_string())),
        };
        let gfx = match Gfx::new(window.clone()) {
            Ok(g) => g,
            Err(e) => return self.fail(event_loop, e),
        };
        self.operator
            .say(Level::Info, format!("GPU: {}", gfx.adapter()));
        let egui_state = egui_winit::State::new(
            self.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gfx.max_texture_side()),
        );
        self.egui_state = Some(egui_state);
        self.gfx = Some(gfx);
        self.window = Some(window);
        event_loop.set_control_flow(ControlFlow::Poll);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let (Some(window), Some(egui_state)) = (self.window.clone(), self.egui_state.as_mut())
        else {
            return;
        };
        let consumed = egui_state.on_window_event(&window, &event).consumed;
        let egui_pointer =
            self.egui_ctx.egui_wants_pointer_input() || self.egui_ctx.is_pointer_over_egui();
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(g) = self.gfx.as_mut() {
                    g.resize(size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            WindowEvent::ModifiersChanged(m) => {
                self.mouse.shift = m.state().shift_key();
                self.mouse.ctrl = m.state().control_key();
            }
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x, position.y);
                if let Some((px, py)) = self.mouse.pos {
                    let (dx, dy) = (x - px, y - py);
                    let h = f64::from(self.size().1);
                    if self.mouse.right || (self.mouse.left && self.mouse.shift) {
                        self.camera.pan(dx, dy, h);
                        // Image-space boxes belong to the view that was sent.
                        self.view_moved();
                    } else if self.mouse.left && self.scratch.tool != ClickTool::Place {
                        self.camera.orbit(dx, dy);
                        self.view_moved();
                    }
                    if let Some((sx, sy)) = self.mouse.press_at
                        && (x - sx).hypot(y - sy) > 4.0
                    {
                        self.mouse.dragged = true;
                    }
                }
                self.mouse.pos = Some((x, y));
                if !egui_pointer {
                    self.hover(x, y);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                if pressed && (consumed || egui_pointer) {
                    return;
                }
                match button {
                    MouseButton::Left => {
                        self.mouse.left = pressed;
                        if pressed {
                            self.mouse.press_at = self.mouse.pos;
                            self.mouse.dragged = false;
                        } else if !self.mouse.dragged
                            && self.mouse.press_at.is_some()
                            && let Some((x, y)) = self.mouse.pos
                        {
                            self.mouse.press_at = None;
                            self.click(x, y);
                        }
                    }
                    MouseButton::Right | MouseButton::Middle => self.mouse.right = pressed,
                    _ => {}
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                if consumed || egui_pointer {
                    return;
                }
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => f64::from(y),
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                if self.scratch.tool == ClickTool::Teach && !self.mouse.ctrl {
                    self.scratch.teach_depth =
                        (self.scratch.teach_depth * 1.06f64.powf(steps)).clamp(0.2, 8.0);
                } else {
                    self.camera.zoom(steps);
                    self.view_moved();
                }
            }
            WindowEvent::KeyboardInput { event, .. }
                if !consumed && event.state == ElementState::Pressed =>
            {
                match event.logical_key {
                    Key::Named(NamedKey::Escape) => {
                        if self.view.placement.is_some() {
                            self.step(OperatorStep::CancelPlacement);
                        }
                        self.scratch.tool = ClickTool::Navigate;
                    }
                    Key::Character(ref c) if c == "q" || c == "e" => {
                        if let Some(p) = self.view.placement.clone() {
                            let d = if c == "q" { 0.1 } else { -0.1 };
                            self.step(OperatorStep::AimPlacement {
                                x: p.position[0],
                                y: p.position[1],
                                yaw: p.yaw + d,
                            });
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }
}
