//! The rate-change commands' entries of the command table (issue 23):
//! `decimate` (SciPy's IIR default or the FIR), `resample` (polyphase,
//! with a window and padtype) and `resample_fft`, each with its
//! registration beside it.

use super::args::{self, fail, RhaiResult};
use super::command::{frame_err, Command, Group};
use super::filter_args::{boolean, options, window_arg};
use super::sigproc::say_notices;
use crate::dsp::decimate::{Background, DecimateType};
use rhai::{Dynamic, Map};

fn decimate_call(
    s: &super::Shared,
    a: &Dynamic,
    d: &Dynamic,
    q: &Dynamic,
    o: Option<&Dynamic>,
) -> RhaiResult<()> {
    const C: &str = "decimate";
    let a = args::frame(C, "the source frame", a)?;
    let d = args::frame(C, "the destination frame", d)?;
    let q = args::integer(C, "the factor q", q)?;
    let mut ftype = DecimateType::Iir;
    let mut n = None;
    let mut zero_phase = true;
    if let Some(o) = o {
        let m = options(C, o, &["ftype", "n", "zero_phase"])?;
        if let Some(v) = m.get("ftype") {
            ftype = match args::text(C, "ftype", v)?.as_str() {
                "iir" => DecimateType::Iir,
                "fir" => DecimateType::Fir,
                other => {
                    return fail(format!(
                        "{C}: ftype must be \"iir\" or \"fir\", found \"{}\"",
                        other.escape_debug()
                    ))
                }
            };
        }
        if let Some(v) = m.get("n") {
            n = Some(args::integer(C, "n (the filter order)", v)?);
        }
        if let Some(v) = m.get("zero_phase") {
            zero_phase = boolean(C, "zero_phase", v)?;
        }
    }
    s.ws.borrow_mut()
        .decimate_opts(a, d, q, n, ftype, zero_phase)
        .map_err(frame_err)
}

pub(super) const DECIMATE: Command = Command {
    name: "decimate",
    signature: "decimate(S, D, q[, #{ftype, n, zero_phase}])",
    group: Group::Signal,
    summary: "every q-th point of S after an anti-alias filter, as scipy.signal.decimate (default IIR: Chebyshev I order 8, forward-backward)",
    rules: "SciPy's defaults: `ftype: \"iir\"`, a Chebyshev type I of order `n` = 8, 0.05 dB \
            ripple, corner 0.8/q of Nyquist, applied with `zero_phase: true` by sosfiltfilt \
            (odd padding), then every q-th point from the first. `ftype: \"fir\"`: a Hamming \
            FIR of `n` + 1 taps (n default 20·q), cut-off 1/q of Nyquist, applied centred \
            (zero_phase, as resample_poly) or causally. ceil(n/q) points; D's step is \
            q·xstep(S). (Before issue 23 the default was the FIR; give `#{ftype: \"fir\"}` for \
            it.) Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "decimate",
            move |a: Dynamic, d: Dynamic, q: Dynamic| -> RhaiResult<()> {
                decimate_call(&s, &a, &d, &q, None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "decimate",
            move |a: Dynamic, d: Dynamic, q: Dynamic, o: Dynamic| -> RhaiResult<()> {
                decimate_call(&s, &a, &d, &q, Some(&o))
            },
        );
    },
};

fn resample_call(
    s: &super::Shared,
    a: &Dynamic,
    d: &Dynamic,
    r: &Dynamic,
    o: Option<&Dynamic>,
) -> RhaiResult<Map> {
    const C: &str = "resample";
    let a = args::frame(C, "the source frame", a)?;
    let d = args::frame(C, "the destination frame", d)?;
    let r = args::number(C, "the rate (Hz)", r)?;
    let mut window = None;
    let mut bg = Background::Constant;
    if let Some(o) = o {
        let m = options(C, o, &["window", "padtype"])?;
        if let Some(v) = m.get("window") {
            window = Some(window_arg(C, v)?);
        }
        if let Some(v) = m.get("padtype") {
            let t = args::text(C, "the padtype", v)?;
            bg = Background::parse(&t).ok_or_else(|| {
                args::fail::<()>(format!(
                    "{C}: the padtype must be \"constant\", \"mean\", \"median\", \"minimum\" \
                     or \"maximum\", found \"{}\"",
                    t.escape_debug()
                ))
                .unwrap_err()
            })?;
        }
    }
    let info =
        s.ws.borrow_mut()
            .resample_opts(a, d, r, window, bg)
            .map_err(frame_err);
    say_notices(s);
    let info = info?;
    let mut m = Map::new();
    m.insert("method".into(), info.method.into());
    m.insert("up".into(), (info.up as i64).into());
    m.insert("down".into(), (info.down as i64).into());
    m.insert("rate_hz".into(), info.rate_hz.into());
    m.insert("rate_error".into(), info.rate_error.into());
    Ok(m)
}

pub(super) const RESAMPLE: Command = Command {
    name: "resample",
    signature:
        "resample(S, D, rate_hz[, #{window, padtype}]) -> #{method, up, down, rate_hz, rate_error}",
    group: Group::Signal,
    summary:
        "S at a new sample rate, anti-aliased (as SciPy's resample_poly), at any ratio of rates",
    rules: "When the new rate over S's (1 / xstep) is a ratio up/down of integers up to 10000 \
            within 1e-9 (100 Hz → 3 Hz is 3/100), polyphase as SciPy's resample_poly: Kaiser \
            (β = 5) FIR of 20·max(up, down) + 1 taps, cut-off at the lower Nyquist. Any other \
            ratio (a logger's clock a few ppm off) is done at the exact ratio by the same \
            filter taken as a continuous windowed sinc (10 periods of the lower rate each side, \
            DC gain 1), and stderr says so. Options as resample_poly's: `window` the FIR's \
            window by get_window name (\"hamming\", \"hann\", \"blackman\", \"boxcar\", \
            [\"kaiser\", β]; default [\"kaiser\", 5.0]; another window needs an exact ratio), \
            `padtype` \"constant\" (zeros beyond the ends, default), or \"mean\", \"median\", \
            \"minimum\", \"maximum\" (that value of S taken off before filtering and put back \
            after, so the ends do not droop). ceil(n·rate/rate_S) points, the first at S's first \
            x; at least 2 must remain. Returns what it did: `method` (\"polyphase\", \"sinc\" or \
            \"copy\"), `up`, `down` (0 for sinc), `rate_hz` (D's rate, 1 / xstep(D)) and \
            `rate_error` (its relative error, below 1e-9). The output and the filter are \
            estimated against `--max-memory` before they are made, and the loop checks \
            `--timeout`. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "resample",
            move |a: Dynamic, d: Dynamic, r: Dynamic| -> RhaiResult<Map> {
                resample_call(&s, &a, &d, &r, None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "resample",
            move |a: Dynamic, d: Dynamic, r: Dynamic, o: Dynamic| -> RhaiResult<Map> {
                resample_call(&s, &a, &d, &r, Some(&o))
            },
        );
    },
};

pub(super) const RESAMPLE_FFT: Command = Command {
    name: "resample_fft",
    signature: "resample_fft(S, D, num)",
    group: Group::Signal,
    summary: "S resampled to num points by the FFT method (as scipy.signal.resample(x, num))",
    rules: "The spectrum is cut or zero-padded to num points (the unpaired Nyquist bin split or \
            joined as SciPy does), so S is taken as one period of a periodic signal: the ends \
            ring unless S wraps smoothly. D's step is xstep(S)·frlen(S)/num, its first point at \
            S's. Both transforms are estimated against --max-memory first. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "resample_fft",
            move |a: Dynamic, d: Dynamic, n: Dynamic| -> RhaiResult<()> {
                const C: &str = "resample_fft";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let n = args::integer(C, "num", &n)?;
                s.ws.borrow_mut().resample_fft(a, d, n).map_err(frame_err)
            },
        );
    },
};
