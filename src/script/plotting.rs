//! Script plotting commands: the one-line `plot`, a small figure builder
//! (`figure`, `series`, `save`, ...) and `powspec`, all drawn by
//! `magic::plot`. Every error names its command. `PLOT_COMMANDS` lists them
//! for the command reference.

use super::args::{self, fail, RhaiResult};
use super::Shared;
use crate::dsp::spectrum::{power_spectrum, Spectrum, Window};
use crate::frames::Workspace;
use crate::plot::{DelayBar, Figure, RefLine, Series, Style};
use rhai::{Array, Dynamic, Engine, Map};
use std::cell::RefCell;
use std::rc::Rc;

/// Signature and one-line summary of every plotting command.
pub static PLOT_COMMANDS: &[(&str, &str)] = &[
    ("plot(F1, F2, ...) -> path", "plot frames over the point range (first as triangles \"measured\", the rest as curves), x in seconds from the frames' labelling, saved as plot_F1_F2_....png in --out; up to 6 frames"),
    ("plot(F1, ..., \"file.png\") -> path", "the same, saved under the given name (.png or .svg) in --out"),
    ("plot([F1, F2, ...], \"file.png\") -> path", "the same with the frames in an array (the name is optional)"),
    ("figure(\"title\") -> Figure", "start a figure (1000x700, x axis \"Time (s)\")"),
    ("series(fig, F, \"style\", \"label\")", "add frame F over the point range against the left axis; style line, dashed, triangles or points"),
    ("series_right(fig, F, \"style\", \"label\")", "the same against the right-hand axis"),
    ("spectrum(fig, F, \"style\", \"label\")", "add the one-sided power spectrum (Hann) of frame F over the range; sets x to Hz and a log y axis"),
    ("spectrum(fig, F, \"style\", \"label\", cutoff_hz, factor)", "the same with the PSD multiplied by factor below cutoff_hz (the memo's Fig. 20)"),
    ("xlabel(fig, \"text\")", "x-axis title"),
    ("ylabel(fig, \"text\")", "left y-axis title (put units in it)"),
    ("ylabel_right(fig, \"text\")", "right y-axis title"),
    ("xrange(fig, x0, x1)", "fix the x range (data outside is cut off)"),
    ("yrange(fig, y0, y1)", "fix the left y range"),
    ("logy(fig)", "base-10 log left y axis"),
    ("logx(fig)", "base-10 log x axis (Allan deviations, Bode plots)"),
    ("series_xy(fig, X, Y, \"style\", \"label\")", "add frame Y against frame X, whole frames of one length (allan's τ and deviation, a gain against frequency)"),
    ("caption(fig, \"text\")", "text under the plot, word-wrapped"),
    ("bounds(fig, y)", "dashed reference lines at +y and -y (\"bounds ±y\" in the legend)"),
    ("refline(fig, y, \"label\")", "one dashed reference line at y (label \"\" keeps it out of the legend)"),
    ("delaybar(fig, x0, len, y, \"label\")", "a bar from x0 to x0+len at height y with the label above (delays, Figs. 24-26)"),
    ("save(fig, \"file.png\") -> path", "render the figure as PNG or SVG (by extension) into --out; returns the path written"),
    ("powspec(S, D) -> #{resolution_hz, bins, peak_hz, total_power}", "one-sided PSD (Hann, 3 Hz sampling from the x labelling) of frame S over the range into frame D: point k+1 holds k*resolution_hz Hz; D's x axis is set to Hz from 0, so plots show frequency"),
];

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
fn unit_label(ws: &Workspace, number: i64) -> Option<String> {
    let unit = ws.frame(number.max(0) as usize)?.x_axis.unit;
    match unit {
        "" | "s" => None,
        "Hz" => Some("Frequency (Hz)".into()),
        other => Some(format!("x ({other})")),
    }
}

/// `series_xy(fig, X, Y, style, label)`: frame Y against frame X, whole.
fn add_series_xy(shared: &Shared, values: [&Dynamic; 5]) -> RhaiResult<()> {
    const C: &str = "series_xy";
    let fig = figure_arg(C, values[0])?;
    let xf = args::frame(C, "the X frame", values[1])?;
    let yf = args::frame(C, "the Y frame", values[2])?;
    let style = style(C, &args::text(C, "the style", values[3])?)?;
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
    let series = Series::new(label, x.to_vec(), y.to_vec(), style);
    fig.0.borrow_mut().push_series(series);
    Ok(())
}

/// The sampling interval the frames' x labelling implies (1/3 s when unlabelled).
fn sample_dt(ws: &Workspace, number: i64) -> f64 {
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

fn style(command: &str, name: &str) -> RhaiResult<Style> {
    match name.to_ascii_lowercase().as_str() {
        "line" | "curve" => Ok(Style::Line),
        "dashed" => Ok(Style::Dashed),
        "triangles" => Ok(Style::Triangles),
        "points" => Ok(Style::Points),
        other => fail(format!(
            "{command}: style must be \"line\", \"dashed\", \"triangles\" or \"points\", found \"{other}\""
        )),
    }
}

fn figure_arg(command: &str, value: &Dynamic) -> RhaiResult<ScriptFigure> {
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
fn quick(shared: &Shared, values: &[Dynamic]) -> RhaiResult<String> {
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
        for (i, &f) in frames.iter().enumerate() {
            check_room(shared, C, &fig, ws.range().len())?;
            let (x, y) = frame_xy(&ws, C, f).or_else(fail)?;
            let s = if i == 0 && frames.len() > 1 {
                Series::triangles(format!("measured (frame {f})"), x, y)
            } else if i == 0 {
                Series::line(format!("frame {f}"), x, y)
            } else {
                Series::line(format!("calculated (frame {f})"), x, y)
            };
            fig.push_series(s);
        }
    }
    save_figure(shared, C, &fig, &name)
}

/// Most series one figure holds (a legend of more is unreadable anyway).
pub const MAX_SERIES: usize = 64;

/// Refuses a series that would make the figure too big: more than
/// [`MAX_SERIES`], or more points (16 bytes each) than `--max-memory`.
fn check_room(shared: &Shared, command: &str, fig: &Figure, new_points: usize) -> RhaiResult<()> {
    if fig.series.len() >= MAX_SERIES {
        return fail(format!(
            "{command}: the figure already holds {MAX_SERIES} series, the most a figure may"
        ));
    }
    let held: usize = fig.series.iter().map(|s| s.x.len()).sum();
    let bytes = (held as u64 + new_points as u64).saturating_mul(16);
    shared
        .budget()
        .check_bytes("the figure's series", bytes)
        .or_else(|e| fail(format!("{command}: {e}")))
}

fn save_figure(shared: &Shared, command: &str, fig: &Figure, name: &str) -> RhaiResult<String> {
    shared
        .budget()
        .check_time()
        .or_else(|e| fail(format!("{command}: {e}")))?;
    let path = shared
        .sandbox
        .borrow()
        .write_path(command, name)
        .or_else(fail)?;
    fig.save(&path)
        .or_else(|e| fail(format!("{command}: {e}")))?;
    Ok(path.display().to_string())
}

fn add_series(
    shared: &Shared,
    command: &'static str,
    values: [&Dynamic; 4],
    right: bool,
) -> RhaiResult<()> {
    let fig = figure_arg(command, values[0])?;
    let frame = args::frame(command, "the frame", values[1])?;
    let style = style(command, &args::text(command, "the style", values[2])?)?;
    let label = args::text(command, "the label", values[3])?;
    check_room(
        shared,
        command,
        &fig.0.borrow(),
        shared.ws.borrow().range().len(),
    )?;
    let (x, y) = frame_xy(&shared.ws.borrow(), command, frame).or_else(fail)?;
    let mut s = Series::new(label, x, y, style);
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

fn add_spectrum(
    shared: &Shared,
    values: [&Dynamic; 4],
    scale: Option<(f64, f64)>,
) -> RhaiResult<()> {
    const C: &str = "spectrum";
    let fig = figure_arg(C, values[0])?;
    let frame = args::frame(C, "the frame", values[1])?;
    let style = style(C, &args::text(C, "the style", values[2])?)?;
    let label = args::text(C, "the label", values[3])?;
    check_room(shared, C, &fig.0.borrow(), shared.ws.borrow().range().len())?;
    let mut s = frame_spectrum(&shared.ws.borrow(), C, frame).or_else(fail)?;
    if let Some((cutoff, factor)) = scale {
        s = s
            .scaled_below(cutoff, factor)
            .or_else(|e| fail(format!("{C}: {e}")))?;
    }
    let mut f = fig.0.borrow_mut();
    f.push_series(Series::new(label, s.frequency_hz, s.psd, style));
    f.x_axis.label = "Frequency (Hz)".into();
    f.y_left.scale = crate::plot::Scale::Log;
    Ok(())
}

/// Registers the plotting commands (called by `Session::new`).
pub fn register(engine: &mut Engine, shared: &Rc<Shared>) {
    engine.register_type_with_name::<ScriptFigure>("Figure");

    // plot(...) with 1 to 6 arguments.
    macro_rules! plot_arity {
        ($($a:ident),+) => {{
            let s = shared.clone();
            engine.register_fn("plot", move |$($a: Dynamic),+| -> RhaiResult<String> {
                quick(&s, &[$($a),+])
            });
        }};
    }
    plot_arity!(a);
    plot_arity!(a, b);
    plot_arity!(a, b, c);
    plot_arity!(a, b, c, d);
    plot_arity!(a, b, c, d, e);
    plot_arity!(a, b, c, d, e, f);
    plot_arity!(a, b, c, d, e, f, g);

    engine.register_fn("figure", |title: Dynamic| -> RhaiResult<ScriptFigure> {
        let title = args::text("figure", "the title", &title)?;
        Ok(ScriptFigure(Rc::new(RefCell::new(Figure::new(title)))))
    });
    let s = shared.clone();
    engine.register_fn(
        "series",
        move |f: Dynamic, n: Dynamic, st: Dynamic, l: Dynamic| {
            add_series(&s, "series", [&f, &n, &st, &l], false)
        },
    );
    let s = shared.clone();
    engine.register_fn(
        "series_right",
        move |f: Dynamic, n: Dynamic, st: Dynamic, l: Dynamic| {
            add_series(&s, "series_right", [&f, &n, &st, &l], true)
        },
    );
    let s = shared.clone();
    engine.register_fn(
        "spectrum",
        move |f: Dynamic, n: Dynamic, st: Dynamic, l: Dynamic| {
            add_spectrum(&s, [&f, &n, &st, &l], None)
        },
    );
    let s = shared.clone();
    engine.register_fn(
        "spectrum",
        move |f: Dynamic,
              n: Dynamic,
              st: Dynamic,
              l: Dynamic,
              c: Dynamic,
              k: Dynamic|
              -> RhaiResult<()> {
            let c = args::number("spectrum", "the cut-off frequency", &c)?;
            let k = args::number("spectrum", "the factor", &k)?;
            add_spectrum(&s, [&f, &n, &st, &l], Some((c, k)))
        },
    );

    macro_rules! text_setter {
        ($name:literal, |$fig:ident, $t:ident| $body:expr) => {
            engine.register_fn($name, |f: Dynamic, t: Dynamic| -> RhaiResult<()> {
                let fig = figure_arg($name, &f)?;
                let $t = args::text($name, "the text", &t)?;
                let mut $fig = fig.0.borrow_mut();
                $body;
                Ok(())
            });
        };
    }
    text_setter!("xlabel", |fig, t| fig.x_axis.label = t);
    text_setter!("ylabel", |fig, t| fig.y_left.label = t);
    text_setter!("ylabel_right", |fig, t| fig.y_right.label = t);
    text_setter!("caption", |fig, t| fig.caption = t);

    macro_rules! range_setter {
        ($name:literal, $field:ident) => {
            engine.register_fn(
                $name,
                |f: Dynamic, a: Dynamic, b: Dynamic| -> RhaiResult<()> {
                    let fig = figure_arg($name, &f)?;
                    let a = args::number($name, "the lower end", &a)?;
                    let b = args::number($name, "the upper end", &b)?;
                    if a >= b {
                        return fail(format!(
                            "{}: the lower end {a} must be below the upper end {b}",
                            $name
                        ));
                    }
                    fig.0.borrow_mut().$field.range = Some((a, b));
                    Ok(())
                },
            );
        };
    }
    range_setter!("xrange", x_axis);
    range_setter!("yrange", y_left);

    engine.register_fn("logx", |f: Dynamic| -> RhaiResult<()> {
        let fig = figure_arg("logx", &f)?;
        fig.0.borrow_mut().x_axis.scale = crate::plot::Scale::Log;
        Ok(())
    });
    let s = shared.clone();
    engine.register_fn(
        "series_xy",
        move |f: Dynamic, x: Dynamic, y: Dynamic, st: Dynamic, l: Dynamic| {
            add_series_xy(&s, [&f, &x, &y, &st, &l])
        },
    );
    engine.register_fn("logy", |f: Dynamic| -> RhaiResult<()> {
        let fig = figure_arg("logy", &f)?;
        fig.0.borrow_mut().y_left.scale = crate::plot::Scale::Log;
        Ok(())
    });
    engine.register_fn("bounds", |f: Dynamic, y: Dynamic| -> RhaiResult<()> {
        let fig = figure_arg("bounds", &f)?;
        let y = args::number("bounds", "the bound", &y)?.abs();
        let mut fig = fig.0.borrow_mut();
        fig.ref_lines
            .push(RefLine::labelled(y, format!("bounds ±{}", trim_number(y))));
        fig.ref_lines.push(RefLine::new(-y));
        Ok(())
    });
    engine.register_fn(
        "refline",
        |f: Dynamic, y: Dynamic, l: Dynamic| -> RhaiResult<()> {
            let fig = figure_arg("refline", &f)?;
            let y = args::number("refline", "the height", &y)?;
            let l = args::text("refline", "the label", &l)?;
            let line = if l.is_empty() {
                RefLine::new(y)
            } else {
                RefLine::labelled(y, l)
            };
            fig.0.borrow_mut().ref_lines.push(line);
            Ok(())
        },
    );
    engine.register_fn(
        "delaybar",
        |f: Dynamic, x0: Dynamic, len: Dynamic, y: Dynamic, l: Dynamic| -> RhaiResult<()> {
            const C: &str = "delaybar";
            let fig = figure_arg(C, &f)?;
            let x0 = args::number(C, "the start x0", &x0)?;
            let len = args::number(C, "the length", &len)?;
            let y = args::number(C, "the height y", &y)?;
            let l = args::text(C, "the label", &l)?;
            fig.0.borrow_mut().bars.push(DelayBar::new(x0, len, y, l));
            Ok(())
        },
    );
    let s = shared.clone();
    engine.register_fn(
        "save",
        move |f: Dynamic, name: Dynamic| -> RhaiResult<String> {
            let fig = figure_arg("save", &f)?;
            let name = args::text("save", "the file name", &name)?;
            let fig = fig.0.borrow();
            save_figure(&s, "save", &fig, &name)
        },
    );

    let s = shared.clone();
    engine.register_fn(
        "powspec",
        move |a: Dynamic, d: Dynamic| -> RhaiResult<Map> {
            const C: &str = "powspec";
            let a = args::frame(C, "the source frame", &a)?;
            let d = args::frame(C, "the destination frame", &d)?;
            let spectrum = frame_spectrum(&s.ws.borrow(), C, a).or_else(fail)?;
            let mut m = Map::new();
            m.insert("resolution_hz".into(), spectrum.resolution_hz().into());
            m.insert("bins".into(), (spectrum.psd.len() as i64).into());
            m.insert("peak_hz".into(), spectrum.peak_frequency_hz().into());
            m.insert("total_power".into(), spectrum.total_power().into());
            let axis = crate::frames::XAxis::hz(spectrum.resolution_hz());
            s.ws.borrow_mut()
                .put(C, d, spectrum.psd, axis)
                .or_else(|e| fail(e.to_string()))?;
            Ok(m)
        },
    );
}

/// `10`, `2.5`, `0.12`: a bound for a legend.
pub(crate) fn trim_number(y: f64) -> String {
    let s = format!("{y:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
