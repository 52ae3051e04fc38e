//! The work behind the script's plotting commands: frames to series (over
//! the point range, or whole on an axis of their own), the quick `plot`,
//! styles and colours, the room a figure may take, `powspec`'s spectrum and
//! saving, all drawn by `magic::plot`. The commands' table entries, in
//! `plotting.rs`, call these; this file knows nothing of the table.

use super::args::{self, fail, RhaiResult};
use super::Shared;
use crate::dsp::spectrum::{power_spectrum, Spectrum, Window};
use crate::frames::Workspace;
use crate::plot::{Figure, Rgb, Series, Style};
use rhai::{Array, Dynamic};
use std::cell::RefCell;
use std::rc::Rc;

/// A figure a script is building: shared, so `series(fig, ...)` changes it in place.
#[derive(Clone)]
pub struct ScriptFigure(pub Rc<RefCell<Figure>>);

/// The x and y values of frame `number` over the workspace's point range,
/// x from the frame's own labelling (seconds after `setto`).
pub(crate) fn frame_xy(
    ws: &Workspace,
    command: &'static str,
    number: i64,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    // A frame with an x axis of its own (a spectrum, a resampled frame,
    // one given `setscale`) is drawn whole; frames on the global labelling
    // over the point range, as MAGIC does.
    if let Some(frame) = ws.frame(number.max(0) as usize) {
        if ws.is_own_axis(frame.x_axis) {
            let x = (1..=frame.values.len())
                .map(|p| frame.x_axis.x(p))
                .collect();
            return Ok((x, frame.values.clone()));
        }
    }
    let y = ws
        .values(command, number)
        .map_err(|e| e.to_string())?
        .to_vec();
    let frame = ws.frame(number as usize).expect("values checked it exists");
    let range = ws.range();
    let x = (range.first..=range.last)
        .map(|p| frame.x_axis.x(p))
        .collect();
    Ok((x, y))
}

/// The x-axis title a frame's unit asks for, when it is not seconds or
/// points (which keep the figure's "Time (s)").
pub(super) fn unit_label(ws: &Workspace, number: i64) -> Option<String> {
    let unit = ws.frame(number.max(0) as usize)?.x_axis.unit;
    match unit {
        "" | "s" => None,
        "Hz" => Some("Frequency (Hz)".into()),
        other => Some(format!("x ({other})")),
    }
}

/// `series_xy(fig, X, Y, style, label)`: frame Y against frame X, whole.
pub(super) fn add_series_xy(shared: &Shared, values: [&Dynamic; 5]) -> RhaiResult<()> {
    const C: &str = "series_xy";
    let fig = figure_arg(C, values[0])?;
    let xf = args::frame(C, "the X frame", values[1])?;
    let yf = args::frame(C, "the Y frame", values[2])?;
    let look = style(C, &args::text(C, "the style", values[3])?)?;
    let label = args::text(C, "the label", values[4])?;
    let ws = shared.ws.borrow();
    let x = ws.whole(C, xf).map_err(|e| e.to_string()).or_else(fail)?;
    let y = ws.whole(C, yf).map_err(|e| e.to_string()).or_else(fail)?;
    if x.len() != y.len() {
        return fail(format!(
            "{C}: frames {xf} and {yf} hold {} and {} points: X and Y must be as long",
            x.len(),
            y.len()
        ));
    }
    let series = look.apply(Series::new(label, x.to_vec(), y.to_vec(), look.style));
    fig.0.borrow_mut().push_series(series);
    Ok(())
}

/// The sampling interval the frames' x labelling implies (1/3 s when unlabelled).
pub(super) fn sample_dt(ws: &Workspace, number: i64) -> f64 {
    let axis = ws
        .frame(number.max(0) as usize)
        .map(|f| f.x_axis)
        .unwrap_or_else(|| ws.x_axis());
    let dt = axis.x(2) - axis.x(1);
    if axis != crate::frames::XAxis::POINTS && dt.is_finite() && dt > 0.0 {
        return dt;
    }
    1.0 / crate::memo::SAMPLE_HZ
}

/// The PSD of frame `number` over the range.
pub(crate) fn frame_spectrum(
    ws: &Workspace,
    command: &'static str,
    number: i64,
) -> Result<Spectrum, String> {
    let y = ws.values(command, number).map_err(|e| e.to_string())?;
    power_spectrum(y, sample_dt(ws, number), Window::Hann).map_err(|e| format!("{command}: {e}"))
}

/// A series' look from a style string: `"line"`, or with a colour and a
/// width (lines) or marker size after colons, `"line:red:2"`, `"points:#1f77b4:3"`.
pub(super) struct Look {
    style: Style,
    colour: Option<Rgb>,
    size_px: Option<u32>,
}

impl Look {
    fn apply(&self, mut series: Series) -> Series {
        if let Some(c) = self.colour {
            series.color = c;
        }
        match self.style {
            Style::Line | Style::Dashed => series.width_px = self.size_px,
            Style::Triangles | Style::Points => series.marker_px = self.size_px,
        }
        series
    }
}

pub(super) fn style(command: &str, text: &str) -> RhaiResult<Look> {
    let mut parts = text.split(':');
    let name = parts.next().unwrap_or("").trim().to_ascii_lowercase();
    let style = match name.as_str() {
        "line" | "curve" => Style::Line,
        "dashed" => Style::Dashed,
        "triangles" => Style::Triangles,
        "points" => Style::Points,
        other => {
            return fail(format!(
            "{command}: style must be \"line\", \"dashed\", \"triangles\" or \"points\" (then optionally :colour:size), found \"{}\"",
            other.chars().take(40).collect::<String>().escape_debug()
        ))
        }
    };
    let colour = match parts.next().map(str::trim) {
        None | Some("") => None,
        Some(c) => Some(parse_colour(command, c)?),
    };
    let size_px = match parts.next().map(str::trim) {
        None | Some("") => None,
        Some(n) => match n.parse::<u32>() {
            Ok(v) if (1..=20).contains(&v) => Some(v),
            _ => {
                return fail(format!(
                    "{command}: the size after the second colon must be a whole number of pixels in 1..=20, found \"{}\"",
                    n.chars().take(40).collect::<String>().escape_debug()
                ))
            }
        },
    };
    if parts.next().is_some() {
        return fail(format!(
            "{command}: a style has at most three parts, style:colour:size, found \"{}\"",
            text.chars().take(60).collect::<String>().escape_debug()
        ));
    }
    Ok(Look {
        style,
        colour,
        size_px,
    })
}

pub(super) fn figure_arg(command: &str, value: &Dynamic) -> RhaiResult<ScriptFigure> {
    value.clone().try_cast::<ScriptFigure>().map_or_else(
        || {
            fail(format!(
                "{command}: the first argument must be a figure made by figure(\"title\"), found {}",
                value.type_name()
            ))
        },
        Ok,
    )
}

/// The one-line plot: frames (and an optional file name) in `values`.
pub(super) fn quick(shared: &Shared, values: &[Dynamic]) -> RhaiResult<String> {
    const C: &str = "plot";
    let (frames_dyn, name): (Vec<Dynamic>, Option<String>) = match values.first() {
        Some(first) if first.is_array() => {
            if values.len() > 2 {
                return fail(
                    "plot: with an array of frames, plot takes at most a file name after it",
                );
            }
            let name = match values.get(1) {
                Some(v) => Some(args::text(C, "the file name", v)?),
                None => None,
            };
            (first.clone().cast::<Array>(), name)
        }
        _ => {
            let mut frames = values.to_vec();
            let name = match frames.last() {
                Some(v) if v.is_string() => {
                    let n = args::text(C, "the file name", v)?;
                    frames.pop();
                    Some(n)
                }
                _ => None,
            };
            (frames, name)
        }
    };
    if frames_dyn.is_empty() {
        return fail("plot: give at least one frame, as plot(27, 40)");
    }
    let mut frames = Vec::with_capacity(frames_dyn.len());
    for (i, f) in frames_dyn.iter().enumerate() {
        frames.push(args::frame(C, &format!("frame argument {}", i + 1), f)?);
    }
    let name = name.unwrap_or_else(|| {
        let parts: Vec<String> = frames.iter().map(|f| f.to_string()).collect();
        format!("plot_{}.png", parts.join("_"))
    });
    let fig = quick_figure(shared, &frames).or_else(fail)?;
    save_figure(shared, C, &fig, &name, 1.0)
}

/// The figure `plot(F1, F2, ...)` draws: the first frame as triangles
/// "measured" (a lone frame as a line), the rest as curves, over the point
/// range (a frame with an axis of its own whole). Shared by the command and
/// `Session::plot_figure`.
pub(crate) fn quick_figure(shared: &Shared, frames: &[i64]) -> Result<Figure, String> {
    const C: &str = "plot";
    if frames.is_empty() {
        return Err("plot: give at least one frame, as plot(27, 40)".into());
    }
    let mut fig = Figure::new(format!(
        "Frames {}",
        frames
            .iter()
            .map(|f| f.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    {
        let ws = shared.ws.borrow();
        if let Some(label) = unit_label(&ws, frames[0]) {
            fig.x_axis.label = label;
        }
        // The y axis says what the frames hold when they agree on a unit.
        let units: Vec<Option<&str>> = frames.iter().map(|&f| ws.unit(f as usize)).collect();
        if let Some(Some(unit)) = units.first() {
            if units.iter().all(|u| u == &Some(*unit)) {
                fig.set_y_label(unit.to_string());
            }
        }
        for (i, &f) in frames.iter().enumerate() {
            // A frame with an axis of its own is drawn whole, not over the range.
            let points = ws
                .frame(f.max(0) as usize)
                .filter(|frame| ws.is_own_axis(frame.x_axis))
                .map_or(ws.range().len(), |frame| frame.values.len());
            room(shared, C, &fig, points)?;
            let (x, y) = frame_xy(&ws, C, f)?;
            let s = if i == 0 && frames.len() > 1 {
                Series::triangles(format!("measured (frame {f})"), x, y)
            } else if i == 0 {
                Series::line(format!("frame {f}"), x, y)
            } else {
                Series::line(format!("calculated (frame {f})"), x, y)
            };
            // Black first, as on the memo's plots; then distinct colours.
            fig.push_series(s.with_color(crate::plot::cycle_colour(i)));
        }
    }
    Ok(fig)
}

/// Most series one figure holds (a legend of more is unreadable anyway).
pub const MAX_SERIES: usize = 64;

/// Refuses a series that would make the figure too big: more than
/// [`MAX_SERIES`], or more points (16 bytes each) than `--max-memory`.
pub(super) fn check_room(
    shared: &Shared,
    command: &str,
    fig: &Figure,
    new_points: usize,
) -> RhaiResult<()> {
    room(shared, command, fig, new_points).or_else(fail)
}

/// [`check_room`]'s test, its refusal as text.
pub(super) fn room(
    shared: &Shared,
    command: &str,
    fig: &Figure,
    new_points: usize,
) -> Result<(), String> {
    if fig.series.len() >= MAX_SERIES {
        return Err(format!(
            "{command}: the figure already holds {MAX_SERIES} series, the most a figure may"
        ));
    }
    let held: usize = fig.series.iter().map(|s| s.x.len()).sum();
    let bytes = (held as u64 + new_points as u64).saturating_mul(16);
    shared
        .budget()
        .check_bytes("the figure's series", bytes)
        .map_err(|e| format!("{command}: {e}"))
}

pub(super) fn save_figure(
    shared: &Shared,
    command: &str,
    fig: &Figure,
    name: &str,
    scale: f64,
) -> RhaiResult<String> {
    shared
        .budget()
        .check_time()
        .or_else(|e| fail(format!("{command}: {e}")))?;
    crate::plot::check_scale(scale, (fig.width, fig.height))
        .or_else(|e| fail(format!("{command}: {e}")))?;
    // The RGB buffer a PNG is drawn into, at its scale.
    let (w, h) = crate::plot::text::scaled_size((fig.width, fig.height), scale);
    shared
        .budget()
        .check_bytes("the figure's pixels", u64::from(w) * u64::from(h) * 3)
        .or_else(|e| fail(format!("{command}: {e}")))?;
    let path = shared
        .sandbox
        .borrow()
        .write_path(command, name)
        .or_else(fail)?;
    fig.save_scaled(&path, scale)
        .or_else(|e| fail(format!("{command}: {e}")))?;
    Ok(path.display().to_string())
}

pub(super) fn add_series(
    shared: &Shared,
    command: &'static str,
    values: [&Dynamic; 4],
    right: bool,
) -> RhaiResult<()> {
    let fig = figure_arg(command, values[0])?;
    let frame = args::frame(command, "the frame", values[1])?;
    let look = style(command, &args::text(command, "the style", values[2])?)?;
    let label = args::text(command, "the label", values[3])?;
    check_room(
        shared,
        command,
        &fig.0.borrow(),
        shared.ws.borrow().range().len(),
    )?;
    let (x, y) = frame_xy(&shared.ws.borrow(), command, frame).or_else(fail)?;
    let mut s = look.apply(Series::new(label, x, y, look.style));
    if right {
        s = s.on_right();
    }
    let mut fig = fig.0.borrow_mut();
    if fig.series.is_empty() {
        if let Some(label) = unit_label(&shared.ws.borrow(), frame) {
            fig.x_axis.label = label;
        }
    }
    fig.push_series(s);
    Ok(())
}

pub(super) fn add_spectrum(
    shared: &Shared,
    values: [&Dynamic; 4],
    scale: Option<(f64, f64)>,
) -> RhaiResult<()> {
    const C: &str = "spectrum";
    let fig = figure_arg(C, values[0])?;
    let frame = args::frame(C, "the frame", values[1])?;
    let look = style(C, &args::text(C, "the style", values[2])?)?;
    let label = args::text(C, "the label", values[3])?;
    check_room(shared, C, &fig.0.borrow(), shared.ws.borrow().range().len())?;
    let mut s = frame_spectrum(&shared.ws.borrow(), C, frame).or_else(fail)?;
    if let Some((cutoff, factor)) = scale {
        s = s
            .scaled_below(cutoff, factor)
            .or_else(|e| fail(format!("{C}: {e}")))?;
    }
    let mut f = fig.0.borrow_mut();
    f.push_series(look.apply(Series::new(label, s.frequency_hz, s.psd, look.style)));
    f.x_axis.label = "Frequency (Hz)".into();
    f.set_log_y();
    Ok(())
}

/// The series `which` names: a label, or a number from 1 in the order added.
pub(super) fn series_index(command: &str, fig: &Figure, which: &Dynamic) -> RhaiResult<usize> {
    if which.is_string() {
        let label = args::text(command, "the series label", which)?;
        return match fig.series.iter().position(|s| s.label == label) {
            Some(i) => Ok(i),
            None => fail(format!(
                "{command}: no series is labelled \"{label}\" (the figure holds {})",
                fig.series.len()
            )),
        };
    }
    let n = args::integer(command, "the series number", which)?;
    if n < 1 || n as usize > fig.series.len() {
        return fail(format!(
            "{command}: series {n} does not exist: the figure holds {} (numbered from 1)",
            fig.series.len()
        ));
    }
    Ok(n as usize - 1)
}

pub(super) fn pixels(command: &str, what: &str, value: &Dynamic, max: u32) -> RhaiResult<u32> {
    let v = args::integer(command, what, value)?;
    if !(1..=i64::from(max)).contains(&v) {
        return fail(format!(
            "{command}: {what} must lie in 1..={max} pixels, found {v}"
        ));
    }
    Ok(v as u32)
}

/// Colours by name (matplotlib's "tab" palette, so figures look familiar) or `#rrggbb`.
pub(super) fn parse_colour(command: &str, text: &str) -> RhaiResult<Rgb> {
    if let Some(named) = crate::plot::named_colour(text) {
        return Ok(named);
    }
    let hex = text.strip_prefix('#').unwrap_or("");
    if hex.len() == 6 && hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).expect("checked hex");
        return Ok(Rgb(byte(0), byte(2), byte(4)));
    }
    fail(format!(
        "{command}: colour must be \"#rrggbb\" or one of {}, found \"{}\"",
        crate::plot::COLOUR_NAMES.join(", "),
        text.chars().take(40).collect::<String>().escape_debug()
    ))
}

/// `10`, `2.5`, `0.12`: a bound for a legend.
pub(crate) fn trim_number(y: f64) -> String {
    let s = format!("{y:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
