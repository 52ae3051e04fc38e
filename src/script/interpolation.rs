//! The interpolation commands' entries of the command table (issue 23):
//! `interp` on a frame's even axis and `interp_xy` through irregular knots,
//! with interp1d's kinds, fill values, extrapolation and CubicSpline's
//! `bc_type`, each with its registration beside it.

use super::args::{self, fail, RhaiResult};
use super::command::{frame_err, Command, Group};
use super::option_keys::{choice, flag, options_map, unknown};
use crate::dsp::interp1d::{Bc, Kind, Outside};
use rhai::Dynamic;

const INTERP_KEYS: &str = "kind, left, right, extrapolate, bc_type";

/// `interp`'s kind string or options map.
fn interp_options(command: &str, value: Option<&Dynamic>) -> RhaiResult<(Kind, Outside)> {
    let mut kind = "linear";
    let mut bc = Bc::NotAKnot;
    let mut bc_given = false;
    let mut out = Outside::default();
    let kinds = [
        "linear",
        "cubic",
        "nearest",
        "previous",
        "next",
        "quadratic",
    ];
    match value {
        None => {}
        Some(v) if v.is_string() => kind = choice(command, "the kind", v, &kinds)?,
        Some(v) => {
            for (key, value) in options_map(command, v, "#{kind: \"cubic\", extrapolate: true}")? {
                match key.as_str() {
                    "kind" => kind = choice(command, "kind", &value, &kinds)?,
                    "left" => out.left = Some(args::number(command, "left", &value)?),
                    "right" => out.right = Some(args::number(command, "right", &value)?),
                    "extrapolate" => out.extrapolate = flag(command, "extrapolate", &value)?,
                    "bc_type" => {
                        bc_given = true;
                        bc = match choice(
                            command,
                            "bc_type",
                            &value,
                            &["not-a-knot", "natural", "clamped", "periodic"],
                        )? {
                            "not-a-knot" => Bc::NotAKnot,
                            "natural" => Bc::Natural,
                            "clamped" => Bc::Clamped,
                            _ => Bc::Periodic,
                        }
                    }
                    other => return unknown(command, other, INTERP_KEYS),
                }
            }
        }
    }
    if bc_given && kind != "cubic" {
        return fail(format!(
            "{command}: bc_type is the cubic spline's: give it with kind \"cubic\""
        ));
    }
    let kind = match kind {
        "linear" => Kind::Linear,
        "cubic" => Kind::Cubic(bc),
        "nearest" => Kind::Nearest,
        "previous" => Kind::Previous,
        "next" => Kind::Next,
        _ => Kind::Quadratic,
    };
    Ok((kind, out))
}

macro_rules! interp_rules {
    () => {
        " The kind, a string or the `kind` of an options map: \"linear\" \
(numpy.interp), \"nearest\" (half-way points go down, as interp1d's), \"previous\", \
\"next\", \"quadratic\" (interp1d's: the interpolating quadratic B-spline, knots at the \
inner midpoints), \"cubic\" (scipy.interpolate.CubicSpline with `bc_type` \"not-a-knot\", \
the default, \"natural\" (second derivative 0 at the ends), \"clamped\" (first derivative \
0) or \"periodic\" (the first and last values must be equal)). A point outside the knots \
takes `left` (below) or `right` (above) when given, as numpy.interp; else with \
`extrapolate: true` the end piece continued (interp1d's fill_value=\"extrapolate\"; a \
periodic spline repeats; \"previous\" below the first knot and \"next\" past the last have \
no value, an error); else it is an error naming the point (within 1e-9 of the span counts as \
inside)."
    };
}

pub(super) const INTERP: Command = Command {
    name: "interp",
    signature: "interp(S, T, D[, kind | #{…}])",
    group: Group::Signal,
    summary: "S (knots on its own x axis) at the x values of frame T's axis: linear, or a kind; options #{kind, left, right, extrapolate, bc_type} as interp1d/CubicSpline/numpy.interp",
    rules: concat!(
        "D gets T's length and x axis. `interp(S, T, D, \"cubic\")` and `interp(S, T, D, \
            #{kind: \"cubic\", bc_type: \"natural\", extrapolate: true})`. Whole frames.",
        interp_rules!()
    ),
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "interp",
            move |a: Dynamic, t: Dynamic, d: Dynamic| -> RhaiResult<()> {
                interp_call(&s, [&a, &t, &d], None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "interp",
            move |a: Dynamic, t: Dynamic, d: Dynamic, k: Dynamic| -> RhaiResult<()> {
                interp_call(&s, [&a, &t, &d], Some(&k))
            },
        );
    },
};

fn interp_call(s: &super::Shared, f: [&Dynamic; 3], k: Option<&Dynamic>) -> RhaiResult<()> {
    const C: &str = "interp";
    let a = args::frame(C, "the source frame", f[0])?;
    let t = args::frame(C, "the frame giving the x values", f[1])?;
    let d = args::frame(C, "the destination frame", f[2])?;
    let (kind, out) = interp_options(C, k)?;
    s.ws.borrow_mut()
        .interp_with(a, t, d, kind, out)
        .map_err(frame_err)
}

pub(super) const INTERP_XY: Command = Command {
    name: "interp_xy",
    signature: "interp_xy(X, Y, T, D[, kind | #{…}])",
    group: Group::Signal,
    summary: "the curve through irregular knots (x from frame X's values, y from Y's) at the x values held in frame T, into D (numpy.interp); kinds and options #{kind, left, right, extrapolate, bc_type} as interp",
    rules: concat!(
        "X's values must increase; X and Y must be as long. D gets T's length; its x axis: \
            the targets themselves when they are evenly spaced (point 1 at T's first value, \
            their step, in s), else T's own axis. For a log's own irregular stamps: \
            `readcsv([1, 2], \"log.csv\", [\"t\", \"gx\"]); point(1, n); ramp(3, n); …`. \
            Whole frames.",
        interp_rules!()
    ),
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "interp_xy",
            move |x: Dynamic, y: Dynamic, t: Dynamic, d: Dynamic| -> RhaiResult<()> {
                interp_xy_call(&s, [&x, &y, &t, &d], None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "interp_xy",
            move |x: Dynamic, y: Dynamic, t: Dynamic, d: Dynamic, k: Dynamic| -> RhaiResult<()> {
                interp_xy_call(&s, [&x, &y, &t, &d], Some(&k))
            },
        );
    },
};

fn interp_xy_call(s: &super::Shared, f: [&Dynamic; 4], k: Option<&Dynamic>) -> RhaiResult<()> {
    const C: &str = "interp_xy";
    let x = args::frame(C, "the knots' x frame", f[0])?;
    let y = args::frame(C, "the knots' value frame", f[1])?;
    let t = args::frame(C, "the frame of x values wanted", f[2])?;
    let d = args::frame(C, "the destination frame", f[3])?;
    let (kind, out) = interp_options(C, k)?;
    s.ws.borrow_mut()
        .interp_xy_with(x, y, t, d, kind, out)
        .map_err(frame_err)
}
