//! Drawing the title block and the joint panels on any plotters backend.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::layout::{Cell, Geometry};
use crate::series::{padded_range, thinned, time_range};
use crate::style::{AXIS, FONT, GRID, GRID_LIGHT, TEXT, TEXT_DIM, rgb};
use crate::{
    CURVE_COLOUR, JointSeries, LIMIT_COLOUR, Panel, PanelKind, PlotError, PlotInput, ROUTE_COLOUR,
    SCALED_LIMIT_COLOUR, WAYPOINT_COLOUR,
};

/// A chart with floating-point axes on backend `DB`.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The height of the strip above each panel that holds its title.
pub(crate) const PANEL_TITLE_HEIGHT: u32 = 22;
/// Stroke width of curves and limit lines.
pub(crate) const LINE_WIDTH: u32 = 2;

/// Draws the whole plot on `root` and returns the panels it drew.
pub(crate) fn draw_plot<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    input: &PlotInput,
    geometry: &Geometry,
) -> Result<Vec<Panel>, PlotError> {
    root.fill(&WHITE).map_err(PlotError::drawing)?;
    draw_header(&sub_area(root, geometry.header), input)?;
    let mut panels = Vec::new();
    let last_row = geometry.joint_cells.len().saturating_sub(1);
    for (index, (joint, cells)) in input.joints.iter().zip(&geometry.joint_cells).enumerate() {
        for (kind, cell) in [
            PanelKind::Position,
            PanelKind::Velocity,
            PanelKind::Acceleration,
        ]
        .into_iter()
        .zip(cells)
        {
            let spec = TimePanel::new(input, joint, index, kind, index == last_row);
            panels.push(draw_time_panel(&sub_area(root, *cell), &spec)?);
        }
    }
    for (kind, cell) in &geometry.path_cells {
        panels.push(crate::paths::draw_path_panel(
            &sub_area(root, *cell),
            input,
            *kind,
        )?);
    }
    root.present().map_err(PlotError::drawing)?;
    Ok(panels)
}

/// The part of `root` covered by `cell`.
fn sub_area<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    cell: Cell,
) -> DrawingArea<DB, Shift> {
    root.clone()
        .shrink((cell.x, cell.y), (cell.width, cell.height))
}

/// Title, subtitle and the legend of the line styles.
fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &PlotInput,
) -> Result<(), PlotError> {
    let title = TextStyle::from((FONT, 30)).color(&TEXT);
    let subtitle = TextStyle::from((FONT, 18)).color(&TEXT_DIM);
    area.draw_text(&input.title, &title, (16, 12))
        .map_err(PlotError::drawing)?;
    area.draw_text(&input.subtitle, &subtitle, (16, 52))
        .map_err(PlotError::drawing)?;
    let mut entries = vec![
        (Swatch::Line(CURVE_COLOUR), "planned trajectory / TCP path"),
        (
            Swatch::Line(LIMIT_COLOUR),
            "limit (URDF): q range, ±v_max, ±a_max",
        ),
        (
            Swatch::Dashed(SCALED_LIMIT_COLOUR),
            "export limit ±ρ·v_max (enforced)",
        ),
        (
            Swatch::Dot(WAYPOINT_COLOUR),
            "waypoint / route point, numbered",
        ),
    ];
    if input.base.is_some() {
        entries[0].1 = "planned trajectory / tracked base path";
        entries.push((Swatch::Dashed(ROUTE_COLOUR), "route legs"));
    }
    let label = TextStyle::from((FONT, 16)).color(&TEXT);
    for (index, (swatch, text)) in entries.iter().enumerate() {
        let x = 820 + 390 * (index as i32 % 2);
        let y = 14 + 26 * (index as i32 / 2);
        draw_swatch(area, *swatch, (x, y + 9))?;
        area.draw_text(text, &label, (x + 40, y))
            .map_err(PlotError::drawing)?;
    }
    Ok(())
}

/// How a legend entry looks.
#[derive(Clone, Copy)]
enum Swatch {
    Line([u8; 3]),
    Dashed([u8; 3]),
    Dot([u8; 3]),
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    swatch: Swatch,
    (x, y): (i32, i32),
) -> Result<(), PlotError> {
    let line = |colour| ShapeStyle::from(rgb(colour)).stroke_width(LINE_WIDTH);
    match swatch {
        Swatch::Line(colour) => {
            area.draw(&PathElement::new(vec![(x, y), (x + 32, y)], line(colour)))
        }
        Swatch::Dashed(colour) => {
            for start in [x, x + 13, x + 26] {
                area.draw(&PathElement::new(
                    vec![(start, y), (start + 7, y)],
                    line(colour),
                ))
                .map_err(PlotError::drawing)?;
            }
            Ok(())
        }
        Swatch::Dot(colour) => area.draw(&Circle::new((x + 16, y), 6, rgb(colour).filled())),
    }
    .map_err(PlotError::drawing)
}

/// A horizontal limit line.
struct LimitLine {
    value: f64,
    colour: [u8; 3],
    dashed: bool,
}

/// What one panel against time shows.
struct TimePanel<'a> {
    kind: PanelKind,
    joint: usize,
    title: String,
    unit: String,
    times_s: &'a [f64],
    values: &'a [f64],
    limits: Vec<LimitLine>,
    /// Whether to write the time axis description under the panel.
    time_desc: bool,
}

impl<'a> TimePanel<'a> {
    fn new(
        input: &'a PlotInput,
        joint: &'a JointSeries,
        index: usize,
        kind: PanelKind,
        time_desc: bool,
    ) -> TimePanel<'a> {
        let unit = joint.kind.position_unit();
        let solid = |value| LimitLine {
            value,
            colour: LIMIT_COLOUR,
            dashed: false,
        };
        let symmetric = |limit: f64, colour, dashed| {
            [limit, -limit].map(|value| LimitLine {
                value,
                colour,
                dashed,
            })
        };
        let (what, unit, values, limits) = match kind {
            PanelKind::Position => {
                let limits = vec![solid(joint.lower), solid(joint.upper)];
                ("position", unit.to_owned(), &joint.positions, limits)
            }
            PanelKind::Velocity => {
                let mut limits = Vec::new();
                if let Some(scaled) = joint.scaled_velocity_limit {
                    limits.extend(symmetric(scaled, SCALED_LIMIT_COLOUR, true));
                }
                limits.extend(symmetric(joint.velocity_limit, LIMIT_COLOUR, false));
                ("velocity", format!("{unit}/s"), &joint.velocities, limits)
            }
            _ => {
                let limits = joint
                    .acceleration_limit
                    .map(|limit| symmetric(limit, LIMIT_COLOUR, false).into_iter().collect())
                    .unwrap_or_default();
                (
                    "acceleration",
                    format!("{unit}/s²"),
                    &joint.accelerations,
                    limits,
                )
            }
        };
        TimePanel {
            kind,
            joint: index,
            title: format!("{}  ·  {what} [{unit}]", joint.name),
            unit,
            times_s: &input.times_s,
            values,
            limits: limits.into_iter().filter(|l| l.value.is_finite()).collect(),
            time_desc,
        }
    }
}

/// Draws one panel against time: grid, limit lines, the curve.
fn draw_time_panel<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    spec: &TimePanel<'_>,
) -> Result<Panel, PlotError> {
    let (title_area, body) = cell.split_vertically(PANEL_TITLE_HEIGHT);
    let title = TextStyle::from((FONT, 16)).color(&TEXT);
    title_area
        .draw_text(&spec.title, &title, (74, 4))
        .map_err(PlotError::drawing)?;
    let x_range = time_range(spec.times_s);
    let limit_values: Vec<f64> = spec.limits.iter().map(|limit| limit.value).collect();
    let y_range = padded_range(spec.values.iter().copied(), &limit_values, 0.08, 1e-3);
    let mut chart = ChartBuilder::on(&body)
        .margin_top(4)
        .margin_left(8)
        .margin_right(14)
        .x_label_area_size(if spec.time_desc { 38 } else { 22 })
        .y_label_area_size(62)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(PlotError::drawing)?;
    let time_desc = if spec.time_desc { "time [s]" } else { "" };
    draw_mesh(&mut chart, time_desc, &spec.unit)?;
    for limit in &spec.limits {
        let ends = [(x_range.0, limit.value), (x_range.1, limit.value)];
        draw_line(&mut chart, &ends, limit.colour, limit.dashed)?;
    }
    let columns = usize::try_from(chart.plotting_area().dim_in_pixel().0).unwrap_or(1);
    let points = thinned(spec.times_s, spec.values, columns);
    draw_line(&mut chart, &points, CURVE_COLOUR, false)?;
    Ok(panel_of(
        &chart,
        spec.kind,
        Some(spec.joint),
        x_range,
        y_range,
    ))
}

/// Grid, axes, tick labels and axis descriptions.
pub(crate) fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), PlotError> {
    let labels = TextStyle::from((FONT, 13)).color(&TEXT);
    let desc = TextStyle::from((FONT, 14)).color(&TEXT_DIM);
    chart
        .configure_mesh()
        .x_labels(7)
        .y_labels(5)
        .max_light_lines(2)
        .label_style(labels)
        .axis_desc_style(desc)
        .x_desc(x_desc)
        .y_desc(y_desc)
        .bold_line_style(GRID)
        .light_line_style(GRID_LIGHT)
        .axis_style(AXIS)
        .y_label_formatter(&|value| format_tick(*value))
        .x_label_formatter(&|value| format_tick(*value))
        .draw()
        .map_err(PlotError::drawing)
}

/// A tick label: short, no `-0`.
fn format_tick(value: f64) -> String {
    let value = if value.abs() < 1e-12 { 0.0 } else { value };
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-3..1e5).contains(&magnitude) {
        format!("{value:.1e}")
    } else if magnitude >= 100.0 {
        format!("{value:.0}")
    } else {
        let text = format!("{value:.3}");
        let text = text.trim_end_matches('0').trim_end_matches('.');
        text.to_owned()
    }
}

/// A polyline through `points` in `colour`, solid or dashed.
pub(crate) fn draw_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    points: &[(f64, f64)],
    colour: [u8; 3],
    dashed: bool,
) -> Result<(), PlotError> {
    let style = ShapeStyle::from(rgb(colour)).stroke_width(LINE_WIDTH);
    let drawn = if dashed {
        chart.draw_series(DashedLineSeries::new(points.iter().copied(), 9, 6, style))
    } else {
        chart.draw_series(LineSeries::new(points.iter().copied(), style))
    };
    drawn.map(|_| ()).map_err(PlotError::drawing)
}

/// The public description of a drawn chart.
pub(crate) fn panel_of<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    kind: PanelKind,
    joint: Option<usize>,
    x_range: (f64, f64),
    y_range: (f64, f64),
) -> Panel {
    let (columns, rows) = chart.plotting_area().get_pixel_range();
    Panel {
        kind,
        joint,
        area: [columns.start, rows.start, columns.end - 1, rows.end - 1],
        x_range,
        y_range,
    }
}

#[cfg(test)]
mod tests {
    use super::format_tick;

    #[test]
    fn ticks_are_short() {
        assert_eq!(format_tick(1.5), "1.5");
        assert_eq!(format_tick(-0.0), "0");
        assert_eq!(format_tick(2.0), "2");
        assert_eq!(format_tick(0.125), "0.125");
        assert_eq!(format_tick(250.0), "250");
        assert_eq!(format_tick(2.5e-5), "2.5e-5");
    }
}
