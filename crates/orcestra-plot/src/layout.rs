//! Where things go: the image size, the cells of the panels, and the data-to-pixel mapping.

use serde::{Deserialize, Serialize};

use crate::PlotInput;

/// The image width in pixels.
pub(crate) const WIDTH: u32 = 1600;
/// The height of the title block (title, subtitle, legend).
pub(crate) const HEADER_HEIGHT: u32 = 96;
/// The height of one joint row.
pub(crate) const ROW_HEIGHT: u32 = 170;
/// The width of the path column on the right when there are joint rows too.
const PATH_COLUMN_WIDTH: u32 = 520;
/// The least height of one path view stacked in the path column.
const PATH_VIEW_MIN_HEIGHT: u32 = 400;
/// The least height of the body when the path views stand side by side (no joints).
const SIDE_BY_SIDE_MIN_HEIGHT: u32 = 620;
/// Blank space under the last row.
const BOTTOM_MARGIN: u32 = 8;

/// The size of the image and the positions of its panels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlotLayout {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Every panel drawn: the joint panels row by row (position, velocity, acceleration), then
    /// the path views.
    pub panels: Vec<Panel>,
}

impl PlotLayout {
    /// The panel of `kind`, for `joint` (its index in [`PlotInput::joints`]) where it is a joint
    /// panel.
    pub fn panel(&self, kind: PanelKind, joint: Option<usize>) -> Option<&Panel> {
        self.panels
            .iter()
            .find(|panel| panel.kind == kind && panel.joint == joint)
    }
}

/// What one panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PanelKind {
    /// A joint's position against time, with its position limits.
    Position,
    /// A joint's velocity against time, with ±v_max (solid) and ±rho·v_max (dashed).
    Velocity,
    /// A joint's acceleration against time, with ±a_max when known.
    Acceleration,
    /// The TCP path from the top: x to the right, y up, equal scale.
    TcpTop,
    /// The TCP path from the side: x to the right, z up, equal scale.
    TcpSide,
    /// A base's route and tracked path from the top: x to the right, y up, equal scale.
    Route,
}

/// One panel: its plotting area in the image and the data ranges it spans.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Panel {
    /// What the panel shows.
    pub kind: PanelKind,
    /// The joint index for joint panels, `None` for path views.
    pub joint: Option<usize>,
    /// The plotting area in pixels, `[x0, y0, x1, y1]`, both corners inclusive: `x_range.0`
    /// maps to column `x0`, `y_range.1` (the top) to row `y0`.
    pub area: [i32; 4],
    /// The data range along the horizontal axis (seconds or metres), low to high.
    pub x_range: (f64, f64),
    /// The data range along the vertical axis, low to high.
    pub y_range: (f64, f64),
}

impl Panel {
    /// The pixel (column, row) of data point (`x`, `y`): the same mapping the drawing used.
    pub fn to_pixel(&self, x: f64, y: f64) -> (i32, i32) {
        let [x0, y0, x1, y1] = self.area;
        (
            map_axis(x, self.x_range, (x0, x1)),
            map_axis(y, self.y_range, (y1, y0)),
        )
    }

    /// The data point at the centre of pixel (`column`, `row`), the inverse of
    /// [`Panel::to_pixel`] up to rounding.
    pub fn from_pixel(&self, column: i32, row: i32) -> (f64, f64) {
        let [x0, y0, x1, y1] = self.area;
        let along = |pixel: i32, from: i32, to: i32, range: (f64, f64)| {
            if from == to {
                return range.0;
            }
            let fraction = f64::from(pixel - from) / f64::from(to - from);
            range.0 + fraction * (range.1 - range.0)
        };
        (
            along(column, x0, x1, self.x_range),
            along(row, y1, y0, self.y_range),
        )
    }

    /// Whether pixel (`column`, `row`) lies in the plotting area.
    pub fn contains_pixel(&self, column: i32, row: i32) -> bool {
        let [x0, y0, x1, y1] = self.area;
        (x0..=x1).contains(&column) && (y0..=y1).contains(&row)
    }
}

/// Maps `value` in `range` onto pixels `from..=to` exactly as plotters' `RangedCoordf64` does.
fn map_axis(value: f64, range: (f64, f64), (from, to): (i32, i32)) -> i32 {
    if range.1 == range.0 {
        return (to - from) / 2;
    }
    let fraction = (value - range.0) / (range.1 - range.0);
    let length = to - from;
    if length == 0 {
        return to;
    }
    if fraction.is_infinite() {
        return if fraction > 0.0 { to } else { from };
    }
    let length = f64::from(length);
    let offset = if length > 0.0 {
        (length * fraction + 1e-3).floor()
    } else {
        (length * fraction - 1e-3).ceil()
    };
    // Saturating float-to-int conversion: a far-off point lands far off, never wraps.
    from.saturating_add(offset as i32)
}

/// A rectangle of the image in pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Cell {
    pub x: i32,
    pub y: i32,
    pub width: u32,
    pub height: u32,
}

/// What goes where, decided from the input before drawing.
#[derive(Clone, Debug)]
pub(crate) struct Geometry {
    pub width: u32,
    pub height: u32,
    /// Per joint: the position, velocity and acceleration cells.
    pub joint_cells: Vec<[Cell; 3]>,
    /// The path views in drawing order with their cells.
    pub path_cells: Vec<(PanelKind, Cell)>,
    /// The header (title, subtitle, legend).
    pub header: Cell,
}

impl Geometry {
    /// Sizes the image for `input`: ~170 px per joint row, at least enough for the path views.
    pub fn for_input(input: &PlotInput) -> Geometry {
        let mut path_kinds = Vec::new();
        if input.tcp.is_some() {
            path_kinds.extend([PanelKind::TcpTop, PanelKind::TcpSide]);
        }
        if input.base.is_some() {
            path_kinds.push(PanelKind::Route);
        }
        let rows = input.joints.len() as u32;
        let views = path_kinds.len() as u32;
        let stacked = rows > 0;
        let path_width = match (views, stacked) {
            (0, _) => 0,
            (_, true) => PATH_COLUMN_WIDTH,
            (_, false) => WIDTH,
        };
        let path_min = match (views, stacked) {
            (0, _) => 0,
            (_, true) => views * PATH_VIEW_MIN_HEIGHT,
            (_, false) => SIDE_BY_SIDE_MIN_HEIGHT,
        };
        let body_height = (rows * ROW_HEIGHT).max(path_min);
        let joint_width = WIDTH - path_width;
        let column = joint_width / 3;
        let top = HEADER_HEIGHT as i32;
        let joint_cells = (0..rows)
            .map(|row| {
                let y = top + (row * ROW_HEIGHT) as i32;
                [0, 1, 2].map(|col| Cell {
                    x: (col * column) as i32,
                    y,
                    width: column,
                    height: ROW_HEIGHT,
                })
            })
            .collect();
        let path_cells = path_kinds
            .iter()
            .enumerate()
            .map(|(index, kind)| {
                let index = index as u32;
                let cell = if stacked {
                    let height = body_height / views;
                    Cell {
                        x: joint_width as i32,
                        y: top + (index * height) as i32,
                        width: path_width,
                        height,
                    }
                } else {
                    let width = path_width / views;
                    Cell {
                        x: (index * width) as i32,
                        y: top,
                        width,
                        height: body_height,
                    }
                };
                (*kind, cell)
            })
            .collect();
        Geometry {
            width: WIDTH,
            height: HEADER_HEIGHT + body_height + BOTTOM_MARGIN,
            joint_cells,
            path_cells,
            header: Cell {
                x: 0,
                y: 0,
                width: WIDTH,
                height: HEADER_HEIGHT,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use plotters::coord::CoordTranslate;
    use plotters::coord::types::RangedCoordf64;
    use plotters::prelude::Cartesian2d;

    use super::{Panel, PanelKind};

    #[test]
    fn to_pixel_is_the_plotters_mapping() {
        let panel = Panel {
            kind: PanelKind::Velocity,
            joint: Some(0),
            area: [70, 130, 512, 241],
            x_range: (0.0, 4.0),
            y_range: (-2.3, 1.7),
        };
        // What plotters' ChartBuilder sets up for a plotting area of those pixels: the rows run
        // from the bottom (241) up to the top (130).
        let rows = std::ops::Range {
            start: 241,
            end: 130,
        };
        let plotters: Cartesian2d<RangedCoordf64, RangedCoordf64> =
            Cartesian2d::new(0.0..4.0, -2.3..1.7, (70..512, rows));
        for i in 0..=97 {
            let x = -0.2 + 4.4 * f64::from(i) / 97.0;
            let y = -2.5 + 4.4 * f64::from((i * 37) % 97) / 97.0;
            assert_eq!(panel.to_pixel(x, y), plotters.translate(&(x, y)), "{x} {y}");
        }
        assert_eq!(panel.to_pixel(0.0, 1.7), (70, 130));
        assert_eq!(panel.to_pixel(4.0, -2.3), (512, 241));
        let (x, y) = panel.from_pixel(291, 185);
        assert_eq!(panel.to_pixel(x, y), (291, 185));
    }
}
