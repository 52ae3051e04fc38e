//! Draws a validated [`Figure`] onto any plotters backend: axes, frame,
//! reference lines, series, delay bars, then the footer.

use super::axis::{AxisPlan, AUTO_MARGIN_X, AUTO_MARGIN_Y};
use super::clip::{clip_polyline, Rect};
use super::figure::{AxisSide, Figure, Style};
use super::footer;
use super::style;
use super::PlotError;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::{Circle, EmptyElement, PathElement, Rectangle, Text};
use plotters::prelude::{ChartBuilder, DrawingArea, DrawingBackend, LineSeries};
use plotters::series::DashedLineSeries;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, BLACK, WHITE};

/// Pixels around the chart and for the tick labels plus axis titles.
const CHART_MARGIN_PX: u32 = 18;
const X_LABEL_AREA_PX: u32 = 60;
const Y_LABEL_AREA_PX: u32 = 90;
/// Tick counts aimed for; the nice-step rounding decides the final number.
const X_TICKS: usize = 10;
const Y_TICKS: usize = 8;

/// The three planned axes of a figure.
pub(crate) struct Axes {
    pub x: AxisPlan,
    pub left: AxisPlan,
    pub right: Option<AxisPlan>,
}

impl Axes {
    pub fn plan(fig: &Figure) -> Result<Self, PlotError> {
        let x_values = fig
            .series
            .iter()
            .flat_map(|s| s.x.iter().copied())
            .chain(fig.bars.iter().flat_map(|b| [b.x0, b.x0 + b.length]));
        let x = AxisPlan::plan("x", &fig.x_axis, x_values, AUTO_MARGIN_X, X_TICKS)?;
        let y_values = |side: AxisSide| {
            fig.series
                .iter()
                .filter(move |s| s.side == side)
                .flat_map(|s| s.y.iter().copied())
                .chain(fig.bars.iter().filter(move |b| b.side == side).map(|b| b.y))
                .chain(
                    fig.ref_lines
                        .iter()
                        .filter(move |r| r.side == side)
                        .map(|r| r.y),
                )
        };
        let left = if fig.series.iter().any(|s| s.side == AxisSide::Left) {
            AxisPlan::plan(
                "left y",
                &fig.y_left,
                y_values(AxisSide::Left),
                AUTO_MARGIN_Y,
                Y_TICKS,
            )?
        } else {
            // Everything is on the right: mirror its range so the left axis still draws.
            AxisPlan::plan(
                "left y",
                &fig.y_right,
                y_values(AxisSide::Right),
                AUTO_MARGIN_Y,
                Y_TICKS,
            )?
        };
        let right = if fig.uses_right_axis() {
            Some(AxisPlan::plan(
                "right y",
                &fig.y_right,
                y_values(AxisSide::Right),
                AUTO_MARGIN_Y,
                Y_TICKS,
            )?)
        } else {
            None
        };
        Ok(Axes { x, left, right })
    }

    fn side(&self, side: AxisSide) -> &AxisPlan {
        match (side, &self.right) {
            (AxisSide::Right, Some(right)) => right,
            _ => &self.left,
        }
    }
}

/// Where a figure's parts landed, in pixels of the whole image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PixelLayout {
    /// The plotting rectangle (inside the frame): columns and rows, half-open.
    pub plot_x: std::ops::Range<i32>,
    pub plot_y: std::ops::Range<i32>,
    /// First row of the footer (legend and caption).
    pub footer_top: i32,
}

/// Draws the whole figure. The caller has run `fig.validate()`.
pub(crate) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> Result<PixelLayout, PlotError> {
    root.fill(&WHITE).map_err(PlotError::draw)?;

    let legend_left_px = (CHART_MARGIN_PX + Y_LABEL_AREA_PX) as i32;
    let footer_layout = footer::layout(root, fig, legend_left_px)?;
    let plot_height = fig.height.saturating_sub(footer_layout.height_px).max(100);
    let (plot_area, footer_area) = root.split_vertically(plot_height);

    let panels = fig.panel_count();
    let (plot_x, plot_y) = if panels == 1 {
        let axes = Axes::plan(fig)?;
        draw_chart(&plot_area, fig, &axes, Part::Whole)?
    } else {
        // Stacked panels share the x axis planned over every series; each
        // plans its own y axis from what it holds.
        let x = Axes::plan(fig)?.x;
        let areas = plot_area.split_evenly((panels, 1));
        let mut columns = 0..0;
        let mut rows = (i32::MAX, i32::MIN);
        for (i, area) in areas.iter().enumerate() {
            let mut view = fig.panel_view(i);
            if i == 0 {
                view.title = fig.title.clone();
            }
            let mut axes = Axes::plan(&view)?;
            axes.x = x.clone();
            let part = if i + 1 == panels {
                Part::Bottom
            } else if i == 0 {
                Part::Top
            } else {
                Part::Middle
            };
            let (px, py) = draw_chart(area, &view, &axes, part)?;
            columns = px;
            rows = (rows.0.min(py.start), rows.1.max(py.end));
        }
        (columns, rows.0..rows.1)
    };
    let layout = PixelLayout {
        plot_x,
        plot_y,
        footer_top: plot_height as i32,
    };

    footer::draw(&footer_area, &footer_layout, legend_left_px)?;
    root.present().map_err(PlotError::draw)?;
    Ok(layout)
}

/// Which part of a figure a chart is: the whole plot, or one of stacked
/// panels (only the bottom one labels the x axis; only the top one has the title).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Whole,
    Top,
    Middle,
    Bottom,
}

/// Space above and below a panel that has no x labels, in pixels.
const PANEL_GAP_PX: u32 = 6;

/// Draws one chart (axes, grid, reference lines, series, frame, bars) into
/// `area`; returns its plotting rectangle in pixels of the whole image.
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Figure,
    axes: &Axes,
    part: Part,
) -> Result<(std::ops::Range<i32>, std::ops::Range<i32>), PlotError> {
    let x_labelled = matches!(part, Part::Whole | Part::Bottom);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_left(CHART_MARGIN_PX)
        .margin_right(CHART_MARGIN_PX)
        .margin_top(if matches!(part, Part::Whole | Part::Top) {
            CHART_MARGIN_PX
        } else {
            PANEL_GAP_PX
        })
        .margin_bottom(if x_labelled {
            CHART_MARGIN_PX
        } else {
            PANEL_GAP_PX
        })
        .x_label_area_size(if x_labelled { X_LABEL_AREA_PX } else { 0 })
        .y_label_area_size(Y_LABEL_AREA_PX)
        .right_y_label_area_size(if axes.right.is_some() {
            Y_LABEL_AREA_PX
        } else {
            0
        });
    if !fig.title.is_empty() {
        builder.caption(&fig.title, style::text(style::TITLE_PX));
    }
    let spec = |plan: &AxisPlan| plan.clone();
    let right_plan = axes.right.as_ref().unwrap_or(&axes.left);
    let mut chart = builder
        .build_cartesian_2d(spec(&axes.x), spec(&axes.left))
        .map_err(PlotError::draw)?
        .set_secondary_coord(spec(&axes.x), spec(right_plan));
    let (plot_x, plot_y) = chart.plotting_area().get_pixel_range();
    let layout = PixelLayout {
        plot_x: plot_x.clone(),
        plot_y: plot_y.clone(),
        footer_top: 0,
    };

    let x_formatter = |v: &f64| {
        if x_labelled {
            axes.x.label_of(*v)
        } else {
            String::new()
        }
    };
    let left_formatter = |v: &f64| axes.left.label_of(*v);
    let right_formatter = |v: &f64| right_plan.label_of(*v);
    chart
        .configure_mesh()
        .disable_mesh()
        .axis_style(BLACK.stroke_width(1))
        .x_desc(if x_labelled {
            fig.x_axis.label.as_str()
        } else {
            ""
        })
        .y_desc(fig.y_left.label.as_str())
        .x_label_formatter(&x_formatter)
        .y_label_formatter(&left_formatter)
        .label_style(style::text(style::TICK_LABEL_PX))
        .axis_desc_style(style::text(style::AXIS_LABEL_PX))
        .draw()
        .map_err(PlotError::draw)?;
    if axes.right.is_some() {
        chart
            .configure_secondary_axes()
            .axis_style(BLACK.stroke_width(1))
            .y_desc(fig.y_right.label.as_str())
            .y_label_formatter(&right_formatter)
            .label_style(style::text(style::TICK_LABEL_PX))
            .axis_desc_style(style::text(style::AXIS_LABEL_PX))
            .draw()
            .map_err(PlotError::draw)?;
    }

    // Both coordinate systems share one type, so one macro serves either side.
    macro_rules! draw_on {
        ($side:expr, $elements:expr) => {
            match $side {
                AxisSide::Left => chart.draw_series($elements).map(|_| ()),
                AxisSide::Right => chart.draw_secondary_series($elements).map(|_| ()),
            }
            .map_err(PlotError::draw)?
        };
    }

    if fig.grid {
        let grid = style::stroke(style::GRID, 1);
        // Ticks are planned in plot space (log10 of the value on a log axis).
        let vertical = axes
            .x
            .ticks
            .iter()
            .map(|&x| PathElement::new(vec![(x, axes.left.lo), (x, axes.left.hi)], grid));
        chart.draw_series(vertical).map_err(PlotError::draw)?;
        let horizontal = axes
            .left
            .ticks
            .iter()
            .map(|&y| PathElement::new(vec![(axes.x.lo, y), (axes.x.hi, y)], grid));
        chart.draw_series(horizontal).map_err(PlotError::draw)?;
    }

    for r in &fig.ref_lines {
        let y = axes.side(r.side).to_plot(r.y);
        let ends = [(axes.x.lo, y), (axes.x.hi, y)];
        draw_on!(
            r.side,
            DashedLineSeries::new(
                ends,
                style::DASH_PX,
                style::GAP_PX,
                style::stroke(super::Rgb::BLACK, 1)
            )
        );
    }

    for s in &fig.series {
        let plan = axes.side(s.side);
        let points: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(x, y)| (axes.x.to_plot(*x), plan.to_plot(*y)))
                .collect();
        // Lines are clipped half their width inside the frame, so that the
        // stroke's edge, not just its centre, stays in the plotting area.
        let (px_x, px_y) = (
            (axes.x.hi - axes.x.lo) / f64::from((layout.plot_x.end - layout.plot_x.start).max(1)),
            (plan.hi - plan.lo) / f64::from((layout.plot_y.end - layout.plot_y.start).max(1)),
        );
        let width = s.width_px.unwrap_or(style::LINE_WIDTH);
        let inset = match s.style {
            Style::Line | Style::Dashed => f64::from(width).div_euclid(2.0) + 0.5,
            _ => 0.0,
        };
        let rect = Rect {
            x_lo: axes.x.lo + inset * px_x,
            x_hi: axes.x.hi - inset * px_x,
            y_lo: plan.lo + inset * px_y,
            y_hi: plan.hi - inset * px_y,
        };
        let points = super::clip::thin(points, rect);
        let line = style::stroke(s.color, width);
        let visible = points.iter().copied().filter(|p| rect.contains(*p));
        match s.style {
            Style::Line => {
                // Segment by segment: plotters strokes a wide polyline as one
                // polygon with mitred joins, and at the sharp V of a noisy
                // spectrum's floor the mitre spikes far past the vertex, out
                // of the plot area (below the x axis in Figs. 5 and 20).
                // Separate segments have no joins to spike.
                for piece in clip_polyline(&points, rect) {
                    draw_on!(
                        s.side,
                        piece
                            .windows(2)
                            .map(|w| PathElement::new(vec![w[0], w[1]], line))
                    );
                }
            }
            Style::Dashed => {
                // Dashed by hand, each dash's segments drawn separately, for
                // the same reason as solid lines (plotters' dashed series
                // joins a dash across vertices, with mitres).
                for piece in clip_polyline(&points, rect) {
                    let dashes = dash_segments(&piece, (px_x, px_y));
                    draw_on!(
                        s.side,
                        dashes
                            .into_iter()
                            .map(|(a, b)| PathElement::new(vec![a, b], line))
                    );
                }
            }
            Style::Triangles => draw_on!(
                s.side,
                visible.map(|p| EmptyElement::at(p)
                    + PathElement::new(
                        style::triangle_outline(marker(s.marker_px, style::TRIANGLE_PX)),
                        style::stroke(s.color, 1)
                    ))
            ),
            Style::Points => draw_on!(
                s.side,
                visible.map(|p| Circle::new(
                    p,
                    marker(s.marker_px, style::POINT_PX),
                    style::color(s.color).filled()
                ))
            ),
        }
    }

    // A closed frame round the data, as on the memo's plots, drawn over the
    // series so that a line running along an edge cannot paint the frame.
    chart
        .plotting_area()
        .draw(&Rectangle::new(
            [(axes.x.lo, axes.left.lo), (axes.x.hi, axes.left.hi)],
            BLACK.stroke_width(1),
        ))
        .map_err(PlotError::draw)?;

    for b in &fig.bars {
        let plan = axes.side(b.side);
        let (x0, x1, y) = (
            axes.x.to_plot(b.x0),
            axes.x.to_plot(b.x0 + b.length),
            plan.to_plot(b.y),
        );
        let stroke = style::stroke(super::Rgb::BLACK, style::LINE_WIDTH);
        let cap = |x: f64| {
            EmptyElement::at((x, y))
                + PathElement::new(
                    vec![(0, -style::BAR_CAP_PX), (0, style::BAR_CAP_PX)],
                    stroke,
                )
        };
        draw_on!(b.side, LineSeries::new([(x0, y), (x1, y)], stroke));
        draw_on!(b.side, [cap(x0), cap(x1)]);
        // The label on a white box: it sits over the data (Fig. 24's
        // triangles), and must stay legible there.
        let top = -style::BAR_CAP_PX - style::LEGEND_PX as i32 - 4;
        let (w, h) = super::text::TextLine::new(&b.label, style::LEGEND_PX).box_size();
        let (w, h) = (w as i32, h as i32);
        let label = EmptyElement::at((x0, y))
            + Rectangle::new([(-3, top - 1), (w + 3, top + h + 1)], WHITE.filled())
            + Text::new(b.label.clone(), (0, top), style::text(style::LEGEND_PX));
        draw_on!(b.side, std::iter::once(label));
    }

    for n in &fig.notes {
        let (x, y) = (axes.x.to_plot(n.x), axes.left.to_plot(n.y));
        // Notes outside the axes (a peak above a fixed range) are left out.
        if !(axes.x.lo..=axes.x.hi).contains(&x) || !(axes.left.lo..=axes.left.hi).contains(&y) {
            continue;
        }
        // The point's row in pixels, to see whether the text fits above it.
        let span = (axes.left.hi - axes.left.lo).max(f64::MIN_POSITIVE);
        let rows = f64::from(plot_y.end - plot_y.start);
        let row = (axes.left.hi - y) / span * rows;
        let room_above = row >= style::LEGEND_PX + 6.0;
        // Beside the point, the text is level with it, moved down just
        // enough to keep its top inside the frame.
        let down = (style::LEGEND_PX / 2.0 + 2.0 - row).max(0.0).ceil() as i32;
        let (pos, offset) = match n.place {
            super::NotePlace::Above if room_above => {
                (Pos::new(HPos::Center, VPos::Bottom), (0, -4))
            }
            super::NotePlace::Above => (Pos::new(HPos::Left, VPos::Center), (8, down)),
            super::NotePlace::Left => (Pos::new(HPos::Right, VPos::Center), (-8, down)),
        };
        let text = style::text(style::LEGEND_PX).pos(pos);
        let note = EmptyElement::at((x, y)) + Text::new(n.text.clone(), offset, text);
        chart
            .draw_series(std::iter::once(note))
            .map_err(PlotError::draw)?;
    }
    Ok((plot_x, plot_y))
}

/// A marker size asked for, or the house size.
fn marker(asked: Option<u32>, default: i32) -> i32 {
    asked.map_or(default, |px| px as i32)
}

/// The "on" parts of a dash pattern (`style::DASH_PX` on, `style::GAP_PX`
/// off, measured in pixels along the line) laid along a polyline in plot
/// space, as straight segments; `px` is the plot-space size of one pixel in
/// x and y. The pattern runs on across vertices.
fn dash_segments(points: &[(f64, f64)], px: (f64, f64)) -> Vec<((f64, f64), (f64, f64))> {
    let (on, off) = (f64::from(style::DASH_PX), f64::from(style::GAP_PX));
    let period = on + off;
    let mut out = Vec::new();
    let mut phase = 0.0f64; // pixels into the current period
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (((b.0 - a.0) / px.0).powi(2) + ((b.1 - a.1) / px.1).powi(2)).sqrt();
        if len == 0.0 || !len.is_finite() {
            continue;
        }
        let at = |d: f64| {
            let t = d / len;
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        };
        let mut d = 0.0;
        while d < len {
            let (until, drawing) = if phase < on {
                (on - phase, true)
            } else {
                (period - phase, false)
            };
            // At least a micro-pixel, so rounding cannot stall the walk.
            let step = until.min(len - d).max(1e-6);
            if drawing && step > 0.0 {
                out.push((at(d), at(d + step)));
            }
            d += step;
            phase = (phase + step) % period;
        }
    }
    out
}

/// A planned axis is its own plotters coordinate: linear in plot space, with
/// exactly our ticks, so labels come from `AxisPlan::label_of`.
impl Ranged for AxisPlan {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let fraction = (value - self.lo) / (self.hi - self.lo);
        let length = f64::from(limit.1 - limit.0);
        // Same rounding as plotters' own f64 coordinate.
        if length >= 0.0 {
            limit.0 + (length * fraction + 1e-3).floor() as i32
        } else {
            limit.0 + (length * fraction - 1e-3).ceil() as i32
        }
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}
