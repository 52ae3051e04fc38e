//! The correlation commands' entries of the command table (issue 23):
//! `xcorr` with SciPy's modes and MATLAB's normalisations and maxlag, and
//! `finddelay` (MATLAB's integer answer and tie rule, or the refined lag),
//! each with its registration beside it.

use super::args::{self, RhaiResult};
use super::command::{frame_err, Command, Group};
use super::option_keys::{choice, count, flag, options_map, unknown};
use crate::dsp::lags::{Mode, Normalize};
use crate::frames::DelayOptions;
use rhai::{Dynamic, Map};

pub(super) const XCORR: Command = Command {
    name: "xcorr",
    signature: "xcorr(A, B, D[, #{…}])",
    group: Group::Signal,
    summary: "cross-correlation D(τ) = Σ A[n]·B[n+τ], x in lag units (τ·dx), positive τ when B is later; options #{mode, normalize, maxlag}",
    rules: "The lag convention: D at lag τ is Σ A[n]·B[n+τ], which peaks at τ = d when B is A \
            delayed by d samples; it is `scipy.signal.correlate(B, A, mode)` and MATLAB's \
            `xcorr(B, A)` (MATLAB's `xcorr(A, B)` is the same with the lags negated). Options: \
            `mode` (\"full\", the default: lags −(frlen(A) − 1) … frlen(B) − 1; \"same\": \
            frlen(B) values centred as SciPy centres them; \"valid\": |frlen(B) − frlen(A)| + \
            1 values without zero padding), `normalize` (MATLAB's: \"none\", the raw sums, \
            default; \"biased\": /N; \"unbiased\": /(N − |τ|); \"coeff\": /√(ΣA²·ΣB²), 1 \
            at lag 0 for a signal with itself; N the longer length, MATLAB padding the \
            shorter with zeros), `maxlag` (MATLAB's: lags −maxlag … maxlag, zeros where the \
            signals do not overlap; with mode \"full\" only). By FFT. D's first x is the first \
            lag times dx. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "xcorr",
            move |a: Dynamic, b: Dynamic, d: Dynamic| -> RhaiResult<()> {
                xcorr_call(&s, [&a, &b, &d], None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "xcorr",
            move |a: Dynamic, b: Dynamic, d: Dynamic, m: Dynamic| -> RhaiResult<()> {
                xcorr_call(&s, [&a, &b, &d], Some(&m))
            },
        );
    },
};

fn xcorr_call(s: &super::Shared, f: [&Dynamic; 3], m: Option<&Dynamic>) -> RhaiResult<()> {
    const C: &str = "xcorr";
    let a = args::frame(C, "the first frame", f[0])?;
    let b = args::frame(C, "the second frame", f[1])?;
    let d = args::frame(C, "the destination frame", f[2])?;
    let (mut mode, mut norm, mut maxlag) = (Mode::Full, Normalize::None, None);
    if let Some(m) = m {
        for (key, value) in options_map(C, m, "#{mode: \"same\", normalize: \"coeff\"}")? {
            match key.as_str() {
                "mode" => {
                    mode = match choice(C, "mode", &value, &["full", "same", "valid"])? {
                        "full" => Mode::Full,
                        "same" => Mode::Same,
                        _ => Mode::Valid,
                    }
                }
                "normalize" | "scaleopt" => {
                    norm = match choice(
                        C,
                        "normalize",
                        &value,
                        &["none", "biased", "unbiased", "coeff", "normalized"],
                    )? {
                        "none" => Normalize::None,
                        "biased" => Normalize::Biased,
                        "unbiased" => Normalize::Unbiased,
                        _ => Normalize::Coeff,
                    }
                }
                "maxlag" => maxlag = Some(count(C, "maxlag", &value)?),
                other => return unknown(C, other, "mode, normalize, maxlag"),
            }
        }
    }
    s.ws.borrow_mut()
        .xcorr_with(a, b, d, mode, norm, maxlag)
        .map_err(frame_err)
}

pub(super) const FINDDELAY: Command = Command {
    name: "finddelay",
    signature: "finddelay(A, B[, #{…}]) -> #{lag_s, lag, r}",
    group: Group::Signal,
    summary: "how far B lags A (positive when B is later): refined below a sample by default; MATLAB's finddelay with #{integer: true, demean: false}; options #{maxlag, integer, demean}",
    rules: "`lag_s` is in x units (A and B must share a step; their first x values are taken \
            into account), `lag` in samples, `r` the correlation coefficient there. Default \
            (integer false, demean true): means removed, the largest correlation's lag refined \
            on the band-limited interpolation of the correlation (Newton on its slope), within \
            a hundredth of a sample for a smooth signal. `integer: true`: the whole lag of the \
            largest |correlation| within −maxlag … maxlag (default max(frlen(A), frlen(B)) − \
            1), among equal ones the smallest |lag|, and of ±lag the positive one: with \
            `demean: false` MATLAB's `finddelay(A, B, maxlag)` (`finddelay([1 2 3], [0 0 1 2 \
            3])` is 2), 0 when a signal is all zeros. maxlag needs integer. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn("finddelay", move |a: Dynamic, b: Dynamic| -> RhaiResult<Map> {
            finddelay_call(&s, &a, &b, None)
        });
        let s = shared.clone();
        engine.register_fn(
            "finddelay",
            move |a: Dynamic, b: Dynamic, m: Dynamic| -> RhaiResult<Map> {
                finddelay_call(&s, &a, &b, Some(&m))
            },
        );
    },
};

fn finddelay_call(
    s: &super::Shared,
    a: &Dynamic,
    b: &Dynamic,
    m: Option<&Dynamic>,
) -> RhaiResult<Map> {
    const C: &str = "finddelay";
    let a = args::frame(C, "the first frame", a)?;
    let b = args::frame(C, "the second frame", b)?;
    let mut o = DelayOptions {
        demean: true,
        ..DelayOptions::default()
    };
    if let Some(m) = m {
        for (key, value) in options_map(C, m, "#{integer: true, demean: false}")? {
            match key.as_str() {
                "maxlag" => {
                    // MATLAB: a negative maxlag is replaced by its absolute value.
                    let n = args::integer(C, "maxlag", &value)?;
                    o.maxlag = Some(n.unsigned_abs() as usize);
                }
                "integer" => o.integer = flag(C, "integer", &value)?,
                "demean" => o.demean = flag(C, "demean", &value)?,
                other => return unknown(C, other, "maxlag, integer, demean"),
            }
        }
    }
    let d = s.ws.borrow().finddelay_with(a, b, o).map_err(frame_err)?;
    let mut m = Map::new();
    m.insert("lag_s".into(), d.lag_s.into());
    if o.integer {
        m.insert("lag".into(), (d.lag as i64).into());
    } else {
        m.insert("lag".into(), d.lag.into());
    }
    m.insert("r".into(), d.r.into());
    Ok(m)
}
