//! The path views: the TCP from the top and the side, a base's route from the top.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{PANEL_TITLE_HEIGHT, draw_line, draw_mesh, panel_of};
use crate::series::{equal_scale_ranges, padded_range};
use crate::style::{FONT, TEXT, rgb};
use crate::{CURVE_COLOUR, Panel, PanelKind, PlotError, PlotInput, ROUTE_COLOUR, WAYPOINT_COLOUR};

/// Radius of a waypoint dot in pixels.
pub(crate) const WAYPOINT_RADIUS: i32 = 6;

/// What one path view shows, in the view's own (horizontal, vertical) coordinates.
struct PathView {
    title: String,
    x_desc: &'static str,
    y_desc: &'static str,
    /// The main path (TCP path or tracked base path), solid.
    path: Vec<(f64, f64)>,
    /// Dashed legs between the markers (a base's route), if any.
    legs: Vec<(f64, f64)>,
    /// Numbered markers.
    markers: Vec<(f64, f64)>,
}

impl PathView {
    fn new(input: &PlotInput, kind: PanelKind) -> PathView {
        let top = |p: &[f64; 3]| (p[0], p[1]);
        let side = |p: &[f64; 3]| (p[0], p[2]);
        let flat = |p: &[f64; 2]| (p[0], p[1]);
        let empty = || PathView {
            title: String::new(),
            x_desc: "x [m]",
            y_desc: "y [m]",
            path: Vec::new(),
            legs: Vec::new(),
            markers: Vec::new(),
        };
        match (kind, &input.tcp, &input.base) {
            (PanelKind::TcpTop, Some(tcp), _) => PathView {
                title: format!("TCP from the top (x–y) in {}", tcp.frame),
                path: tcp.points.iter().map(top).collect(),
                markers: tcp.waypoints.iter().map(top).collect(),
                ..empty()
            },
            (PanelKind::TcpSide, Some(tcp), _) => PathView {
                title: format!("TCP from the side (x–z) in {}", tcp.frame),
                y_desc: "z [m]",
                path: tcp.points.iter().map(side).collect(),
                markers: tcp.waypoints.iter().map(side).collect(),
                ..empty()
            },
            (PanelKind::Route, _, Some(base)) => PathView {
                title: format!("base route from the top (x–y) in {}", base.frame),
                path: base.tracked.iter().map(flat).collect(),
                legs: base.route.iter().map(flat).collect(),
                markers: base.route.iter().map(flat).collect(),
                ..empty()
            },
            _ => empty(),
        }
    }
}

/// Draws one path view with equal scale on both axes and returns its panel.
pub(crate) fn draw_path_panel<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    input: &PlotInput,
    kind: PanelKind,
) -> Result<Panel, PlotError> {
    let view = PathView::new(input, kind);
    let (title_area, body) = cell.split_vertically(PANEL_TITLE_HEIGHT + 6);
    let title = TextStyle::from((FONT, 16)).color(&TEXT);
    title_area
        .draw_text(&view.title, &title, (84, 8))
        .map_err(PlotError::drawing)?;
    let all = view.path.iter().chain(&view.markers);
    let x_bounds = padded_range(all.clone().map(|p| p.0), &[], 0.08, 0.1);
    let y_bounds = padded_range(all.map(|p| p.1), &[], 0.08, 0.1);
    let builder = || {
        let mut builder = ChartBuilder::on(&body);
        builder
            .margin_top(4)
            .margin_left(8)
            .margin_right(20)
            .x_label_area_size(40)
            .y_label_area_size(72);
        builder
    };
    // A first chart only to learn the plotting area's size; nothing is drawn on it.
    let probe = builder()
        .build_cartesian_2d(x_bounds.0..x_bounds.1, y_bounds.0..y_bounds.1)
        .map_err(PlotError::drawing)?;
    let (columns, rows) = probe.plotting_area().get_pixel_range();
    let (x_range, y_range) = equal_scale_ranges(
        x_bounds,
        y_bounds,
        columns.end - 1 - columns.start,
        rows.end - 1 - rows.start,
    );
    let mut chart = builder()
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(PlotError::drawing)?;
    draw_mesh(&mut chart, view.x_desc, view.y_desc)?;
    if view.legs.len() > 1 {
        draw_line(&mut chart, &view.legs, ROUTE_COLOUR, true)?;
    }
    if !view.path.is_empty() {
        draw_line(&mut chart, &view.path, CURVE_COLOUR, false)?;
    }
    draw_markers(&mut chart, &view.markers)?;
    Ok(panel_of(&chart, kind, None, x_range, y_range))
}

/// Filled dots numbered 1..n, the number above and to the right of its dot.
fn draw_markers<DB: DrawingBackend>(
    chart: &mut crate::draw::Chart<'_, DB>,
    markers: &[(f64, f64)],
) -> Result<(), PlotError> {
    let dot = rgb(WAYPOINT_COLOUR).filled();
    let number = TextStyle::from((FONT, 15)).color(&TEXT);
    chart
        .draw_series(markers.iter().enumerate().map(|(index, point)| {
            EmptyElement::at(*point)
                + Circle::new((0, 0), WAYPOINT_RADIUS, dot)
                + Text::new(format!("{}", index + 1), (7, -20), number.clone())
        }))
        .map(|_| ())
        .map_err(PlotError::drawing)
}
