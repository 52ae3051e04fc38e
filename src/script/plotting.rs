//! Script plotting commands: the one-line `plot`, a small figure builder
//! (`figure`, `series`, `panel`, `color`, `save`, ...) and `powspec`, all
//! drawn by `magic::plot`: their entries of the command table (group
//! Figures, listed in `catalog::COMMANDS`), each with its registration, on
//! the work of `figure_builder.rs`. Every error names its command.

use super::args::{self, fail, RhaiResult};
use super::command::{Command, Group};
use super::figure_builder::*;
use crate::plot::{DelayBar, Figure, RefLine};
use rhai::{Dynamic, Map};
use std::cell::RefCell;
use std::rc::Rc;

/// The figure type scripts hold and the series cap, for the API; the
/// session's `plot_figure` and the paper read frames as these commands do.
pub(crate) use super::figure_builder::{frame_xy, quick_figure};
pub use super::figure_builder::{ScriptFigure, MAX_SERIES};

// The plotting commands' entries of the command table (listed in
// `catalog::COMMANDS`, group Figures), each with its registration beside it.

macro_rules! entry {
    ($name:literal, $sig:literal, $summary:literal, $rules:literal, $register:expr) => {
        Command {
            name: $name,
            signature: $sig,
            group: Group::Figures,
            summary: $summary,
            rules: $rules,
            register: $register,
        }
    };
}

pub(super) const PLOT: Command = entry!(
    "plot",
    "plot(F1, F2, ...) -> path",
    "plot frames over the point range (the first as triangles \"measured\", the rest as curves in distinct colours), x from the frames' labelling, saved as plot_F1_F2_....png in --out; up to 6 frames",
    "Other forms: `plot(F1, ..., \"file.png\")` saves under the given name (.png or .svg) in \
     --out; `plot([F1, F2, ...])` and `plot([F1, F2, ...], \"file.png\")` take the frames in an \
     array. A frame with an x axis of its own (a spectrum, a resampled frame) is drawn whole, \
     and its unit titles the x axis. Returns the path written.",
    |engine, shared| {
        engine.register_type_with_name::<ScriptFigure>("Figure");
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
    }
);

pub(super) const UNIT: Command = entry!(
    "unit",
    "unit(F, \"text\")",
    "name the unit of frame F's values, for plot labels (\"\" forgets it)",
    "The quick `plot(F…)` titles its y axis with the unit when every frame it draws has the \
     same one, and the REPL's `:frames` lists it. Any command that writes frame F forgets its \
     unit, so a label never outlives the quantity it named. At most 32 characters of one line. \
     The ported macros name the units of the frames they leave (`accs`: m/s², °, rad …).",
    |engine, shared| {
        let s = shared.clone();
        engine.register_fn("unit", move |f: Dynamic, text: Dynamic| -> RhaiResult<()> {
            let f = args::frame("unit", "the frame", &f)?;
            let text = args::text("unit", "the unit", &text)?;
            s.ws.borrow_mut()
                .set_unit("unit", f, &text)
                .or_else(|e| fail(e.to_string()))
        });
    }
);

pub(super) const FIGURE: Command = entry!(
    "figure",
    "figure(\"title\") -> Figure",
    "start a figure (1000x700, x axis \"Time (s)\")",
    "The figure is built by the commands below and drawn by `save`.",
    |engine, _| {
        engine.register_type_with_name::<ScriptFigure>("Figure");
        engine.register_fn("figure", |title: Dynamic| -> RhaiResult<ScriptFigure> {
            let title = args::text("figure", "the title", &title)?;
            Ok(ScriptFigure(Rc::new(RefCell::new(Figure::new(title)))))
        });
    }
);

pub(super) const SERIES: Command = entry!(
    "series",
    "series(fig, F, \"style\", \"label\")",
    "add frame F over the point range against the left axis; style line, dashed, triangles or points",
    "The style may name a colour and a width (lines) or size (markers) after a colon: \
     `\"line:red:2\"`, `\"triangles:#1f77b4:6\"`. A series goes into the figure's current \
     panel (`panel`).",
    |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "series",
            move |f: Dynamic, n: Dynamic, st: Dynamic, l: Dynamic| {
                add_series(&s, "series", [&f, &n, &st, &l], false)
            },
        );
    }
);

pub(super) const SERIES_RIGHT: Command = entry!(
    "series_right",
    "series_right(fig, F, \"style\", \"label\")",
    "the same against the right-hand axis",
    "As `series`.",
    |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "series_right",
            move |f: Dynamic, n: Dynamic, st: Dynamic, l: Dynamic| {
                add_series(&s, "series_right", [&f, &n, &st, &l], true)
            },
        );
    }
);

pub(super) const SERIES_XY: Command = entry!(
    "series_xy",
    "series_xy(fig, X, Y, \"style\", \"label\")",
    "add frame Y against frame X, whole frames of one length (allan's τ and deviation, a gain against frequency)",
    "The style as for `series`.",
    |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "series_xy",
            move |f: Dynamic, x: Dynamic, y: Dynamic, st: Dynamic, l: Dynamic| {
                add_series_xy(&s, [&f, &x, &y, &st, &l])
            },
        );
    }
);

pub(super) const SPECTRUM: Command = entry!(
    "spectrum",
    "spectrum(fig, F, \"style\", \"label\")",
    "add the one-sided power spectrum (Hann) of frame F over the range; sets x to Hz and a log y axis",
    "Another form, `spectrum(fig, F, \"style\", \"label\", cutoff_hz, factor)`, multiplies the \
     PSD by factor below cutoff_hz (the memo's Fig. 20).",
    |engine, shared| {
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
    }
);

/// Registers `name(fig, "text")`, setting one text of the figure.
macro_rules! text_entry {
    ($name:literal, $sig:literal, $summary:literal, |$fig:ident, $t:ident| $body:expr) => {
        entry!(
            $name,
            $sig,
            $summary,
            "The text may be empty.",
            |engine, _| {
                engine.register_fn($name, |f: Dynamic, t: Dynamic| -> RhaiResult<()> {
                    let fig = figure_arg($name, &f)?;
                    let $t = args::text($name, "the text", &t)?;
                    let mut $fig = fig.0.borrow_mut();
                    $body;
                    Ok(())
                });
            }
        )
    };
}

pub(super) const XLABEL: Command = text_entry!(
    "xlabel",
    "xlabel(fig, \"text\")",
    "x-axis title",
    |fig, t| fig.x_axis.label = t
);
pub(super) const YLABEL: Command = text_entry!(
    "ylabel",
    "ylabel(fig, \"text\")",
    "left y-axis title of the current panel (put units in it)",
    |fig, t| fig.set_y_label(t)
);
pub(super) const YLABEL_RIGHT: Command = text_entry!(
    "ylabel_right",
    "ylabel_right(fig, \"text\")",
    "right y-axis title",
    |fig, t| fig.y_right.label = t
);
pub(super) const CAPTION: Command = text_entry!(
    "caption",
    "caption(fig, \"text\")",
    "text under the plot, word-wrapped",
    |fig, t| fig.caption = t
);

/// Registers `name(fig, lo, hi)`, fixing one axis range.
macro_rules! range_entry {
    ($name:literal, $sig:literal, $summary:literal, |$fig:ident, $r:ident| $body:expr) => {
        entry!(
            $name,
            $sig,
            $summary,
            "The lower end must be below the upper end; data outside is cut off at the frame.",
            |engine, _| {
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
                        let mut $fig = fig.0.borrow_mut();
                        let $r = Some((a, b));
                        $body;
                        Ok(())
                    },
                );
            }
        )
    };
}

pub(super) const XRANGE: Command = range_entry!(
    "xrange",
    "xrange(fig, x0, x1)",
    "fix the x range",
    |fig, r| fig.x_axis.range = r
);
pub(super) const YRANGE: Command = range_entry!(
    "yrange",
    "yrange(fig, y0, y1)",
    "fix the left y range of the current panel",
    |fig, r| fig.set_y_range(r)
);

/// Registers `name(fig)`, switching one figure setting on.
macro_rules! switch_entry {
    ($name:literal, $sig:literal, $summary:literal, |$fig:ident| $body:expr) => {
        entry!(
            $name,
            $sig,
            $summary,
            "Takes the figure only.",
            |engine, _| {
                engine.register_fn($name, |f: Dynamic| -> RhaiResult<()> {
                    let fig = figure_arg($name, &f)?;
                    let mut $fig = fig.0.borrow_mut();
                    $body;
                    Ok(())
                });
            }
        )
    };
}

pub(super) const LOGY: Command = switch_entry!(
    "logy",
    "logy(fig)",
    "base-10 log left y axis (of the current panel)",
    |fig| fig.set_log_y()
);
pub(super) const LOGX: Command = switch_entry!(
    "logx",
    "logx(fig)",
    "base-10 log x axis (Allan deviations, Bode plots)",
    |fig| fig.x_axis.scale = crate::plot::Scale::Log
);
pub(super) const GRID: Command = switch_entry!(
    "grid",
    "grid(fig)",
    "light grey grid lines at the major ticks",
    |fig| fig.grid = true
);

pub(super) const PANEL: Command = entry!(
    "panel",
    "panel(fig, n)",
    "draw what follows in stacked panel n (1 = top), all panels sharing the x axis",
    "Panels are numbered from 1 (the figure starts in panel 1) up to 8; every panel from 1 to \
     the highest used must hold a series. Series, reference lines, bars, `ylabel`, `yrange` and \
     `logy` apply to the current panel; the x axis, its title and the legend are shared. The \
     right-hand axis (`series_right`) is drawn on single-panel figures only.",
    |engine, _| {
        engine.register_fn("panel", |f: Dynamic, n: Dynamic| -> RhaiResult<()> {
            let fig = figure_arg("panel", &f)?;
            let n = args::integer("panel", "the panel number", &n)?;
            if !(1..=crate::plot::MAX_PANELS as i64).contains(&n) {
                return fail(format!(
                    "panel: the panel number must lie in 1..={}, found {n}",
                    crate::plot::MAX_PANELS
                ));
            }
            fig.0.borrow_mut().select_panel(n as usize - 1);
            Ok(())
        });
    }
);

pub(super) const COLOR: Command = entry!(
    "color",
    "color(fig, which, \"colour\")",
    "colour a series: which is its label or its number (1 = first added); colour \"#rrggbb\" or a name",
    "Names: black, grey, red, green, blue, orange, purple, brown, pink, olive, cyan. A label \
     that no series has, or a number past the last, is an error.",
    |engine, _| {
        engine.register_fn(
            "color",
            |f: Dynamic, which: Dynamic, c: Dynamic| -> RhaiResult<()> {
                const C: &str = "color";
                let fig = figure_arg(C, &f)?;
                let colour = parse_colour(C, &args::text(C, "the colour", &c)?)?;
                let mut fig = fig.0.borrow_mut();
                let i = series_index(C, &fig, &which)?;
                fig.series[i].color = colour;
                Ok(())
            },
        );
    }
);

pub(super) const LINEWIDTH: Command = entry!(
    "linewidth",
    "linewidth(fig, which, px)",
    "the line width of a series (which as for color), 1 to 10 pixels",
    "Markers keep their outline; use `markersize` for them.",
    |engine, _| {
        engine.register_fn(
            "linewidth",
            |f: Dynamic, which: Dynamic, w: Dynamic| -> RhaiResult<()> {
                const C: &str = "linewidth";
                let fig = figure_arg(C, &f)?;
                let w = pixels(C, "the width", &w, 10)?;
                let mut fig = fig.0.borrow_mut();
                let i = series_index(C, &fig, &which)?;
                fig.series[i].width_px = Some(w);
                Ok(())
            },
        );
    }
);

pub(super) const MARKERSIZE: Command = entry!(
    "markersize",
    "markersize(fig, which, px)",
    "the marker size of a triangles or points series (which as for color), 1 to 20 pixels",
    "For triangles the size is the half-width; for points the radius.",
    |engine, _| {
        engine.register_fn(
            "markersize",
            |f: Dynamic, which: Dynamic, w: Dynamic| -> RhaiResult<()> {
                const C: &str = "markersize";
                let fig = figure_arg(C, &f)?;
                let w = pixels(C, "the size", &w, 20)?;
                let mut fig = fig.0.borrow_mut();
                let i = series_index(C, &fig, &which)?;
                fig.series[i].marker_px = Some(w);
                Ok(())
            },
        );
    }
);

pub(super) const BOUNDS: Command = entry!(
    "bounds",
    "bounds(fig, y)",
    "dashed reference lines at +y and -y (\"bounds ±y\" in the legend)",
    "The sign of y is ignored.",
    |engine, _| {
        engine.register_fn("bounds", |f: Dynamic, y: Dynamic| -> RhaiResult<()> {
            let fig = figure_arg("bounds", &f)?;
            let y = args::number("bounds", "the bound", &y)?.abs();
            let mut fig = fig.0.borrow_mut();
            fig.push_ref_line(RefLine::labelled(y, format!("bounds ±{}", trim_number(y))));
            fig.push_ref_line(RefLine::new(-y));
            Ok(())
        });
    }
);

pub(super) const REFLINE: Command = entry!(
    "refline",
    "refline(fig, y, \"label\")",
    "one dashed reference line at y (label \"\" keeps it out of the legend)",
    "Drawn in the current panel, against the left axis.",
    |engine, _| {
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
                fig.0.borrow_mut().push_ref_line(line);
                Ok(())
            },
        );
    }
);

pub(super) const DELAYBAR: Command = entry!(
    "delaybar",
    "delaybar(fig, x0, len, y, \"label\")",
    "a bar from x0 to x0+len at height y with the label above (delays, Figs. 24-26)",
    "Drawn in the current panel, against the left axis.",
    |engine, _| {
        engine.register_fn(
            "delaybar",
            |f: Dynamic, x0: Dynamic, len: Dynamic, y: Dynamic, l: Dynamic| -> RhaiResult<()> {
                const C: &str = "delaybar";
                let fig = figure_arg(C, &f)?;
                let x0 = args::number(C, "the start x0", &x0)?;
                let len = args::number(C, "the length", &len)?;
                let y = args::number(C, "the height y", &y)?;
                let l = args::text(C, "the label", &l)?;
                fig.0.borrow_mut().push_bar(DelayBar::new(x0, len, y, l));
                Ok(())
            },
        );
    }
);

pub(super) const SAVE: Command = entry!(
    "save",
    "save(fig, \"file.png\") -> path",
    "render the figure as PNG or SVG (by extension) into --out; returns the path written",
    "The file is written whole or not at all (a temporary file renamed). Checks the run's \
     deadline first. `save(fig, \"file.png\", scale)` draws a PNG at a print scale from 1 to \
     8: scale times the pixels in each direction, text, lines and marks scaled alike, \
     96·scale dpi recorded in the file (an SVG has no scale).",
    |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "save",
            move |f: Dynamic, name: Dynamic| -> RhaiResult<String> {
                let fig = figure_arg("save", &f)?;
                let name = args::text("save", "the file name", &name)?;
                let fig = fig.0.borrow();
                save_figure(&s, "save", &fig, &name, 1.0)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "save",
            move |f: Dynamic, name: Dynamic, scale: Dynamic| -> RhaiResult<String> {
                let fig = figure_arg("save", &f)?;
                let name = args::text("save", "the file name", &name)?;
                let scale = args::number("save", "the print scale", &scale)?;
                let fig = fig.0.borrow();
                save_figure(&s, "save", &fig, &name, scale)
            },
        );
    }
);

pub(super) const POWSPEC: Command = entry!(
    "powspec",
    "powspec(S, D) -> #{resolution_hz, bins, peak_hz, total_power}",
    "one-sided PSD (Hann, 3 Hz sampling from the x labelling) of frame S over the range into frame D: point k+1 holds k*resolution_hz Hz; D's x axis is set to Hz from 0, so plots show frequency",
    "A raw periodogram; `welch` averages segments.",
    |engine, shared| {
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
);
