//! The two outputs: an RGB bitmap encoded as PNG, and an SVG document.

use plotters::prelude::*;

use crate::layout::Geometry;
use crate::style::register_fonts;
use crate::{Panel, PlotError, PlotInput};

/// Draws into an RGB buffer and encodes it as an 8-bit RGB PNG.
pub(crate) fn draw_png(
    input: &PlotInput,
    geometry: &Geometry,
) -> Result<(Vec<u8>, Vec<Panel>), PlotError> {
    register_fonts()?;
    let (width, height) = (geometry.width, geometry.height);
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    let panels = {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        crate::draw::draw_plot(&root, input, geometry)?
    };
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&rgb)?;
        writer.finish()?;
    }
    Ok((png_bytes, panels))
}

/// Draws into an SVG document.
pub(crate) fn draw_svg(
    input: &PlotInput,
    geometry: &Geometry,
) -> Result<(Vec<u8>, Vec<Panel>), PlotError> {
    register_fonts()?;
    let mut svg = String::new();
    let panels = {
        let root = SVGBackend::with_string(&mut svg, (geometry.width, geometry.height))
            .into_drawing_area();
        crate::draw::draw_plot(&root, input, geometry)?
    };
    Ok((svg.into_bytes(), panels))
}
