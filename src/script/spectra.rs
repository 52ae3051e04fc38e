//! The spectra, correlation, smoothing and interpolation commands' entries
//! of the command table (issue 23), each keeping its positional form and
//! taking a trailing map of SciPy's (or MATLAB's, where named) keywords: a
//! thin binding over the `Workspace` methods of `src/frames/spectra.rs`.
//! Every key is checked: an unknown one is an error listing the known.
//! By job: the spectra here; correlation, smoothing and interpolation in
//! `correlation.rs`, `smoothing.rs`, `interpolation.rs` (re-exported here
//! for the table), the option maps they share in `option_keys.rs`.

use super::args::{self, fail, RhaiResult};
use super::command::{frame_err, Command, Group};
pub(super) use super::correlation::{FINDDELAY, XCORR};
pub(super) use super::interpolation::{INTERP, INTERP_XY};
use super::option_keys::{choice, count, flag, options_map, unknown};
pub(super) use super::smoothing::{DETREND, MOVMEAN, MOVMEDIAN};
use crate::dsp::periodogram::{Average, Detrend, Scaling, SpectralOptions, Window};
use crate::dsp::window::WindowSpec;
use crate::frames::WelchInfo;
use rhai::{Array, Dynamic, Map};

/// A window: a get_window name, `[name, parameter]`, or the values.
fn window(command: &str, value: &Dynamic) -> RhaiResult<Window> {
    if value.is_string() {
        return Ok(Window::Spec(WindowSpec::named(&args::text(
            command,
            "the window",
            value,
        )?)));
    }
    if value.is_array() {
        let a: Array = value.clone().into_array().expect("checked");
        if let Some(first) = a.first().filter(|f| f.is_string()) {
            let name = args::text(command, "the window's name", first)?;
            return match a.len() {
                1 => Ok(Window::Spec(WindowSpec::named(&name))),
                2 => Ok(Window::Spec(WindowSpec {
                    name,
                    param: Some(args::number(command, "the window's parameter", &a[1])?),
                })),
                n => fail(format!(
                    "{command}: a window with a parameter is [name, value], as [\"kaiser\", 8.6]; \
                     found {n} items"
                )),
            };
        }
        let values = a
            .iter()
            .enumerate()
            .map(|(i, v)| args::number(command, &format!("the window's value {i}"), v))
            .collect::<RhaiResult<Vec<f64>>>()?;
        return Ok(Window::Values(values));
    }
    fail(format!(
        "{command}: the window must be a name such as \"hann\", [name, parameter] such as \
         [\"kaiser\", 8.6], or an array of values; found {}",
        value.type_name()
    ))
}

const SPECTRAL_KEYS: &str =
    "nperseg, window, noverlap, nfft, detrend, scaling, average, return_onesided";

/// SciPy's keywords of `welch`/`csd`/`periodogram` onto `base`.
fn spectral(command: &str, map: &Map, mut o: SpectralOptions) -> RhaiResult<SpectralOptions> {
    for (key, value) in map {
        match key.as_str() {
            "nperseg" => o.nperseg = Some(count(command, "nperseg", value)?),
            "noverlap" => o.noverlap = Some(count(command, "noverlap", value)?),
            "nfft" => o.nfft = Some(count(command, "nfft", value)?),
            "window" => o.window = window(command, value)?,
            "detrend" => {
                o.detrend = if value.is_bool() {
                    if flag(command, "detrend", value)? {
                        return fail(format!(
                            "{command}: detrend must be \"constant\", \"linear\" or false, found \
                             true"
                        ));
                    }
                    Detrend::None
                } else {
                    match choice(command, "detrend", value, &["constant", "linear"])? {
                        "constant" => Detrend::Constant,
                        _ => Detrend::Linear,
                    }
                }
            }
            "scaling" => {
                o.scaling = match choice(command, "scaling", value, &["density", "spectrum"])? {
                    "density" => Scaling::Density,
                    _ => Scaling::Spectrum,
                }
            }
            "average" => {
                o.average = match choice(command, "average", value, &["mean", "median"])? {
                    "mean" => Average::Mean,
                    _ => Average::Median,
                }
            }
            "return_onesided" => o.onesided = flag(command, "return_onesided", value)?,
            other => return unknown(command, other, SPECTRAL_KEYS),
        }
    }
    Ok(o)
}

/// `nperseg` or a map (or both) at the end of a spectral command.
fn spectral_args(
    command: &str,
    n: Option<&Dynamic>,
    map: Option<&Dynamic>,
) -> RhaiResult<SpectralOptions> {
    let mut o = SpectralOptions::default();
    let mut map = map;
    if let Some(n) = n {
        if n.is_map() && map.is_none() {
            map = Some(n);
        } else {
            o.nperseg = Some(count(command, "nperseg", n)?);
        }
    }
    match map {
        Some(m) => spectral(
            command,
            &options_map(command, m, "#{nperseg: 256, window: \"hann\"}")?,
            o,
        ),
        None => Ok(o),
    }
}

fn welch_map(info: WelchInfo) -> Map {
    let mut m = Map::new();
    m.insert("resolution_hz".into(), info.resolution_hz.into());
    m.insert("segments".into(), (info.segments as i64).into());
    m.insert("peak_hz".into(), info.peak_hz.into());
    m.insert("total_power".into(), info.total_power.into());
    m
}

macro_rules! spectral_rules {
    () => {
        "Options, a map with `scipy.signal.welch`'s keywords and \
meanings: `nperseg` (default 256, or the signal's length when shorter), `window` (a \
`scipy.signal.get_window` name, periodic as get_window makes it: \"boxcar\" (\"rectangular\"), \
\"hann\", \"hamming\", \"blackman\", \"blackmanharris\", \"nuttall\", \"flattop\", \
\"bartlett\", \"triang\", \"bohman\", \"parzen\", \"cosine\", \"barthann\", \"exponential\", \
\"tukey\"; with a parameter as `[\"kaiser\", beta]`, `[\"tukey\", alpha]`, \
`[\"gaussian\", std]`, `[\"general_hamming\", alpha]`, `[\"exponential\", tau]`; or an array \
of the window's values, whose length is then nperseg), `noverlap` (default nperseg/2, less \
than nperseg), `nfft` (zero-padding; default nperseg, at least nperseg), `detrend` \
(\"constant\" default, \"linear\", or false), `scaling` (\"density\": units²/Hz, \
1/(fs·Σw²); \"spectrum\": units², 1/(Σw)²), `average` (\"mean\", or \"median\" divided by \
SciPy's median bias), `return_onesided` (true: nfft/2 + 1 bins, doubled but DC and an even \
nfft's Nyquist; false: nfft bins in SciPy's order, bin k at k·fs/nfft, the bins past fs/2 \
being the negative frequencies k·fs/nfft − fs). Only whole segments are used. D's x axis: \
Hz from 0, fs/nfft per point."
    };
}

pub(super) const WELCH: Command = Command {
    name: "welch",
    signature: "welch(S, D, nperseg[, #{…}]) -> #{resolution_hz, segments, peak_hz, total_power}",
    group: Group::Signal,
    summary: "averaged PSD (units²/Hz) of S into D, x in Hz from 0 (scipy.signal.welch); nperseg or a map #{nperseg, window, noverlap, nfft, detrend, scaling, average, return_onesided}, or both",
    rules: concat!(
        "`welch(S, D, 256)` is SciPy's defaults: periodic Hann window of nperseg points, 50 % \
            overlap, each segment's mean removed, density scaling, mean of the segments, one \
            side. `welch(S, D, 256, #{window: [\"kaiser\", 8.6]})` and `welch(S, D, \
            #{nperseg: 512, noverlap: 384, nfft: 1024, detrend: \"linear\", scaling: \
            \"spectrum\", average: \"median\"})` take SciPy's keywords. `total_power` is Σ D·df \
            (for density scaling, the windowed mean square: Parseval). Whole frames. ",
        spectral_rules!()
    ),
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "welch",
            move |a: Dynamic, d: Dynamic, n: Dynamic| -> RhaiResult<Map> {
                const C: &str = "welch";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let o = spectral_args(C, Some(&n), None)?;
                Ok(welch_map(s.ws.borrow_mut().welch_with(C, a, d, &o).map_err(frame_err)?))
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "welch",
            move |a: Dynamic, d: Dynamic, n: Dynamic, m: Dynamic| -> RhaiResult<Map> {
                const C: &str = "welch";
                let a = args::frame(C, "the source frame", &a)?;
                let d = args::frame(C, "the destination frame", &d)?;
                let o = spectral_args(C, Some(&n), Some(&m))?;
                Ok(welch_map(s.ws.borrow_mut().welch_with(C, a, d, &o).map_err(frame_err)?))
            },
        );
    },
};

pub(super) const PERIODOGRAM: Command = Command {
    name: "periodogram",
    signature: "periodogram(S, D[, #{…}]) -> #{resolution_hz, segments, peak_hz, total_power}",
    group: Group::Signal,
    summary: "the periodogram of S into D, x in Hz (scipy.signal.periodogram: boxcar window, one segment of the whole signal, density); options #{window, nfft, detrend, scaling, return_onesided}",
    rules: "One segment of every point (an nfft shorter than S uses S's first nfft points, as \
            SciPy; a longer one zero-pads), no overlap; window \"boxcar\" unless given, \
            detrend \"constant\", scaling \"density\", one side, as SciPy's defaults. The \
            options are welch's without nperseg, noverlap and average. Whole \
            frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn("periodogram", move |a: Dynamic, d: Dynamic| -> RhaiResult<Map> {
            periodogram_call(&s, &a, &d, None)
        });
        let s = shared.clone();
        engine.register_fn(
            "periodogram",
            move |a: Dynamic, d: Dynamic, m: Dynamic| -> RhaiResult<Map> {
                periodogram_call(&s, &a, &d, Some(&m))
            },
        );
    },
};

fn periodogram_call(
    s: &super::Shared,
    a: &Dynamic,
    d: &Dynamic,
    m: Option<&Dynamic>,
) -> RhaiResult<Map> {
    const C: &str = "periodogram";
    let a = args::frame(C, "the source frame", a)?;
    let d = args::frame(C, "the destination frame", d)?;
    let mut o = SpectralOptions {
        window: Window::Spec(WindowSpec::named("boxcar")),
        ..SpectralOptions::default()
    };
    if let Some(m) = m {
        let map = options_map(C, m, "#{window: \"hann\", nfft: 4096}")?;
        for key in map.keys() {
            if matches!(key.as_str(), "nperseg" | "noverlap" | "average") {
                return unknown(C, key, "window, nfft, detrend, scaling, return_onesided");
            }
        }
        o = spectral(C, &map, o)?;
    }
    Ok(welch_map(
        s.ws.borrow_mut()
            .welch_with(C, a, d, &o)
            .map_err(frame_err)?,
    ))
}

pub(super) const CSD: Command = Command {
    name: "csd",
    signature: "csd(A, B, Dre, Dim[, #{…}]) -> resolution_hz",
    group: Group::Signal,
    summary: "cross spectral density conj(A)·B, Welch averaged (scipy.signal.csd(A, B)): real part into Dre, imaginary into Dim, x in Hz; options as welch's",
    rules: concat!(
        "A and B must share a step and a length; D holds csd(A, B)[1] of SciPy. ",
        spectral_rules!(),
        " Whole frames."
    ),
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "csd",
            move |a: Dynamic, b: Dynamic, re: Dynamic, im: Dynamic| -> RhaiResult<f64> {
                csd_call(&s, [&a, &b, &re, &im], None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "csd",
            move |a: Dynamic, b: Dynamic, re: Dynamic, im: Dynamic, m: Dynamic| -> RhaiResult<f64> {
                csd_call(&s, [&a, &b, &re, &im], Some(&m))
            },
        );
    },
};

fn csd_call(s: &super::Shared, f: [&Dynamic; 4], m: Option<&Dynamic>) -> RhaiResult<f64> {
    const C: &str = "csd";
    let a = args::frame(C, "the first frame", f[0])?;
    let b = args::frame(C, "the second frame", f[1])?;
    let re = args::frame(C, "the real-part frame", f[2])?;
    let im = args::frame(C, "the imaginary-part frame", f[3])?;
    let o = spectral_args(C, None, m)?;
    s.ws.borrow_mut().csd(a, b, re, im, &o).map_err(frame_err)
}

pub(super) const TFESTIMATE: Command = Command {
    name: "tfestimate",
    signature: "tfestimate(In, Out, Dgain, Dphase, nperseg[, #{…}]) -> resolution_hz",
    group: Group::Signal,
    summary: "transfer function Out/In (H1 = Pxy/Pxx, Welch averaged): gain into Dgain, phase (deg, unwrapped) into Dphase",
    rules: "Welch settings as `welch`, with its options as a map in place of or \
            after nperseg; In and Out must share a step and a length. The phase is unwrapped \
            from DC upward; a lag gives a negative phase. With `coherence`, a Bode plot of a \
            sensor from one trial. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "tfestimate",
            move |i: Dynamic, o: Dynamic, g: Dynamic, p: Dynamic, n: Dynamic| -> RhaiResult<f64> {
                tf_call(&s, [&i, &o, &g, &p], &n, None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "tfestimate",
            move |i: Dynamic,
                  o: Dynamic,
                  g: Dynamic,
                  p: Dynamic,
                  n: Dynamic,
                  m: Dynamic|
                  -> RhaiResult<f64> { tf_call(&s, [&i, &o, &g, &p], &n, Some(&m)) },
        );
    },
};

fn tf_call(
    s: &super::Shared,
    f: [&Dynamic; 4],
    n: &Dynamic,
    m: Option<&Dynamic>,
) -> RhaiResult<f64> {
    const C: &str = "tfestimate";
    let i = args::frame(C, "the input frame", f[0])?;
    let o = args::frame(C, "the output frame", f[1])?;
    let g = args::frame(C, "the gain frame", f[2])?;
    let p = args::frame(C, "the phase frame", f[3])?;
    let opts = spectral_args(C, Some(n), m)?;
    s.ws.borrow_mut()
        .tfestimate_with(i, o, g, p, &opts)
        .map_err(frame_err)
}

pub(super) const COHERENCE: Command = Command {
    name: "coherence",
    signature: "coherence(In, Out, D, nperseg[, #{…}]) -> resolution_hz",
    group: Group::Signal,
    summary: "magnitude-squared coherence |Pxy|²/(Pxx·Pyy) into D, x in Hz (as SciPy's coherence)",
    rules: "Welch settings as `welch`, with its options as a map in place of or \
            after nperseg (scaling cancels; with average \"median\" each spectrum is the \
            median one, as SciPy's welch and csd give them). 1 where Out is a linear response \
            of In without noise. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "coherence",
            move |i: Dynamic, o: Dynamic, d: Dynamic, n: Dynamic| -> RhaiResult<f64> {
                coherence_call(&s, [&i, &o, &d], &n, None)
            },
        );
        let s = shared.clone();
        engine.register_fn(
            "coherence",
            move |i: Dynamic, o: Dynamic, d: Dynamic, n: Dynamic, m: Dynamic| -> RhaiResult<f64> {
                coherence_call(&s, [&i, &o, &d], &n, Some(&m))
            },
        );
    },
};

fn coherence_call(
    s: &super::Shared,
    f: [&Dynamic; 3],
    n: &Dynamic,
    m: Option<&Dynamic>,
) -> RhaiResult<f64> {
    const C: &str = "coherence";
    let i = args::frame(C, "the input frame", f[0])?;
    let o = args::frame(C, "the output frame", f[1])?;
    let d = args::frame(C, "the destination frame", f[2])?;
    let opts = spectral_args(C, Some(n), m)?;
    s.ws.borrow_mut()
        .coherence_with(i, o, d, &opts)
        .map_err(frame_err)
}
