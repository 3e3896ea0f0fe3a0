//! Line charts (step responses, motor current traces, the graspable-range sweep): several
//! labelled series of `(x, y)` points, optional dashed reference lines at given x (e.g. the
//! paper's 26 and 90 mm range ends) or y (e.g. ±20 % of an initial current), a legend of the
//! series; reference lines carry their labels next to them.
//!
//! Values are drawn as given, in the units the axis labels name.

use std::path::Path;

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor;

use crate::charts::{
    bad_input, check_options, finite, padded, page, series_colour, ChartOptions, CHART_MARGIN_PX,
    X_LABEL_AREA_PX, Y_LABEL_AREA_PX,
};
use crate::font::FAMILY;
use crate::legend::{Glyph, Legend};
use crate::output::{render_rgb, render_svg, write_files, Drawable};
use crate::panels::TITLE_PX;
use crate::FigureError;

/// A line chart's data.
#[derive(Clone, Debug, PartialEq)]
pub struct LineChart {
    pub title: String,
    /// Axis descriptions with their units, e.g. `"time (s)"`, `"current (A)"`.
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<LineSeries>,
    /// Vertical reference lines at these x values.
    pub x_refs: Vec<RefLine>,
    /// Horizontal reference lines at these y values.
    pub y_refs: Vec<RefLine>,
}

/// One series: points joined in the order given.
#[derive(Clone, Debug, PartialEq)]
pub struct LineSeries {
    /// Legend label.
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Line colour; `None` takes the next of [`SERIES_COLOURS`](crate::SERIES_COLOURS).
    pub colour: Option<[u8; 3]>,
    /// Also mark each point with a disc.
    pub markers: bool,
}

/// A dashed reference line and its label.
#[derive(Clone, Debug, PartialEq)]
pub struct RefLine {
    pub value: f64,
    pub label: String,
}

/// Reference line colour.
pub const REF_LINE_COLOUR: [u8; 3] = [90, 90, 90];

/// A tick value with as many decimals as a fifth of the axis span needs (at least none, at
/// most 9), so that the ticks of a narrow axis stay apart.
fn tick_text(v: f64, span: f64) -> String {
    let step = (span / 5.0).abs();
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 9.0) as usize
    } else {
        1
    };
    format!("{v:.decimals$}")
}

/// Where the label of a vertical line at `px` goes: right of the line, or left of it where it
/// would leave the plot (`right_edge`), on the first row where it keeps 6 px from the labels
/// already `placed` (`(start, end, row)` each, px). Returns its `(start, end, row)`.
fn label_slot(px: i32, width: i32, right_edge: i32, placed: &[(i32, i32, i32)]) -> (i32, i32, i32) {
    let (start, end) = if px + 4 + width <= right_edge {
        (px + 4, px + 4 + width)
    } else {
        (px - 4 - width, px - 4)
    };
    let row = (0..)
        .find(|&r| {
            placed
                .iter()
                .all(|&(s, e, pr)| pr != r || end + 6 <= s || start >= e + 6)
        })
        .expect("some row is free");
    (start, end, row)
}

/// Height of one row of reference-line labels, px (font size 14).
const LABEL_ROW_PX: i32 = 18;

/// The width of a reference-line label at font size 14, px: an estimate (8 px per character,
/// about the widest average of the sans-serif fonts plotters picks), enough to keep labels
/// apart.
fn label_width_px(label: &str) -> i32 {
    8 * label.chars().count() as i32
}

struct Prepared {
    chart: LineChart,
    colours: Vec<RGBColor>,
    width: u32,
    chart_height: u32,
    x: (f64, f64),
    y: (f64, f64),
    legend: Legend,
}

fn prepare(c: &LineChart, o: &ChartOptions) -> Result<Prepared, FigureError> {
    check_options(o)?;
    if c.series.iter().all(|s| s.points.is_empty()) {
        return Err(bad_input("series", "no points to draw"));
    }
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    let grow = |r: &mut (f64, f64), v: f64| {
        r.0 = r.0.min(v);
        r.1 = r.1.max(v);
    };
    for (i, s) in c.series.iter().enumerate() {
        for (k, &(px, py)) in s.points.iter().enumerate() {
            let f = |axis: &'static str| {
                move || format!("series[{i}] ({}).points[{k}].{axis}", s.label)
            };
            grow(&mut x, finite(f("x"), px)?);
            grow(&mut y, finite(f("y"), py)?);
        }
    }
    for (name, refs, range) in [("x_refs", &c.x_refs, &mut x), ("y_refs", &c.y_refs, &mut y)] {
        for (i, r) in refs.iter().enumerate() {
            let v = finite(|| format!("{name}[{i}] ({}).value", r.label), r.value)?;
            grow(range, v);
        }
    }
    let x = padded(x.0, x.1, 0.02);
    let y = padded(y.0, y.1, 0.06);
    let colours: Vec<RGBColor> = c
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| series_colour(s.colour, i))
        .collect();
    let legend = Legend::new(
        c.series
            .iter()
            .zip(&colours)
            .map(|(s, &col)| (s.label.clone(), Glyph::Line(col, false)))
            .collect(),
        o.width_px,
    )?;
    Ok(Prepared {
        chart: c.clone(),
        colours,
        width: o.width_px,
        chart_height: o.height_px,
        x,
        y,
        legend,
    })
}

impl Drawable for Prepared {
    fn size(&self) -> (u32, u32) {
        (
            self.width,
            TITLE_PX + self.chart_height + self.legend.height(),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        let c = &self.chart;
        page(
            root,
            &c.title,
            &self.legend,
            self.chart_height,
            |root, area| {
                let (x, y) = (self.x, self.y);
                let mut chart = ChartBuilder::on(area)
                    .margin(CHART_MARGIN_PX)
                    .x_label_area_size(X_LABEL_AREA_PX)
                    .y_label_area_size(Y_LABEL_AREA_PX)
                    .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
                chart
                    .configure_mesh()
                    .x_desc(c.x_label.clone())
                    .y_desc(c.y_label.clone())
                    .axis_desc_style((FAMILY, 17).into_font())
                    .label_style((FAMILY, 14).into_font())
                    .light_line_style(RGBColor(240, 240, 240))
                    .bold_line_style(RGBColor(215, 215, 215))
                    .x_label_formatter(&|v| tick_text(*v, x.1 - x.0))
                    .y_label_formatter(&|v| tick_text(*v, y.1 - y.0))
                    .draw()?;
                let [r, g, b] = REF_LINE_COLOUR;
                let grey = RGBColor(r, g, b);
                let label_font = TextStyle::from((FAMILY, 14).into_font()).color(&grey);
                // Labels of nearby lines go on separate rows, each on the first row where it
                // clears the labels already placed (widths estimated from the font size).
                let mut placed: Vec<(i32, i32, i32)> = Vec::new();
                let (right_edge, _) = chart.backend_coord(&(x.1, y.1));
                for rl in &c.x_refs {
                    chart.draw_series(std::iter::once(DashedPathElement::new(
                        vec![(rl.value, y.0), (rl.value, y.1)],
                        6,
                        4,
                        grey.stroke_width(1),
                    )))?;
                    let (px, py) = chart.backend_coord(&(rl.value, y.1));
                    let (start, end, row) =
                        label_slot(px, label_width_px(&rl.label), right_edge, &placed);
                    placed.push((start, end, row));
                    root.draw(&Text::new(
                        rl.label.clone(),
                        (start, py + 4 + row * LABEL_ROW_PX),
                        label_font.pos(text_anchor::Pos::new(
                            text_anchor::HPos::Left,
                            text_anchor::VPos::Top,
                        )),
                    ))?;
                }
                for rl in &c.y_refs {
                    chart.draw_series(std::iter::once(DashedPathElement::new(
                        vec![(x.0, rl.value), (x.1, rl.value)],
                        6,
                        4,
                        grey.stroke_width(1),
                    )))?;
                    let (px, py) = chart.backend_coord(&(x.1, rl.value));
                    root.draw(&Text::new(
                        rl.label.clone(),
                        (px - 4, py - 4),
                        label_font.pos(text_anchor::Pos::new(
                            text_anchor::HPos::Right,
                            text_anchor::VPos::Bottom,
                        )),
                    ))?;
                }
                for (s, colour) in c.series.iter().zip(&self.colours) {
                    chart.draw_series(plotters::series::LineSeries::new(
                        s.points.iter().copied(),
                        colour.stroke_width(2),
                    ))?;
                    if s.markers {
                        chart.draw_series(
                            s.points.iter().map(|&p| Circle::new(p, 3, colour.filled())),
                        )?;
                    }
                }
                Ok(())
            },
        )
    }
}

/// Draws the line chart to an SVG and/or a PNG file (the format follows the argument, not the
/// file name). Errors: no points at all, a non-finite coordinate or reference value (named by
/// its field), bad options, an unwritable path.
pub fn line_chart(
    chart: &LineChart,
    svg_path: Option<&Path>,
    png_path: Option<&Path>,
    options: &ChartOptions,
) -> Result<(), FigureError> {
    write_files(&prepare(chart, options)?, svg_path, png_path)
}

/// Renders the line chart into an RGB buffer: `(width, height, pixels)`.
pub fn render_line_chart_rgb(
    chart: &LineChart,
    options: &ChartOptions,
) -> Result<(u32, u32, Vec<u8>), FigureError> {
    render_rgb(&prepare(chart, options)?)
}

/// Renders the line chart as an SVG document in memory.
pub fn render_line_chart_svg(
    chart: &LineChart,
    options: &ChartOptions,
) -> Result<String, FigureError> {
    render_svg(&prepare(chart, options)?)
}

#[cfg(test)]
mod label_tests {
    use super::{label_slot, tick_text};

    #[test]
    fn labels_of_nearby_lines_take_separate_rows_and_an_edge_label_turns_left() {
        let first = label_slot(100, 80, 900, &[]);
        assert_eq!(first, (104, 184, 0));
        // A line 20 px to the right: its label would overlap the first one's.
        let second = label_slot(120, 80, 900, &[first]);
        assert_eq!(second, (124, 204, 1));
        // Far enough away it shares the first row.
        assert_eq!(label_slot(300, 80, 900, &[first, second]).2, 0);
        // At the right edge it goes left of its line.
        assert_eq!(label_slot(880, 80, 900, &[]), (796, 876, 0));
    }

    #[test]
    fn tick_text_has_the_decimals_a_fifth_of_the_span_needs() {
        assert_eq!(tick_text(30.0, 80.0), "30");
        assert_eq!(tick_text(0.05, 0.25), "0.05");
        assert_eq!(tick_text(0.1, 1.0), "0.1");
        assert_eq!(tick_text(1.5, 0.0), "1.5");
    }
}
