//! The winit application: events → camera, tools and egui; one frame per redraw.

use std::path::PathBuf;
use std::sync::Arc;

use orcestra_render::{DrawList, SceneDrawer};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use orcestra_operator::picking::{point_at_depth, support_hit};
use orcestra_operator::{AppState, Level, Tool};

use crate::DesktopError;
use crate::gfx::{EguiFrame, Gfx};
use crate::language::GatewayJob;
use crate::orbit::OrbitCamera;
use crate::script::{ScriptAction, ScriptRunner};
use crate::ui::UiScratch;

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

/// The application driven by winit.
pub struct App {
    state: AppState,
    drawer: SceneDrawer,
    camera: OrbitCamera,
    window: Option<Arc<Window>>,
    gfx: Option<Gfx>,
    egui_ctx: egui::Context,
    egui_state: Option<egui_winit::State>,
    scratch: UiScratch,
    mouse: Mouse,
    script: Option<ScriptRunner>,
    screenshot: Option<PathBuf>,
    gateway_job: Option<GatewayJob>,
    /// How the run ended (an error ends the event loop).
    pub outcome: Result<(), DesktopError>,
}

impl App {
    /// An app over a state; `script` drives it when given, `screenshot` is written at exit.
    pub fn new(state: AppState, script: Option<ScriptRunner>, screenshot: Option<PathBuf>) -> App {
        let drawer = SceneDrawer::new(state.scene_dir.clone());
        App {
            state,
            drawer,
            camera: OrbitCamera::default(),
            window: None,
            gfx: None,
            egui_ctx: egui::Context::default(),
            egui_state: None,
            scratch: UiScratch::default(),
            mouse: Mouse::default(),
            script,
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

    fn click(&mut self, x: f64, y: f64) {
        let size = self.size();
        let Some((origin, dir)) = self.camera.view().pixel_ray([x, y], size) else {
            return;
        };
        match self.state.tool {
            Tool::Place => {
                // The ghost goes where the click lands (not where the last hover was).
                let Some(hit) = support_hit(&self.state.scene, &origin, &dir) else {
                    self.state.say(
                        Level::Warn,
                        "click on the floor or a table to place the robot",
                    );
                    return;
                };
                let yaw = self.state.placement.as_ref().map_or(0.0, |p| p.yaw);
                self.state.update_placement(hit.point.x, hit.point.y, yaw);
                let r = self.state.confirm_placement().map(|_| ());
                if let Err(e) = r {
                    self.state.say(Level::Warn, e);
                }
            }
            Tool::Teach => {
                let scout = self
                    .state
                    .selected_robot()
                    .is_some_and(|r| r.model.embodiment() == orcestra_plan::Embodiment::MobileBase);
                let point = if scout {
                    support_hit(&self.state.scene, &origin, &dir).map(|h| h.point)
                } else {
                    Some(point_at_depth(&origin, &dir, self.state.teach_depth))
                };
                if let Some(p) = point
                    && let Err(e) = self.state.add_waypoint(p)
                {
                    self.state.say(Level::Warn, e);
                }
            }
            Tool::Navigate => {}
        }
    }

    fn hover(&mut self, x: f64, y: f64) {
        if self.state.tool != Tool::Place {
            return;
        }
        let size = self.size();
        let Some((origin, dir)) = self.camera.view().pixel_ray([x, y], size) else {
            return;
        };
        if let Some(hit) = support_hit(&self.state.scene, &origin, &dir) {
            let yaw = self.state.placement.as_ref().map_or(0.0, |p| p.yaw);
            self.state.update_placement(hit.point.x, hit.point.y, yaw);
        }
    }

    /// Sends a pending language command to the gateway (the current view without overlays,
    /// the scene with that view's camera), or hands a finished request's answer over.
    fn drive_gateway(&mut self) {
        if let Some(job) = &self.gateway_job {
            let Some(result) = job.poll() else { return };
            let job = self.gateway_job.take().expect("a job is running");
            match result {
                Ok(response) => {
                    if let Err(e) =
                        self.state
                            .accept_response(&job.command, &response, Some(job.camera))
                    {
                        self.state.say(Level::Warn, e);
                    }
                }
                Err(e) => self.state.command_failed(&e),
            }
            return;
        }
        let (Some(command), Some(url)) = (
            self.state.pending_command.clone(),
            self.state.gateway_url.clone(),
        ) else {
            return;
        };
        let Some(gfx) = self.gfx.as_mut() else { return };
        // The size the gateway sends to the VLM (sides multiples of 32 within its pixel
        // budget): rendered at that size, the view goes through without resampling.
        let (w, h) = gfx.size();
        let size = orcestra_gateway_client::target_size(
            w,
            h,
            orcestra_gateway_client::DEFAULT_MAX_IMAGE_PIXELS,
        );
        let view = self.camera.view();
        let camera = match view.to_scene_camera(size) {
            Ok(c) => c,
            Err(e) => return self.state.command_failed(&format!("camera: {e}")),
        };
        let scene = self.state.drawn_scene().into_owned();
        let image = view
            .frame(size)
            .map_err(|e| e.to_string())
            .and_then(|frame| {
                let draw = self
                    .drawer
                    .draw_list(&scene, &self.state.robot_states(), &Default::default())
                    .map_err(|e| e.to_string())?;
                gfx.view_image(&frame, &draw, size)
                    .map_err(|e| e.to_string())
            })
            .and_then(|img| img.encode_png());
        match image {
            Ok(png) => {
                tracing::info!(%url, %command, bytes = png.len(), "language command sent to the gateway");
                self.gateway_job = Some(GatewayJob::spawn(&url, &command, scene, camera, png));
            }
            Err(e) => self
                .state
                .command_failed(&format!("rendering the view: {e}")),
        }
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        self.state.poll_execution();
        self.drive_gateway();
        let mut shot = None;
        if let Some(script) = self.script.as_mut() {
            match script.advance(&mut self.state, &mut self.camera) {
                ScriptAction::Continue => {}
                ScriptAction::Screenshot(p) => shot = Some(p),
                ScriptAction::Done => {
                    self.script = None;
                    if let Some(p) = self.screenshot.take() {
                        shot = Some(p);
                    }
                    if let Some(e) = self.state.errors().first() {
                        let e = DesktopError::ScriptFailed(format!("error state: {e}"));
                        self.fail(event_loop, e);
                        return;
                    }
                    if shot.is_none() {
                        event_loop.exit();
                    }
                }
                ScriptAction::Failed(e) => {
                    self.fail(event_loop, DesktopError::ScriptFailed(e));
                    return;
                }
            }
        }
        let (Some(window), Some(egui_state)) = (self.window.clone(), self.egui_state.as_mut())
        else {
            return;
        };
        let size = self.gfx.as_ref().map_or((1, 1), Gfx::size);
        let camera = self.camera.view();
        let scene = self.state.drawn_scene().into_owned();
        let states = self.state.robot_states();
        let overlays = self.state.overlays();
        let draw = match self.drawer.draw_list(&scene, &states, &overlays) {
            Ok(d) => d,
            Err(e) => {
                self.state.say(Level::Error, format!("drawing: {e}"));
                DrawList::default()
            }
        };
        let raw = egui_state.take_egui_input(&window);
        let ppp = self.egui_ctx.pixels_per_point();
        let (state, scratch) = (&mut self.state, &mut self.scratch);
        let out = self.egui_ctx.run_ui(raw, |ui| {
            crate::ui::draw(ui, state, scratch, &draw, &camera, size, ppp)
        });
        egui_state.handle_platform_output(&window, out.platform_output);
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
                self.state.say(Level::Warn, format!("camera reset: {e}"));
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
        self.state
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
                        self.state.image_boxes.clear();
                    } else if self.mouse.left && self.state.tool != Tool::Place {
                        self.camera.orbit(dx, dy);
                        self.state.image_boxes.clear();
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
                if self.state.tool == Tool::Teach && !self.mouse.ctrl {
                    self.state.teach_depth =
                        (self.state.teach_depth * 1.06f64.powf(steps)).clamp(0.2, 8.0);
                } else {
                    self.camera.zoom(steps);
                    self.state.image_boxes.clear();
                }
            }
            WindowEvent::KeyboardInput { event, .. }
                if !consumed && event.state == ElementState::Pressed =>
            {
                match event.logical_key {
                    Key::Named(NamedKey::Escape) => {
                        self.state.cancel_placement();
                        self.state.tool = Tool::Navigate;
                    }
                    Key::Character(ref c) if c == "q" || c == "e" => {
                        if let Some(p) = self.state.placement.clone() {
                            let d = if c == "q" { 0.1 } else { -0.1 };
                            self.state
                                .update_placement(p.position[0], p.position[1], p.yaw + d);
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
