//! The headset's world-space panels: each [`PanelKind`] is drawn by its own fixed-size
//! `egui::Context` (no window) into a texture shown on a quad. The caller turns its
//! controller ray's hit on a quad into a [`PanelInput`] (uv and trigger), calls
//! [`HeadsetPanels::run`] once per panel and frame, performs the returned steps on the
//! operator and paints the output with [`crate::PanelPainter`].

mod command;
mod main_panel;
mod preview;

use orcestra_operator::{OperatorStep, OperatorView};

use crate::{Collect, PanelState};

pub use command::{BACKSPACE, CLEAR, ENTER, PREDEFINED_COMMANDS, PUSH_TO_TALK, SPACE};
pub use main_panel::MainTab;

/// The world-space panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PanelKind {
    /// Tabs: placement, robot control, teaching, episodes.
    Main,
    /// Predefined commands, the virtual keyboard, push-to-talk.
    Command,
    /// The plan's status, the reasons of a rejection, Confirm / Cancel.
    Preview,
    /// Desktop / VR / MR and the host's status line.
    Mode,
}

impl PanelKind {
    /// Every panel, in drawing order.
    pub const ALL: [PanelKind; 4] = [
        PanelKind::Main,
        PanelKind::Command,
        PanelKind::Preview,
        PanelKind::Mode,
    ];

    /// The panel texture's size, pixels (width, height).
    pub fn size_px(self) -> [u32; 2] {
        match self {
            PanelKind::Main => [1024, 768],
            PanelKind::Command => [1024, 512],
            PanelKind::Preview => [768, 384],
            PanelKind::Mode => [768, 128],
        }
    }

    /// The panel quad's size in the world, metres (width, height): the same pixel density
    /// (about 2.1 px per mm) on every panel.
    pub fn size_m(self) -> [f32; 2] {
        panel_size_m(self)
    }

    /// Pixels per egui point: text at 14 points is about 1 cm tall on the quad.
    pub fn pixels_per_point(self) -> f32 {
        1.5
    }

    /// The panel's size in egui points.
    pub fn size_points(self) -> egui::Vec2 {
        let [w, h] = self.size_px();
        egui::vec2(w as f32, h as f32) / self.pixels_per_point()
    }

    pub(crate) fn index(self) -> usize {
        match self {
            PanelKind::Main => 0,
            PanelKind::Command => 1,
            PanelKind::Preview => 2,
            PanelKind::Mode => 3,
        }
    }
}

/// The panel quad's size in the world, metres (width, height).
pub fn panel_size_m(kind: PanelKind) -> [f32; 2] {
    match kind {
        PanelKind::Main => [0.48, 0.36],
        PanelKind::Command => [0.48, 0.24],
        PanelKind::Preview => [0.36, 0.18],
        PanelKind::Mode => [0.36, 0.06],
    }
}

/// How the headset shows the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Leave the headset for the desktop window.
    Desktop,
    /// Virtual reality: the scene's own floor and surroundings.
    Vr,
    /// Mixed reality: the twins over the passthrough camera image.
    Mr,
}

/// The pointer on a panel this frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PanelInput {
    /// Where the controller ray hits the quad: (0, 0) top left, (1, 1) bottom right; `None`
    /// (or outside the quad, or not finite) when it misses.
    pub pointer_uv: Option<[f32; 2]>,
    /// Whether the trigger is pressed.
    pub pressed: bool,
    /// Monotonic time, s (for clicks, drags and animations).
    pub time_s: f64,
}

/// What the host tells the panels.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelStatus {
    /// The mode shown now.
    pub mode: Mode,
    /// The host's status line (e.g. "MR unavailable: the runtime offers no passthrough,
    /// showing VR").
    pub line: String,
    /// The voice path's state line (e.g. "recording…", "transcribing…"), if any.
    pub voice: Option<String>,
}

impl Default for PanelStatus {
    fn default() -> Self {
        PanelStatus {
            mode: Mode::Vr,
            line: String::new(),
            voice: None,
        }
    }
}

/// A labelled widget of the last layout, in the panel's uv (0..1, top-left origin).
#[derive(Debug, Clone, PartialEq)]
pub struct WidgetUv {
    /// The label (a button's text).
    pub label: String,
    /// Top-left corner, uv.
    pub min: [f32; 2],
    /// Bottom-right corner, uv.
    pub max: [f32; 2],
}

impl WidgetUv {
    /// The widget's centre, uv.
    pub fn center(&self) -> [f32; 2] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
        ]
    }
}

/// One panel's frame: the steps clicked, the host's requests, and egui's paint data for
/// [`crate::PanelPainter::paint`] (every output must be painted: texture updates such as
/// the font atlas come only once).
#[derive(Debug)]
pub struct PanelOutput {
    /// The panel.
    pub kind: PanelKind,
    /// Operator steps clicked, in order.
    pub steps: Vec<OperatorStep>,
    /// A mode button was clicked.
    pub mode_request: Option<Mode>,
    /// The push-to-talk button is held (the caller records audio while it is).
    pub push_to_talk: bool,
    /// egui texture changes (font atlas).
    pub textures_delta: egui::TexturesDelta,
    /// Tessellated primitives, points.
    pub primitives: Vec<egui::ClippedPrimitive>,
    /// Pixels per point of the primitives.
    pub pixels_per_point: f32,
    /// Labelled widgets (buttons, sliders, keys) where they were laid out.
    pub widgets: Vec<WidgetUv>,
    /// Whether the pointer is over a labelled widget (for a haptic tick).
    pub hovering: bool,
}

impl PanelOutput {
    /// The centre (uv) of the first widget labelled `label`.
    pub fn widget_uv(&self, label: &str) -> Option<[f32; 2]> {
        self.widgets
            .iter()
            .find(|w| w.label == label)
            .map(WidgetUv::center)
    }
}

/// One panel's egui context and what its pointer did last frame.
struct Surface {
    ctx: egui::Context,
    pointer: Option<egui::Pos2>,
    pressed: bool,
}

impl Surface {
    fn new() -> Surface {
        // The scale comes with each frame's input (`native_pixels_per_point`): a zoom set
        // on the context would replace the first frame's screen rectangle.
        Surface {
            ctx: egui::Context::default(),
            pointer: None,
            pressed: false,
        }
    }

    /// egui's input for this frame: pointer moves and trigger transitions.
    fn raw_input(&mut self, kind: PanelKind, input: PanelInput) -> egui::RawInput {
        let size = kind.size_points();
        let mut raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
            time: input.time_s.is_finite().then_some(input.time_s),
            focused: true,
            ..Default::default()
        };
        if let Some(v) = raw.viewports.get_mut(&egui::ViewportId::ROOT) {
            v.native_pixels_per_point = Some(kind.pixels_per_point());
        } else {
            raw.viewports.insert(
                egui::ViewportId::ROOT,
                egui::ViewportInfo {
                    native_pixels_per_point: Some(kind.pixels_per_point()),
                    ..Default::default()
                },
            );
        }
        let pos = input
            .pointer_uv
            .filter(|[u, v]| (0.0..=1.0).contains(u) && (0.0..=1.0).contains(v))
            .map(|[u, v]| egui::pos2(u * size.x, v * size.y));
        let button = |pos, pressed| egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::default(),
        };
        match pos {
            Some(p) => {
                if self.pointer != Some(p) {
                    raw.events.push(egui::Event::PointerMoved(p));
                }
                if input.pressed != self.pressed {
                    raw.events.push(button(p, input.pressed));
                }
                self.pressed = input.pressed;
            }
            None => {
                if let Some(last) = self.pointer {
                    if self.pressed {
                        raw.events.push(button(last, false));
                    }
                    raw.events.push(egui::Event::PointerGone);
                }
                self.pressed = false;
            }
        }
        self.pointer = pos;
        raw
    }
}

/// The headset's panels: one egui context per panel, so that tabs, scroll positions and
/// the keyboard's text persist from frame to frame.
pub struct HeadsetPanels {
    surfaces: [Surface; 4],
    /// Jog steps, episode path and the command being typed.
    pub state: PanelState,
    /// The main panel's tab.
    pub tab: MainTab,
    /// Placement nudge step, m.
    pub nudge_step: f64,
    /// Episode files the Episodes tab offers (the host may make them absolute).
    pub episode_slots: Vec<String>,
}

impl std::fmt::Debug for HeadsetPanels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeadsetPanels")
            .field("state", &self.state)
            .field("tab", &self.tab)
            .field("nudge_step", &self.nudge_step)
            .field("episode_slots", &self.episode_slots)
            .finish_non_exhaustive()
    }
}

impl Default for HeadsetPanels {
    fn default() -> Self {
        Self::new()
    }
}

impl HeadsetPanels {
    /// Fresh panels (the main panel on its placement tab, an empty keyboard line).
    pub fn new() -> HeadsetPanels {
        HeadsetPanels {
            surfaces: [(); 4].map(|()| Surface::new()),
            state: PanelState::default(),
            tab: MainTab::Place,
            nudge_step: 0.05,
            episode_slots: ["episode-1.json", "episode-2.json", "episode-3.json"]
                .map(String::from)
                .to_vec(),
        }
    }

    /// Runs one panel for one frame: the pointer becomes egui events, the panel is laid
    /// out from `view` and `status`, and what was clicked comes back with the paint data.
    pub fn run(
        &mut self,
        kind: PanelKind,
        view: &OperatorView,
        input: PanelInput,
        status: &PanelStatus,
    ) -> PanelOutput {
        let surface = &mut self.surfaces[kind.index()];
        let raw = surface.raw_input(kind, input);
        let ctx = surface.ctx.clone();
        let mut out = Collect::default();
        let mut extra = Extra::default();
        let (state, tab, nudge) = (&mut self.state, &mut self.tab, &mut self.nudge_step);
        let slots = &self.episode_slots;
        let full = ctx.run_ui(raw, |ui| {
            // Clicks arrive in the first pass only; a discarded pass lays out again.
            out.widgets.clear();
            egui::CentralPanel::default().show(ui, |ui| match kind {
                PanelKind::Main => main_panel::show(ui, view, state, (tab, nudge, slots), &mut out),
                PanelKind::Command => command::show(ui, view, state, status, &mut out, &mut extra),
                PanelKind::Preview => preview::show(ui, view, &mut out),
                PanelKind::Mode => preview::mode_row(ui, status, &mut out, &mut extra),
            });
        });
        let size = kind.size_points();
        let widgets = out
            .widgets
            .iter()
            .map(|w| WidgetUv {
                label: w.label.clone(),
                min: [w.rect.min.x / size.x, w.rect.min.y / size.y],
                max: [w.rect.max.x / size.x, w.rect.max.y / size.y],
            })
            .collect();
        let hovering = surface
            .pointer
            .is_some_and(|p| out.widgets.iter().any(|w| w.rect.contains(p)));
        PanelOutput {
            kind,
            steps: out.steps,
            mode_request: extra.mode_request,
            push_to_talk: extra.push_to_talk,
            primitives: ctx.tessellate(full.shapes, full.pixels_per_point),
            textures_delta: full.textures_delta,
            pixels_per_point: full.pixels_per_point,
            widgets,
            hovering,
        }
    }
}

/// What a panel reports besides operator steps.
#[derive(Debug, Default)]
struct Extra {
    mode_request: Option<Mode>,
    push_to_talk: bool,
}
