//! The strip under the plot: the legend (outside the data, so it never covers
//! a curve) and the caption, word-wrapped to the figure's width.

use super::figure::{AxisSide, Figure, Rgb, Style};
use super::style;
use super::PlotError;
use plotters::coord::Shift;
use plotters::element::{Circle, PathElement, Text};
use plotters::prelude::{DrawingArea, DrawingBackend};
use plotters::style::Color;

const PAD_PX: i32 = 10;
const SWATCH_PX: i32 = 40;
const SWATCH_GAP_PX: i32 = 8;
const ENTRY_GAP_PX: i32 = 30;
const LEGEND_ROW_PX: i32 = 26;
const CAPTION_LINE_PX: i32 = 20;

/// One legend entry: a small sample of the style, then the label.
#[derive(Debug, Clone)]
struct Entry {
    label: String,
    style: Style,
    color: Rgb,
    width_px: i32,
}

/// Where every legend entry and caption line goes, measured before drawing
/// so the plot above knows how much height is left.
#[derive(Debug, Clone)]
pub(crate) struct FooterLayout {
    rows: Vec<Vec<Entry>>,
    caption_lines: Vec<String>,
    pub height_px: u32,
}

pub(crate) fn layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    left_px: i32,
) -> Result<FooterLayout, PlotError> {
    let usable = fig.width as i32 - left_px - PAD_PX;
    let measure = |text: &str, px: f64| -> Result<i32, PlotError> {
        root.estimate_text_size(text, &style::text(px))
            .map(|(w, _)| w as i32)
            .map_err(PlotError::draw)
    };

    let mut entries = Vec::new();
    if fig.show_legend {
        for s in fig.series.iter().filter(|s| !s.label.is_empty()) {
            let label = match s.side {
                AxisSide::Left => s.label.clone(),
                // Fig. 19's caption names the scale each curve belongs to.
                AxisSide::Right => format!("{} (right scale)", s.label),
            };
            entries.push((label, s.style, s.color));
        }
        for r in &fig.ref_lines {
            if let Some(label) = &r.label {
                entries.push((label.clone(), Style::Dashed, Rgb::BLACK));
            }
        }
    }
    let mut rows: Vec<Vec<Entry>> = Vec::new();
    let mut row_width = 0;
    for (label, style, color) in entries {
        let width_px = SWATCH_PX + SWATCH_GAP_PX + measure(&label, style::LEGEND_PX)?;
        if rows.is_empty() || (row_width + width_px > usable && row_width > 0) {
            rows.push(Vec::new());
            row_width = 0;
        }
        row_width += width_px + ENTRY_GAP_PX;
        if let Some(row) = rows.last_mut() {
            row.push(Entry {
                label,
                style,
                color,
                width_px,
            });
        }
    }

    let mut caption_lines = Vec::new();
    let caption_width = fig.width as i32 - 2 * PAD_PX - left_px.min(60);
    for paragraph in fig.caption.lines() {
        let mut line = String::new();
        for word in paragraph.split_whitespace() {
            let candidate = if line.is_empty() {
                word.to_string()
            } else {
                format!("{line} {word}")
            };
            if !line.is_empty() && measure(&candidate, style::CAPTION_PX)? > caption_width {
                caption_lines.push(std::mem::replace(&mut line, word.to_string()));
            } else {
                line = candidate;
            }
        }
        caption_lines.push(line);
    }

    let content = rows.len() as i32 * LEGEND_ROW_PX + caption_lines.len() as i32 * CAPTION_LINE_PX;
    let height_px = if content == 0 {
        0
    } else {
        (content + 2 * PAD_PX) as u32
    };
    Ok(FooterLayout {
        rows,
        caption_lines,
        height_px,
    })
}

pub(crate) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: &FooterLayout,
    left_px: i32,
) -> Result<(), PlotError> {
    let mut y = PAD_PX;
    for row in &layout.rows {
        let mut x = left_px;
        let mid = y + LEGEND_ROW_PX / 2;
        for entry in row {
            draw_swatch(area, entry.style, entry.color, x, mid)?;
            let text_x = x + SWATCH_PX + SWATCH_GAP_PX;
            area.draw(&Text::new(
                entry.label.clone(),
                (text_x, mid - (style::LEGEND_PX as i32) / 2 - 1),
                style::text(style::LEGEND_PX),
            ))
            .map_err(PlotError::draw)?;
            x += entry.width_px + ENTRY_GAP_PX;
        }
        y += LEGEND_ROW_PX;
    }
    let caption_x = left_px.min(60);
    for line in &layout.caption_lines {
        area.draw(&Text::new(
            line.clone(),
            (caption_x, y + 2),
            style::text(style::CAPTION_PX),
        ))
        .map_err(PlotError::draw)?;
        y += CAPTION_LINE_PX;
    }
    Ok(())
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    kind: Style,
    rgb: Rgb,
    x: i32,
    y: i32,
) -> Result<(), PlotError> {
    let stroke = style::stroke(rgb, style::LINE_WIDTH);
    let centre = (x + SWATCH_PX / 2, y);
    match kind {
        Style::Line => area.draw(&PathElement::new(vec![(x, y), (x + SWATCH_PX, y)], stroke)),
        Style::Dashed => {
            let mut start = x;
            while start < x + SWATCH_PX {
                let end = (start + style::DASH_PX).min(x + SWATCH_PX);
                area.draw(&PathElement::new(vec![(start, y), (end, y)], stroke))
                    .map_err(PlotError::draw)?;
                start = end + style::GAP_PX;
            }
            Ok(())
        }
        Style::Triangles => area.draw(&PathElement::new(
            style::triangle_outline(style::TRIANGLE_PX)
                .into_iter()
                .map(|(dx, dy)| (centre.0 + dx, centre.1 + dy))
                .collect::<Vec<_>>(),
            style::stroke(rgb, 1),
        )),
        Style::Points => area.draw(&Circle::new(
            centre,
            style::POINT_PX + 1,
            style::color(rgb).filled(),
        )),
    }
    .map_err(PlotError::draw)
}
