//! The smoothing commands' entries of the command table (issue 23):
//! `detrend` with breakpoints, `movmean` and `movmedian` with MATLAB's
//! windows and end-point rules, each with its registration beside it.

use super::args::{self, fail, RhaiResult};
use super::command::{frame_err, Command, Group};
use super::option_keys::{choice, count, flag, options_map, unknown};
use crate::dsp::smooth::{window_of, Endpoints, Trend};
use rhai::{Array, Dynamic};
pub(super) const DETREND: Command = Command {
    name: "detrend",
    signature: "detrend(S, D[, #{…}])",
    group: Group::Signal,
    summary: "D = S less its least-squares straight line (scipy.signal.detrend), or its mean, or a line per piece between breakpoints; options #{type, bp}",
    rules: "Options: `type` (\"linear\", the default, or \"constant\": the mean), `bp` (an \
            array of breakpoints for \"linear\", as SciPy's: 0-based sample indices, each the \
            first sample of a new piece, so frame point p is index p − 1; 0 and frlen(S) are \
            implied, repeats ignored, one past the end refused; each piece gets its own line, \
            not joined to the next). A one-point piece becomes 0. Whole frames; D gets S's \
            axis.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn("detrend", move |a: Dynamic, d: Dynamic| -> RhaiResult<()> {
            detrend_call(&s, &a, &d, None)
        });
        let s = shared.clone();
        engine.register_fn(
            "detrend",
            move |a: Dynamic, d: Dynamic, m: Dynamic| -> RhaiResult<()> {
                detrend_call(&s, &a, &d, Some(&m))
            },
        );
    },
};

fn detrend_call(
    s: &super::Shared,
    a: &Dynamic,
    d: &Dynamic,
    m: Option<&Dynamic>,
) -> RhaiResult<()> {
    const C: &str = "detrend";
    let a = args::frame(C, "the source frame", a)?;
    let d = args::frame(C, "the destination frame", d)?;
    let (mut trend, mut bp) = (Trend::Linear, Vec::new());
    if let Some(m) = m {
        for (key, value) in options_map(C, m, "#{type: \"linear\", bp: [100, 200]}")? {
            match key.as_str() {
                "type" => {
                    trend = match choice(C, "type", &value, &["linear", "constant", "l", "c"])? {
                        "linear" | "l" => Trend::Linear,
                        _ => Trend::Constant,
                    }
                }
                "bp" => {
                    if value.is_array() {
                        let arr: Array = value.into_array().expect("checked");
                        bp = arr
                            .iter()
                            .enumerate()
                            .map(|(i, v)| count(C, &format!("bp[{i}]"), v))
                            .collect::<RhaiResult<Vec<usize>>>()?;
                    } else {
                        bp = vec![count(C, "bp", &value)?];
                    }
                }
                other => return unknown(C, other, "type, bp"),
            }
        }
    }
    s.ws.borrow_mut()
        .detrend_with(a, d, trend, &bp)
        .map_err(frame_err)
}

macro_rules! moving_rules {
    () => {
        "The window as MATLAB's: `n` points, odd n centred (i − (n−1)/2 … \
i + (n−1)/2), even n from i − n/2 to i + n/2 − 1; `[kb, kf]` is kb points before and kf after. \
Options: `endpoints` (\"shrink\", the default: windows shortened at the ends; \"discard\": \
only points with a whole window, frlen(S) − kb − kf of them, D starting at S's point kb + 1; a \
number: the points without a whole window get it; MATLAB's \"fill\" puts NaN there, which a \
frame cannot hold, so give the number), `omitnan` (true or false: a frame holds no NaN, so \
both give the same). Whole frames."
    };
}

fn moving_call(
    s: &super::Shared,
    command: &'static str,
    a: &Dynamic,
    d: &Dynamic,
    w: &Dynamic,
    m: Option<&Dynamic>,
) -> RhaiResult<()> {
    let a = args::frame(command, "the source frame", a)?;
    let d = args::frame(command, "the destination frame", d)?;
    let (kb, kf) = if w.is_array() {
        let arr: Array = w.clone().into_array().expect("checked");
        match arr.as_slice() {
            [b, f] => (count(command, "kb", b)?, count(command, "kf", f)?),
            _ => {
                return fail(format!(
                    "{command}: a window [kb, kf] takes two counts, found {} items",
                    arr.len()
                ))
            }
        }
    } else {
        let n = args::integer(command, "the window", w)?;
        if n < 1 {
            return fail(format!(
                "{command}: a window of {n} points: it must be at least 1"
            ));
        }
        window_of(n as usize)
    };
    let mut endpoints = Endpoints::Shrink;
    if let Some(m) = m {
        for (key, value) in options_map(command, m, "#{endpoints: \"discard\"}")? {
            match key.as_str() {
                "endpoints" => {
                    endpoints = if value.is_string() {
                        match choice(command, "endpoints", &value, &["shrink", "discard", "fill"])?
                        {
                            "shrink" => Endpoints::Shrink,
                            "discard" => Endpoints::Discard,
                            _ => {
                                return fail(format!(
                                    "{command}: endpoints \"fill\" puts NaN at the ends, which \
                                     a frame cannot hold: give the fill value as a number, as \
                                     #{{endpoints: 0.0}}"
                                ))
                            }
                        }
                    } else {
                        Endpoints::Fill(args::number(command, "endpoints", &value)?)
                    }
                }
                "omitnan" => {
                    flag(command, "omitnan", &value)?;
                }
                other => return unknown(command, other, "endpoints, omitnan"),
            }
        }
    }
    s.ws.borrow_mut()
        .moving_with(command, a, d, kb, kf, endpoints)
        .map_err(frame_err)
}

macro_rules! moving_command {
    ($name:literal) => {
        |engine, shared| {
            let s = shared.clone();
            engine.register_fn(
                $name,
                move |a: Dynamic, d: Dynamic, w: Dynamic| -> RhaiResult<()> {
                    moving_call(&s, $name, &a, &d, &w, None)
                },
            );
            let s = shared.clone();
            engine.register_fn(
                $name,
                move |a: Dynamic, d: Dynamic, w: Dynamic, m: Dynamic| -> RhaiResult<()> {
                    moving_call(&s, $name, &a, &d, &w, Some(&m))
                },
            );
        }
    };
}

pub(super) const MOVMEAN: Command = Command {
    name: "movmean",
    signature: "movmean(S, D, n[, #{…}])",
    group: Group::Signal,
    summary: "moving mean over a window of n points, or of kb before and kf after given n as [kb, kf] (MATLAB's movmean); options #{endpoints, omitnan}",
    rules: moving_rules!(),
    register: moving_command!("movmean"),
};

pub(super) const MOVMEDIAN: Command = Command {
    name: "movmedian",
    signature: "movmedian(S, D, n[, #{…}])",
    group: Group::Signal,
    summary: "moving median over n points or [kb, kf] (MATLAB's movmedian); options #{endpoints, omitnan}",
    rules: concat!(
        "An even count of values takes the mean of the two middle ones. Removes spikes \
            that a mean would smear. ",
        moving_rules!()
    ),
    register: moving_command!("movmedian"),
};
