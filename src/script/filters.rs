//! The filter commands' entries of the command table (issue 23), each with
//! its registration beside it: designs (`iirfilter`, `firwin`, `freqz`),
//! filters at a frame's own rate (`butter`, `cheby1`, `cheby2`, `ellip`,
//! `bessel`, `iirnotch`, `iirpeak`), applying a design (`sosfilt`,
//! `sosfiltfilt`, `filtfilt`, `lfilter`); the rate changes (`decimate`,
//! `resample`, `resample_fft`) are in `rates.rs`, the argument readers in
//! `filter_args.rs`. Thin bindings over `dsp::iir_design`,
//! `dsp::fir` and the `Workspace` methods of `src/frames/filtering.rs`.

use super::args::{self, fail, RhaiResult};
use super::command::{frame_err, Command, Group};
use super::filter_args::{
    band, band_type, boolean, corners, design_arg, design_map, iir_options, options, pad_options,
    sos_arg, window_arg,
};
pub(super) use super::rates::{DECIMATE, RESAMPLE, RESAMPLE_FFT};
use super::sigproc::numbers;
use crate::dsp::filtfilt::PadType;
use crate::dsp::fir::Window;
use crate::dsp::iir_design::{self, FilterKind};
use crate::frames::Edges;
use rhai::{Array, Dynamic, Map};

macro_rules! butter_like {
    ($name:literal, $zero_phase:expr) => {
        |engine: &mut rhai::Engine, shared: &std::rc::Rc<super::Shared>| {
            let s = shared.clone();
            engine.register_fn(
                $name,
                move |a: Dynamic,
                      d: Dynamic,
                      order: Dynamic,
                      fc: Dynamic,
                      kind: Dynamic|
                      -> RhaiResult<()> {
                    if $zero_phase && order.is_array() {
                        // filtfilt(S, D, b, a, #{…})
                        return filtfilt_ba(&s, &a, &d, &order, &fc, Some(&kind));
                    }
                    let a = args::frame($name, "the source frame", &a)?;
                    let d = args::frame($name, "the destination frame", &d)?;
                    let order = args::integer($name, "the order", &order)?;
                    let band = band($name, &fc, &kind)?;
                    s.ws.borrow_mut()
                        .butter($name, a, d, order, band, $zero_phase)
                        .map_err(frame_err)
                },
            );
        }
    };
}

/// `filtfilt(S, D, b, a[, #{padtype, padlen, method}])`.
fn filtfilt_ba(
    s: &super::Shared,
    a: &Dynamic,
    d: &Dynamic,
    b: &Dynamic,
    den: &Dynamic,
    opts: Option<&Dynamic>,
) -> RhaiResult<()> {
    const C: &str = "filtfilt";
    let a = args::frame(C, "the source frame", a)?;
    let d = args::frame(C, "the destination frame", d)?;
    let b = numbers(C, "b", b)?;
    let den = numbers(C, "a", den)?;
    let mut pad = PadType::Odd;
    let mut padlen = None;
    let mut gust = false;
    if let Some(o) = opts {
        let m = options(C, o, &["padtype", "padlen", "method"])?;
        (pad, padlen) = pad_options(C, &m)?;
        if let Some(v) = m.get("method") {
            gust = match args::text(C, "the method", v)?.as_str() {
                "pad" => false,
                "gust" => true,
                other => {
                    return fail(format!(
                        "{C}: the method must be \"pad\" or \"gust\", found \"{}\"",
                        other.escape_debug()
                    ))
                }
            };
        }
    }
    let edges = if gust {
        Edges::Gust
    } else {
        Edges::Pad(pad, padlen)
    };
    s.ws.borrow_mut()
        .filtfilt_ba(a, d, &b, &den, edges)
        .map_err(frame_err)
}

fn iirfilter_call(
    order: &Dynamic,
    fc: &Dynamic,
    btype: &Dynamic,
    fs: &Dynamic,
    opts: Option<&Dynamic>,
) -> RhaiResult<Map> {
    const C: &str = "iirfilter";
    let order = args::integer(C, "the order", order)?;
    let wn = corners(C, fc)?;
    let band = band_type(C, btype)?;
    let fs = args::number(C, "the sample rate (Hz)", fs)?;
    let (kind, output) = iir_options(C, opts)?;
    let order = usize::try_from(order).unwrap_or(0);
    let zpk =
        iir_design::iirfilter(order, &wn, band, kind, fs).or_else(|e| fail(format!("{C}: {e}")))?;
    design_map(&zpk, &output)
}

/// The rules shared by the design-and-apply commands.
const DESIGN_APPLY: &str = "Designed as SciPy's function of the same name with \
`fs = 1 / xstep(S)` and `output=\"sos\"`, then applied **forward** from rest, as `sosfilt` \
(causal, like `butter`; for zero phase design with `iirfilter` and apply with `sosfiltfilt`). \
`btype` is \"low\", \"high\", \"band\" or \"stop\" (or SciPy's lowpass, highpass, bandpass, \
bandstop); band types take `fc` as [f1, f2] in Hz, strictly between 0 and half the rate. \
Orders 1 to 100. Whole frames; D gets S's x axis.";

// The six script arguments and the family: one call site per command.
#[allow(clippy::too_many_arguments)]
fn design_apply(
    s: &super::Shared,
    command: &'static str,
    a: &Dynamic,
    d: &Dynamic,
    order: &Dynamic,
    fc: &Dynamic,
    btype: &Dynamic,
    kind: FilterKind,
) -> RhaiResult<()> {
    let a = args::frame(command, "the source frame", a)?;
    let d = args::frame(command, "the destination frame", d)?;
    let order = args::integer(command, "the order", order)?;
    let wn = corners(command, fc)?;
    let band = band_type(command, btype)?;
    let mut ws = s.ws.borrow_mut();
    let sos = ws
        .design_at(command, a, order, &wn, band, kind)
        .map_err(frame_err)?;
    ws.apply_sos(command, a, d, &sos, None).map_err(frame_err)
}

pub(super) const IIRFILTER: Command = Command {
    name: "iirfilter",
    signature: "iirfilter(order, fc_hz, btype, fs_hz[, #{ftype, rp, rs, output}]) -> design map",
    group: Group::Signal,
    summary: "an IIR design as scipy.signal.iirfilter: #{sos: [[b0,b1,b2,a0,a1,a2], …]}, #{b, a} or #{z, p, k}",
    rules: "`ftype` \"butter\" (default), \"cheby1\" (needs `rp`, dB), \"cheby2\" (needs `rs`, \
            dB), \"ellip\" (both) or \"bessel\" (norm \"phase\"); `btype` \"low\", \"high\", \
            \"band\", \"stop\" (or lowpass, highpass, bandpass, bandstop); `fc_hz` a number or \
            [f1, f2] strictly between 0 and fs/2. `output` \"sos\" (default; SciPy's zpk2sos \
            pairing \"nearest\", the gain in the first section), \"ba\" (polynomials, highest \
            power first: ill-conditioned at high orders), or \"zpk\" (zeros and poles as [re, \
            im] pairs, gain k). SciPy's steps: the analog prototype (buttap, cheb1ap, cheb2ap, \
            ellipap, besselap), lp2lp/lp2hp/lp2bp/lp2bs in zpk at the pre-warped corners, \
            bilinear_zpk; the designs agree with SciPy's to 1e-10. Orders 1 to 100 (Bessel's \
            polynomial is evaluated exactly above order 25). The map is what `sosfilt`, `sosfiltfilt` and `freqz` take: \
            `let f = iirfilter(6, [1.0, 5.0], \"band\", 100.0, #{ftype: \"ellip\", rp: 0.5, rs: \
            60.0}); sosfiltfilt(1, 2, f);`.",
    register: |engine, _shared| {
        engine.register_fn(
            "iirfilter",
            |o: Dynamic, fc: Dynamic, bt: Dynamic, fs: Dynamic| -> RhaiResult<Map> {
                iirfilter_call(&o, &fc, &bt, &fs, None)
            },
        );
        engine.register_fn(
            "iirfilter",
            |o: Dynamic, fc: Dynamic, bt: Dynamic, fs: Dynamic, opts: Dynamic| -> RhaiResult<Map> {
                iirfilter_call(&o, &fc, &bt, &fs, Some(&opts))
            },
        );
    },
};

pub(super) const SOSFILT: Command = Command {
    name: "sosfilt",
    signature: "sosfilt(S, D, sos)",
    group: Group::Signal,
    summary: "D = S through second-order sections, forward from rest (as scipy.signal.sosfilt)",
    rules: "`sos` is an array of sections [b0, b1, b2, a0, a1, a2] with every a0 = 1, or a \
            design map from `iirfilter` (its `sos`). Direct form II transposed. Whole frames; \
            D gets S's x axis.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "sosfilt",
            move |a: Dynamic, d: Dynamic, sos: Dynamic| -> RhaiResult<()> {
                const C: &str = "sosfilt";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let sos = sos_arg(C, &sos)?;
                s.ws.borrow_mut()
                    .apply_sos(C, a, d, &sos, None)
                    .map_err(frame_err)
            },
        );
    },
};

pub(super) const SOSFILTFILT: Command = Command {
    name: "sosfiltfilt",
    signature: "sosfiltfilt(S, D, sos[, #{padtype, padlen}])",
    group: Group::Signal,
    summary: "zero-phase filtering by second-order sections, forward then backward (as scipy.signal.sosfiltfilt)",
    rules: "`sos` as `sosfilt`. `padtype` \"odd\" (default), \"even\", \"constant\" or \"none\"; \
            `padlen` the points added at each end (default 3·(2·sections + 1), less the \
            sections whose b2 and a2 are both 0); S must hold more points than the padding. \
            Each pass starts in steady state on its first value (sosfilt_zi). Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "sosfiltfilt",
            move |a: Dynamic, d: Dynamic, sos: Dynamic| -> RhaiResult<()> {
                const C: &str = "sosfiltfilt";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let sos = sos_arg(C, &sos)?;
                s.ws.borrow_mut()
                    .apply_sos(C, a, d, &sos, Some((PadType::Odd, None)))
                    .map_err(frame_err)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "sosfiltfilt",
            move |a: Dynamic, d: Dynamic, sos: Dynamic, o: Dynamic| -> RhaiResult<()> {
                const C: &str = "sosfiltfilt";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let sos = sos_arg(C, &sos)?;
                let m = options(C, &o, &["padtype", "padlen"])?;
                let pad = pad_options(C, &m)?;
                s.ws.borrow_mut()
                    .apply_sos(C, a, d, &sos, Some(pad))
                    .map_err(frame_err)
            },
        );
    },
};

pub(super) const BUTTER: Command = Command {
    name: "butter",
    signature: "butter(S, D, order, fc_hz, \"low\"|\"high\"|\"band\"|\"stop\")",
    group: Group::Signal,
    summary: "causal Butterworth filter at S's own sample rate (as SciPy's butter(..., output=\"sos\") + sosfilt)",
    rules: "For \"band\" and \"stop\" give the edges as an array: `butter(1, 2, 4, [0.5, 5.0], \
            \"band\")` (a band design has 2·order poles, as SciPy's). Order 1 to 100; corners \
            strictly between 0 and half the sample rate, which is 1 / xstep(S). SciPy's design \
            (`iirfilter`) and sections, in direct form II transposed, starting from rest. Works \
            on whole frames, whatever the point range; D gets S's x axis.",
    register: butter_like!("butter", false),
};

pub(super) const FILTFILT: Command = Command {
    name: "filtfilt",
    signature: "filtfilt(S, D, order, fc_hz, btype) | filtfilt(S, D, b, a[, #{padtype, padlen, method}])",
    group: Group::Signal,
    summary: "zero-phase filter, forward then backward: a Butterworth (as SciPy's sosfiltfilt), or b/a (as scipy.signal.filtfilt)",
    rules: "With an order and corners, arguments as `butter` (btype \"low\", \"high\", \"band\" \
            or \"stop\"), SciPy's sosfiltfilt defaults: odd \
            extension of 3·(2·sections + 1) points at each end (less one per first-order \
            section), each pass started in steady state on its first value; the gain is the \
            square of butter's and the phase is zero. With arrays b and a, as \
            scipy.signal.filtfilt: `padtype` \"odd\" (default), \"even\", \"constant\" or \
            \"none\", `padlen` (default 3·max(len(a), len(b))), each pass started in steady \
            state (lfilter_zi); `method: \"gust\"` uses Gustafsson's initial states (the whole \
            impulse response, SciPy's irlen=None; it solves a least-squares problem of \
            frlen(S) × 2·order, estimated against --max-memory first). S must hold more points \
            than the padding. Whole frames.",
    register: |engine, shared| {
        butter_like!("filtfilt", true)(engine, shared);
        let s = shared.clone();
        engine.register_fn(
            "filtfilt",
            move |a: Dynamic, d: Dynamic, b: Dynamic, den: Dynamic| -> RhaiResult<()> {
                filtfilt_ba(&s, &a, &d, &b, &den, None)
            },
        );
    },
};

pub(super) const LFILTER: Command = Command {
    name: "lfilter",
    signature: "lfilter(S, D, b, a[, #{zi}])",
    group: Group::Signal,
    summary: "D = the filter b(z)/a(z) applied to S (as SciPy's lfilter), from rest or from the states zi",
    rules: "a[0] y[n] = Σ b[k] x[n−k] − Σ_{k≥1} a[k] y[n−k]; a[0] may not be 0. `lfilter(1, 2, \
            [0.5, 0.5], [1.0])` is a two-point mean. `zi`: the max(len(a), len(b)) − 1 states \
            of the direct form II transposed (of the coefficients divided by a[0]), as SciPy's \
            `zi`; the steady state of a unit step is SciPy's lfilter_zi. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "lfilter",
            move |a: Dynamic, d: Dynamic, b: Dynamic, den: Dynamic| -> RhaiResult<()> {
                const C: &str = "lfilter";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let b = numbers(C, "b", &b)?;
                let den = numbers(C, "a", &den)?;
                s.ws.borrow_mut().lfilter(a, d, &b, &den).map_err(frame_err)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "lfilter",
            move |a: Dynamic, d: Dynamic, b: Dynamic, den: Dynamic, o: Dynamic| -> RhaiResult<()> {
                const C: &str = "lfilter";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let b = numbers(C, "b", &b)?;
                let den = numbers(C, "a", &den)?;
                let m = options(C, &o, &["zi"])?;
                let zi = match m.get("zi") {
                    Some(v) => Some(numbers(C, "zi", v)?),
                    None => None,
                };
                s.ws.borrow_mut()
                    .lfilter_zi(C, a, d, &b, &den, zi.as_deref())
                    .map(|_| ())
                    .map_err(frame_err)
            },
        );
    },
};

pub(super) const CHEBY1: Command = Command {
    name: "cheby1",
    signature: "cheby1(S, D, order, rp_db, fc_hz, btype)",
    group: Group::Signal,
    summary: "Chebyshev type I filter (pass-band ripple rp dB) at S's own rate, forward (as SciPy's cheby1 + sosfilt)",
    rules: DESIGN_APPLY,
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "cheby1",
            move |a: Dynamic,
                  d: Dynamic,
                  o: Dynamic,
                  rp: Dynamic,
                  fc: Dynamic,
                  bt: Dynamic|
                  -> RhaiResult<()> {
                let rp = args::number("cheby1", "rp (dB)", &rp)?;
                design_apply(&s, "cheby1", &a, &d, &o, &fc, &bt, FilterKind::Cheby1(rp))
            },
        );
    },
};

pub(super) const CHEBY2: Command = Command {
    name: "cheby2",
    signature: "cheby2(S, D, order, rs_db, fc_hz, btype)",
    group: Group::Signal,
    summary: "Chebyshev type II filter (stop-band attenuation rs dB) at S's own rate, forward (as SciPy's cheby2 + sosfilt)",
    rules: DESIGN_APPLY,
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "cheby2",
            move |a: Dynamic,
                  d: Dynamic,
                  o: Dynamic,
                  rs: Dynamic,
                  fc: Dynamic,
                  bt: Dynamic|
                  -> RhaiResult<()> {
                let rs = args::number("cheby2", "rs (dB)", &rs)?;
                design_apply(&s, "cheby2", &a, &d, &o, &fc, &bt, FilterKind::Cheby2(rs))
            },
        );
    },
};

pub(super) const ELLIP: Command = Command {
    name: "ellip",
    signature: "ellip(S, D, order, rp_db, rs_db, fc_hz, btype)",
    group: Group::Signal,
    summary: "elliptic (Cauer) filter at S's own rate, forward (as SciPy's ellip + sosfilt)",
    rules: DESIGN_APPLY,
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "ellip",
            move |a: Dynamic,
                  d: Dynamic,
                  o: Dynamic,
                  rp: Dynamic,
                  rs: Dynamic,
                  fc: Dynamic,
                  bt: Dynamic|
                  -> RhaiResult<()> {
                let rp = args::number("ellip", "rp (dB)", &rp)?;
                let rs = args::number("ellip", "rs (dB)", &rs)?;
                design_apply(&s, "ellip", &a, &d, &o, &fc, &bt, FilterKind::Ellip(rp, rs))
            },
        );
    },
};

pub(super) const BESSEL: Command = Command {
    name: "bessel",
    signature: "bessel(S, D, order, fc_hz, btype)",
    group: Group::Signal,
    summary:
        "Bessel filter (norm \"phase\") at S's own rate, forward (as SciPy's bessel + sosfilt)",
    rules: "As `cheby1`'s rules, with SciPy's default norm \"phase\" (the phase response is half \
            its high-frequency asymptote at the corner, the asymptotes a Butterworth's). Orders 1 \
            to 100. Designed as SciPy's bessel with fs = 1 / xstep(S), applied forward from rest \
            (sosfilt). Whole frames; D gets S's x axis.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "bessel",
            move |a: Dynamic, d: Dynamic, o: Dynamic, fc: Dynamic, bt: Dynamic| -> RhaiResult<()> {
                design_apply(&s, "bessel", &a, &d, &o, &fc, &bt, FilterKind::Bessel)
            },
        );
    },
};

fn notch_peak(
    s: &super::Shared,
    command: &'static str,
    a: &Dynamic,
    d: &Dynamic,
    f0: &Dynamic,
    q: &Dynamic,
) -> RhaiResult<()> {
    let a = args::frame(command, "the source frame", a)?;
    let d = args::frame(command, "the destination frame", d)?;
    let f0 = args::number(command, "the centre frequency (Hz)", f0)?;
    let q = args::number(command, "the quality factor Q", q)?;
    let mut ws = s.ws.borrow_mut();
    let fs = ws.sample_rate(command, a).map_err(frame_err)?;
    let (b, den) = iir_design::notch_peak(f0, q, fs, command == "iirpeak")
        .or_else(|e| fail(format!("{command}: {e}")))?;
    ws.lfilter_zi(command, a, d, &b, &den, None)
        .map(|_| ())
        .map_err(frame_err)
}

pub(super) const IIRNOTCH: Command = Command {
    name: "iirnotch",
    signature: "iirnotch(S, D, f0_hz, Q)",
    group: Group::Signal,
    summary: "second-order notch at f0 (−3 dB width f0/Q) at S's own rate, forward (as SciPy's iirnotch + lfilter)",
    rules: "SciPy's design with fs = 1 / xstep(S): f0 strictly between 0 and half the rate, Q \
            positive; applied forward from rest (lfilter). Whole frames; D gets S's x axis.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "iirnotch",
            move |a: Dynamic, d: Dynamic, f0: Dynamic, q: Dynamic| -> RhaiResult<()> {
                notch_peak(&s, "iirnotch", &a, &d, &f0, &q)
            },
        );
    },
};

pub(super) const IIRPEAK: Command = Command {
    name: "iirpeak",
    signature: "iirpeak(S, D, f0_hz, Q)",
    group: Group::Signal,
    summary: "second-order peak (resonator) at f0 at S's own rate, forward (as SciPy's iirpeak + lfilter)",
    rules: "As `iirnotch`: unit gain at f0, zero at DC and Nyquist.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "iirpeak",
            move |a: Dynamic, d: Dynamic, f0: Dynamic, q: Dynamic| -> RhaiResult<()> {
                notch_peak(&s, "iirpeak", &a, &d, &f0, &q)
            },
        );
    },
};

fn firwin_call(n: &Dynamic, cut: &Dynamic, fs: &Dynamic, o: Option<&Dynamic>) -> RhaiResult<Array> {
    const C: &str = "firwin";
    let n = args::integer(C, "numtaps", n)?;
    let cut = corners(C, cut)?;
    let fs = args::number(C, "the sample rate (Hz)", fs)?;
    let mut window = Window::Hamming;
    let mut pass_zero = true;
    if let Some(o) = o {
        let m = options(C, o, &["window", "pass_zero"])?;
        if let Some(v) = m.get("window") {
            window = window_arg(C, v)?;
        }
        if let Some(v) = m.get("pass_zero") {
            pass_zero = if v.is_string() {
                match args::text(C, "pass_zero", v)?.as_str() {
                    "lowpass" | "bandstop" => true,
                    "highpass" | "bandpass" => false,
                    other => {
                        return fail(format!(
                            "{C}: pass_zero must be true, false, \"lowpass\", \"highpass\", \
                             \"bandpass\" or \"bandstop\", found \"{}\"",
                            other.escape_debug()
                        ))
                    }
                }
            } else {
                boolean(C, "pass_zero", v)?
            };
        }
    }
    let n = usize::try_from(n).unwrap_or(0);
    let h = crate::dsp::fir::firwin(n, &cut, fs, window, pass_zero)
        .or_else(|e| fail(format!("{C}: {e}")))?;
    Ok(h.into_iter().map(Dynamic::from_float).collect())
}

pub(super) const FIRWIN: Command = Command {
    name: "firwin",
    signature: "firwin(numtaps, cutoff_hz, fs_hz[, #{window, pass_zero}]) -> taps",
    group: Group::Signal,
    summary: "FIR taps by the window method (as scipy.signal.firwin)",
    rules: "`cutoff_hz` a number or an increasing array, each strictly between 0 and fs/2; \
            `pass_zero` true (default: the band from DC passes) or false, or SciPy's \
            \"lowpass\", \"highpass\", \"bandpass\", \"bandstop\"; a design passing the Nyquist \
            frequency needs an odd numtaps. `window` by scipy.signal.get_window name: \
            \"hamming\" (default), \"hann\", \"blackman\", \"boxcar\", or [\"kaiser\", β]. Scaled \
            to unit gain at the centre of the first pass band. Apply with `lfilter(S, D, taps, \
            [1.0])`; see it with `freqz`.",
    register: |engine, _shared| {
        engine.register_fn(
            "firwin",
            |n: Dynamic, c: Dynamic, fs: Dynamic| -> RhaiResult<Array> {
                firwin_call(&n, &c, &fs, None)
            },
        );
        engine.register_fn(
            "firwin",
            |n: Dynamic, c: Dynamic, fs: Dynamic, o: Dynamic| -> RhaiResult<Array> {
                firwin_call(&n, &c, &fs, Some(&o))
            },
        );
    },
};

fn freqz_call(
    s: &super::Shared,
    f: &Dynamic,
    g: &Dynamic,
    p: &Dynamic,
    o: Option<&Dynamic>,
) -> RhaiResult<()> {
    const C: &str = "freqz";
    let design = design_arg(C, f)?;
    let g = args::frame(C, "the gain frame", g)?;
    let p = args::frame(C, "the phase frame", p)?;
    let mut worn = 512;
    let mut fs = None;
    if let Some(o) = o {
        let m = options(C, o, &["worN", "fs"])?;
        if let Some(v) = m.get("worN") {
            worn = args::integer(C, "worN", v)?;
        }
        if let Some(v) = m.get("fs") {
            fs = Some(args::number(C, "fs (Hz)", v)?);
        }
    }
    s.ws.borrow_mut()
        .freqz(&design, g, p, worn, fs)
        .map_err(frame_err)
}

pub(super) const FREQZ: Command = Command {
    name: "freqz",
    signature: "freqz(filter, Dgain, Dphase[, #{worN, fs}])",
    group: Group::Signal,
    summary: "a design's frequency response (as scipy.signal.freqz / sosfreqz): gain into Dgain, phase (deg, unwrapped) into Dphase",
    rules: "`filter` is a design map from `iirfilter` (#{sos} or #{b, a}), an array of \
            sections, or FIR taps (from `firwin`). SciPy's grid: worN (default 512) frequencies \
            w_k = π·k/worN, k = 0 … worN − 1 (Nyquist excluded, whole=false). Dgain holds |H| \
            (linear, not dB), Dphase the phase in degrees, unwrapped from DC upward \
            (numpy.unwrap). Both frames' x axis: with `fs` the frequency in Hz, point 1 at 0 and \
            a step of fs/(2·worN), unit \"Hz\"; without, in rad/sample (step π/worN, unit \
            \"rad/sample\").",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "freqz",
            move |f: Dynamic, g: Dynamic, p: Dynamic| -> RhaiResult<()> {
                freqz_call(&s, &f, &g, &p, None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "freqz",
            move |f: Dynamic, g: Dynamic, p: Dynamic, o: Dynamic| -> RhaiResult<()> {
                freqz_call(&s, &f, &g, &p, Some(&o))
            },
        );
    },
};
