//! Plots of what an exported robot program will run.
//!
//! Plain data in, image bytes out: [`plot`] draws one row per joint (position, velocity and
//! acceleration against time, with the limits the export works against) and, on the right, the
//! tool-centre-point path seen from the top (x–y) and the side (x–z), or the route of a mobile
//! base. The result is a PNG or an SVG plus a [`PlotLayout`] that says where every panel lies and
//! how its data maps to pixels, so callers and tests can find what was drawn.
//!
//! Pure Rust: the text is rasterised from a font embedded in the binary (no system fonts, no
//! fontconfig, no file access at run time), so the crate also works inside an Android APK.
//! Units: metres, radians, seconds; z up.

#![warn(missing_docs)]

mod draw;
mod encode;
mod error;
mod input;
mod layout;
mod paths;
mod series;
mod style;

use std::path::Path;

pub use error::PlotError;
pub use input::{BasePath, JointKind, JointSeries, MAX_JOINTS, PlotInput, TcpPath};
pub use layout::{Panel, PanelKind, PlotLayout};
pub use style::{
    CURVE_COLOUR, LIMIT_COLOUR, ROUTE_COLOUR, Rgb, SCALED_LIMIT_COLOUR, WAYPOINT_COLOUR,
};

/// The image format [`plot`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PlotFormat {
    /// An 8-bit RGB PNG.
    Png,
    /// An SVG document (text as `<text>` elements, curves as polylines/paths).
    Svg,
}

impl PlotFormat {
    /// The format named by a file's extension (`png` or `svg`, any case), `None` for anything else.
    pub fn from_path(path: &Path) -> Option<PlotFormat> {
        let extension = path.extension()?.to_str()?;
        if extension.eq_ignore_ascii_case("png") {
            Some(PlotFormat::Png)
        } else if extension.eq_ignore_ascii_case("svg") {
            Some(PlotFormat::Svg)
        } else {
            None
        }
    }

    /// The usual file extension of the format, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            PlotFormat::Png => "png",
            PlotFormat::Svg => "svg",
        }
    }
}

/// A drawn plot: the encoded image and where its panels lie.
#[derive(Clone, Debug)]
pub struct Plot {
    /// The encoded image (PNG bytes or UTF-8 SVG text).
    pub bytes: Vec<u8>,
    /// The image size and every panel's plotting area and data ranges.
    pub layout: PlotLayout,
}

/// Draws `input` as an image in `format`.
///
/// The input is checked first (consistent lengths, at least one sample, finite values, sane
/// limits); nothing on the input makes this panic. The output is deterministic: the same input
/// gives the same bytes.
pub fn plot(input: &PlotInput, format: PlotFormat) -> Result<Plot, PlotError> {
    input.validate()?;
    let geometry = layout::Geometry::for_input(input);
    let (bytes, panels) = match format {
        PlotFormat::Png => encode::draw_png(input, &geometry)?,
        PlotFormat::Svg => encode::draw_svg(input, &geometry)?,
    };
    Ok(Plot {
        bytes,
        layout: PlotLayout {
            width: geometry.width,
            height: geometry.height,
            panels,
        },
    })
}
