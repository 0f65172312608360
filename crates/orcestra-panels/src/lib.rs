//! The operator's egui panels, window-free: the same sections (catalogue and placement,
//! robot control, teaching and the plan, episodes, commands, status) drawn from an
//! [`orcestra_operator::OperatorView`] in the desktop window ([`desktop`]) and on the
//! headset's world-space panels ([`headset`]), which [`PanelPainter`] renders into
//! textures for quads. Panels never change the operator: they return the
//! [`orcestra_operator::OperatorStep`]s clicked.

mod collect;
pub mod desktop;
pub mod headset;
pub mod labels;
mod painter;
pub mod sections;

pub use collect::{Collect, WidgetRect};
pub use headset::{
    HeadsetPanels, MainTab, Mode, PanelInput, PanelKind, PanelOutput, PanelStatus, WidgetUv,
    panel_size_m,
};
pub use painter::{PANEL_FORMAT, PainterError, PanelPainter};
pub use sections::PanelState;
