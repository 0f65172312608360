//! Colours and fonts shared by every panel.

use plotters::style::RGBColor;

/// An 8-bit RGB colour, as it appears in the PNG.
pub type Rgb = [u8; 3];

/// The measured curves: joint position, velocity and acceleration, the TCP path and the
/// predicted tracked path of a base.
pub const CURVE_COLOUR: Rgb = [31, 119, 180];
/// Hard limits from the robot description (position limits, ±v_max, ±a_max): solid lines.
pub const LIMIT_COLOUR: Rgb = [214, 39, 40];
/// The scaled speed limit the export enforces (±rho·v_max): dashed lines.
pub const SCALED_LIMIT_COLOUR: Rgb = [255, 127, 14];
/// Waypoint and route-point markers (numbered dots).
pub const WAYPOINT_COLOUR: Rgb = [44, 160, 44];
/// The straight legs between the route points of a base: dashed lines.
pub const ROUTE_COLOUR: Rgb = [148, 103, 189];

/// The font family every text uses (registered from embedded bytes).
pub(crate) const FONT: &str = "sans-serif";
/// Text colour.
pub(crate) const TEXT: RGBColor = RGBColor(20, 20, 20);
/// Secondary text colour (subtitle, axis descriptions).
pub(crate) const TEXT_DIM: RGBColor = RGBColor(80, 80, 80);
/// Grid lines.
pub(crate) const GRID: RGBColor = RGBColor(225, 225, 225);
/// Grid lines between the bold ones.
pub(crate) const GRID_LIGHT: RGBColor = RGBColor(242, 242, 242);
/// Axis lines.
pub(crate) const AXIS: RGBColor = RGBColor(120, 120, 120);

/// A public colour as a plotters colour.
pub(crate) fn rgb(colour: Rgb) -> RGBColor {
    RGBColor(colour[0], colour[1], colour[2])
}

/// Registers the embedded font once per process (plotters keeps fonts in a global table).
pub(crate) fn register_fonts() -> Result<(), crate::PlotError> {
    use std::sync::OnceLock;
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            FONT,
            plotters::style::FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(crate::PlotError::Drawing(
            "the embedded font could not be loaded".to_owned(),
        ))
    }
}
