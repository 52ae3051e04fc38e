//! Signal-processing benchmarks (issue 13) on 1 M points at 100 Hz, through
//! the frame engine (what a script's command costs, less Rhai's dispatch),
//! beside SciPy's figure for the same call measured in the same run when
//! `python3` with SciPy is installed (`pip install scipy numpy`; the bench
//! only, never the tests).
//!
//!     cargo bench --bench sigproc
//!
//! `SIGPROC_ONLY=key,key,…` times only those cases (the keys of the SciPy
//! script below, e.g. `freqz,xcorr_full`), magic's and SciPy's back to
//! back in the same run, to re-measure a few on a busy machine.

mod common;

use common::time;
use magic::dsp::allan::{DataType, Estimator, Taus};
use magic::dsp::curvefit::{curvefit_within, CurveFitOptions};
use magic::dsp::decimate::DecimateType;
use magic::dsp::filter::Band;
use magic::dsp::filtfilt::PadType;
use magic::dsp::iir_design::{self, BandType, FilterKind};
use magic::dsp::interp1d::{Bc, Kind, Outside};
use magic::dsp::lags::{Mode, Normalize};
use magic::dsp::periodogram::{Average, Detrend, SpectralOptions, Window};
use magic::dsp::window::WindowSpec;
use magic::frames::Edges;
use magic::frames::{DeviationRequest, Workspace, XAxis};
use std::hint::black_box;
use std::process::Command;

const N: usize = 1_000_000;
const FS: f64 = 100.0;

const SCIPY: &str = r#"
import os, time, numpy as np, scipy, scipy.signal as sg
ONLY = os.environ.get("SIGPROC_ONLY")
ONLY = None if not ONLY else set(ONLY.split(","))
def want(k): return ONLY is None or k in ONLY
def med(f, runs):
    f(); ts = []
    for _ in range(runs):
        t = time.perf_counter(); f(); ts.append((time.perf_counter() - t) * 1e3)
    return sorted(ts)[len(ts) // 2]
n, fs = 1_000_000, 100.0
x = np.random.default_rng(1).standard_normal(n) + np.sin(2 * np.pi * 1.3 * np.arange(n) / fs)
sos = sg.butter(6, 5.0, 'low', fs=fs, output='sos')
def allan(y, tau0):
    th = np.concatenate(([0.0], np.cumsum((y - y.mean()) * tau0)))
    m, out = 1, []
    while m <= len(y) // 10:
        d = th[2*m:] - 2 * th[m:-m] + th[:-2*m]
        out.append(np.sqrt(np.mean(d * d) / (2 * (m * tau0) ** 2))); m *= 2
    return out
want("butter") and print("butter", med(lambda: sg.sosfilt(sos, x), 15))
want("filtfilt") and print("filtfilt", med(lambda: sg.sosfiltfilt(sos, x), 15))
want("welch") and print("welch", med(lambda: sg.welch(x, fs=fs, nperseg=4096), 15))
want("allan") and print("allan", med(lambda: allan(x, 1 / fs), 15))
want("resample") and print("resample", med(lambda: sg.resample_poly(x, 3, 100), 15))
# spectra (issue 23)
import scipy.interpolate as si
y = np.roll(x, 3) + 0.1 * np.random.default_rng(2).standard_normal(n)
t = np.arange(n) / fs
tq = (np.arange(n - 1) + 0.5) / fs
want("welch_opts") and print("welch_opts", med(lambda: sg.welch(x, fs=fs, window=('kaiser', 8.6), nperseg=4096, noverlap=3072, nfft=8192, detrend='linear', average='median'), 7))
want("csd") and print("csd", med(lambda: sg.csd(x, y, fs=fs, nperseg=4096), 7))
want("periodogram") and print("periodogram", med(lambda: sg.periodogram(x, fs=fs), 7))
want("xcorr_full") and print("xcorr_full", med(lambda: sg.correlate(y, x, mode='full'), 7))
want("xcorr_same") and print("xcorr_same", med(lambda: sg.correlate(y, x, mode='same'), 7))
want("xcorr_valid") and print("xcorr_valid", med(lambda: sg.correlate(y, x, mode='valid'), 7))
want("interp_linear") and print("interp_linear", med(lambda: np.interp(tq, t, x), 7))
want("interp_nearest") and print("interp_nearest", med(lambda: si.interp1d(t, x, kind='nearest')(tq), 7))
want("interp_quadratic") and print("interp_quadratic", med(lambda: si.interp1d(t, x, kind='quadratic')(tq), 7))
want("interp_cubic") and print("interp_cubic", med(lambda: si.CubicSpline(t, x)(tq), 7))
want("interp_natural") and print("interp_natural", med(lambda: si.CubicSpline(t, x, bc_type='natural')(tq), 7))
try:
    import allantools as at
    y = x * 1e-3  # fractional frequency
    for name in ["adev", "oadev", "mdev", "tdev", "hdev", "ohdev", "totdev"]:
        f = getattr(at, name)
        want(name) and print(name, med(lambda: f(y, rate=fs, data_type="freq", taus="octave"), 3))
    mt = [2.0 ** k / fs for k in range(11)]
    want("mtie") and print("mtie", med(lambda: at.mtie(y, rate=fs, data_type="freq", taus=mt), 3))
    print("allantools", at.__version__ if hasattr(at, "__version__") else "?")
except ImportError:
    pass
import scipy.optimize as so
t = np.arange(n) * 10.0 / n
yc = 2.0 * np.exp(-0.3 * t) + 0.5 + 0.01 * np.random.default_rng(2).standard_normal(n)
want("curvefit") and print("curvefit", med(lambda: so.curve_fit(lambda t, a, b, c: a * np.exp(-b * t) + c, t, yc, p0=[1.0, 1.0, 0.0]), 5))
# issue 23: the filter commands
sos_e = sg.ellip(8, 0.5, 60, [2.0, 10.0], btype='band', fs=fs, output='sos')
want("sosfilt") and print("sosfilt", med(lambda: sg.sosfilt(sos_e, x), 15))
sos_c = sg.cheby1(8, 0.5, 5.0, fs=fs, output='sos')
want("cheby1") and print("cheby1", med(lambda: sg.sosfilt(sg.cheby1(8, 0.5, 5.0, fs=fs, output='sos'), x), 15))
sos_2 = sg.cheby2(8, 60, [10.0, 25.0], btype='stop', fs=fs, output='sos')
want("sosfiltfilt") and print("sosfiltfilt", med(lambda: sg.sosfiltfilt(sos_2, x, padtype='even'), 15))
b4, a4 = sg.butter(4, 5.0, fs=fs)
want("filtfilt_ba") and print("filtfilt_ba", med(lambda: sg.filtfilt(b4, a4, x), 15))
want("filtfilt_gust") and print("filtfilt_gust", med(lambda: sg.filtfilt(b4, a4, x, method='gust'), 3))
zi = sg.lfilter_zi(b4, a4) * x[0]
want("lfilter_zi") and print("lfilter_zi", med(lambda: sg.lfilter(b4, a4, x, zi=zi), 15))
want("iirnotch") and print("iirnotch", med(lambda: sg.lfilter(*sg.iirnotch(10.0, 30.0, fs=fs), x), 15))
want("decimate") and print("decimate", med(lambda: sg.decimate(x, 4), 15))
want("resample_fft") and print("resample_fft", med(lambda: sg.resample(x, 333333), 15))
taps = sg.firwin(101, 5.0, fs=fs)
want("freqz") and print("freqz", med(lambda: sg.freqz(taps, worN=8192), 15))
print("version", scipy.__version__)
"#;

/// The cases `SIGPROC_ONLY` names (all when it is unset or empty).
fn wanted(key: &str) -> bool {
    match std::env::var("SIGPROC_ONLY") {
        Ok(v) if !v.is_empty() => v.split(',').any(|k| k == key),
        _ => true,
    }
}

/// [`time`] for a wanted case, NaN (not printed) for another.
fn timed(key: &str, runs: usize, f: impl FnMut()) -> f64 {
    if wanted(key) {
        time(runs, f)
    } else {
        f64::NAN
    }
}

fn scipy() -> Option<Vec<(String, String)>> {
    let out = Command::new("python3").arg("-c").arg(SCIPY).output().ok()?;
    if !out.status.success() {
        return None;
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_once(' '))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    )
}

fn main() {
    // 1 M points of noise plus a sine, at 100 Hz (ChaCha8 normal deviates).
    let mut ws = Workspace::new();
    ws.noise(1, N as i64, 1.0, 1).unwrap();
    let values: Vec<f64> = ws
        .whole("bench", 1)
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, v)| v + (2.0 * std::f64::consts::PI * 1.3 * i as f64 / FS).sin())
        .collect();
    ws.put("bench", 1, values, XAxis::uniform(0.0, 1.0 / FS, "s"))
        .unwrap();

    // spectra (issue 23): B = A three samples later plus noise (frame 7),
    // targets half a step into each interval (frame 8).
    ws.noise(7, N as i64, 0.1, 2).unwrap();
    let shifted: Vec<f64> = {
        let a = ws.whole("bench", 1).unwrap();
        let noise = ws.whole("bench", 7).unwrap();
        (0..N).map(|i| a[(i + N - 3) % N] + noise[i]).collect()
    };
    ws.put("bench", 7, shifted, XAxis::uniform(0.0, 1.0 / FS, "s"))
        .unwrap();
    ws.put(
        "bench",
        8,
        vec![0.0; N - 1],
        XAxis::uniform(0.5 / FS, 1.0 / FS, "s"),
    )
    .unwrap();
    let welch_opts = SpectralOptions {
        window: Window::Spec(WindowSpec {
            name: "kaiser".into(),
            param: Some(8.6),
        }),
        nperseg: Some(4096),
        noverlap: Some(3072),
        nfft: Some(8192),
        detrend: Detrend::Linear,
        average: Average::Median,
        ..SpectralOptions::default()
    };
    let csd_opts = SpectralOptions {
        nperseg: Some(4096),
        ..SpectralOptions::default()
    };
    let boxcar = SpectralOptions {
        window: Window::Spec(WindowSpec::named("boxcar")),
        ..SpectralOptions::default()
    };
    let spectra_runs = 7;
    let mut spectra_rows: Vec<(&str, &str, f64)> = vec![
        (
            "welch_opts",
            "welch(1, 3, #{window: [\"kaiser\", 8.6], nperseg: 4096, noverlap: 3072, nfft: 8192, detrend: \"linear\", average: \"median\"})",
            timed("welch_opts", spectra_runs, || {
                black_box(ws.welch_with("welch", 1, 3, &welch_opts).unwrap());
            }),
        ),
        (
            "csd",
            "csd(1, 7, 3, 4, #{nperseg: 4096})",
            timed("csd", spectra_runs, || {
                black_box(ws.csd(1, 7, 3, 4, &csd_opts).unwrap());
            }),
        ),
        (
            "periodogram",
            "periodogram(1, 3)",
            timed("periodogram", spectra_runs, || {
                black_box(ws.welch_with("periodogram", 1, 3, &boxcar).unwrap());
            }),
        ),
    ];
    for (key, call, mode) in [
        ("xcorr_full", "xcorr(1, 7, 3)", Mode::Full),
        (
            "xcorr_same",
            "xcorr(1, 7, 3, #{mode: \"same\"})",
            Mode::Same,
        ),
        (
            "xcorr_valid",
            "xcorr(1, 7, 3, #{mode: \"valid\"})",
            Mode::Valid,
        ),
    ] {
        let ms = timed(key, spectra_runs, || {
            ws.xcorr_with(1, 7, 3, mode, Normalize::None, None).unwrap();
        });
        spectra_rows.push((key, call, ms));
    }
    for (key, call, kind) in [
        ("interp_linear", "interp(1, 8, 3)", Kind::Linear),
        (
            "interp_nearest",
            "interp(1, 8, 3, \"nearest\")",
            Kind::Nearest,
        ),
        (
            "interp_quadratic",
            "interp(1, 8, 3, \"quadratic\")",
            Kind::Quadratic,
        ),
        (
            "interp_cubic",
            "interp(1, 8, 3, \"cubic\")",
            Kind::Cubic(Bc::NotAKnot),
        ),
        (
            "interp_natural",
            "interp(1, 8, 3, #{kind: \"cubic\", bc_type: \"natural\"})",
            Kind::Cubic(Bc::Natural),
        ),
    ] {
        let ms = timed(key, spectra_runs, || {
            ws.interp_with(1, 8, 3, kind, Outside::default()).unwrap();
        });
        spectra_rows.push((key, call, ms));
    }

    let runs = 15;
    // The Allan family on the same samples read as fractional frequency
    // (scaled by 1e-3, as the Python side), octave τ; MTIE to m = 1024.
    let freq: Vec<f64> = ws
        .whole("bench", 1)
        .unwrap()
        .iter()
        .map(|v| v * 1e-3)
        .collect();
    ws.put("bench", 7, freq, XAxis::uniform(0.0, 1.0 / FS, "s"))
        .unwrap();
    let mut family = Vec::new();
    for est in Estimator::ALL {
        let taus = if est == Estimator::Mtie {
            Taus::List((0..11).map(|k| (1u32 << k) as f64 / FS).collect())
        } else {
            Taus::Octave
        };
        let req = DeviationRequest {
            src: 7,
            ddev: 8,
            dtau: 9,
            derr: Some(10),
            data_type: DataType::Freq,
            rate: None,
            taus,
        };
        let ms = timed(est.name(), 5, || {
            black_box(ws.deviation(est, &req).unwrap());
        });
        family.push((est.name(), ms));
    }
    // curvefit's solver on 1 M points with the model as a Rust closure
    // (a script's Rhai closure adds its per-call cost, measured below).
    let tc: Vec<f64> = (0..N).map(|i| i as f64 * 10.0 / N as f64).collect();
    let yc: Vec<f64> = tc
        .iter()
        .zip(ws.whole("bench", 1).unwrap())
        .map(|(t, v)| 2.0 * (-0.3 * t).exp() + 0.5 + 0.01 * v)
        .collect();
    let mut nfev = 0;
    let curvefit_ms = timed("curvefit", 5, || {
        let mut model = |t: f64, p: &[f64]| Ok(p[0] * (-p[1] * t).exp() + p[2]);
        let fit = curvefit_within(
            &mut model,
            &tc,
            &yc,
            &[1.0, 1.0, 0.0],
            &CurveFitOptions::default(),
            &Default::default(),
        )
        .unwrap();
        nfev = fit.nfev;
        black_box(fit);
    });
    let rows: Vec<(&str, &str, f64, f64)> = vec![
        (
            "butter",
            "butter(1, 2, 6, 5.0, \"low\")",
            15.0,
            timed("butter", runs, || {
                ws.butter("butter", 1, 2, 6, Band::Low(5.0), false).unwrap();
            }),
        ),
        (
            "filtfilt",
            "filtfilt(1, 2, 6, 5.0, \"low\")",
            30.0,
            timed("filtfilt", runs, || {
                ws.butter("filtfilt", 1, 2, 6, Band::Low(5.0), true)
                    .unwrap();
            }),
        ),
        (
            "welch",
            "welch(1, 3, 4096)",
            20.0,
            timed("welch", runs, || {
                black_box(ws.welch(1, 3, 4096).unwrap());
            }),
        ),
        (
            "allan",
            "allan(1, 4, 5)",
            50.0,
            timed("allan", runs, || {
                black_box(ws.allan(1, 4, 5).unwrap());
            }),
        ),
        (
            "resample",
            "resample(1, 6, 3.0)",
            20.0,
            timed("resample", runs, || {
                ws.resample(1, 6, 3.0).unwrap();
            }),
        ),
        // issue 23: 0 in the goal column means "no slower than SciPy".
        (
            "sosfilt",
            "sosfilt(1, 2, iirfilter(8, [2.0, 10.0], \"band\", 100.0, #{ftype: \"ellip\", rp: 0.5, rs: 60.0}))",
            0.0,
            {
                let sos = ws
                    .design_at("sosfilt", 1, 8, &[2.0, 10.0], BandType::Pass, FilterKind::Ellip(0.5, 60.0))
                    .unwrap();
                timed("sosfilt", runs, || {
                    ws.apply_sos("sosfilt", 1, 2, &sos, None).unwrap();
                })
            },
        ),
        (
            "cheby1",
            "cheby1(1, 2, 8, 0.5, 5.0, \"low\")",
            0.0,
            timed("cheby1", runs, || {
                let sos = ws
                    .design_at("cheby1", 1, 8, &[5.0], BandType::Low, FilterKind::Cheby1(0.5))
                    .unwrap();
                ws.apply_sos("cheby1", 1, 2, &sos, None).unwrap();
            }),
        ),
        (
            "sosfiltfilt",
            "sosfiltfilt(1, 2, iirfilter(8, [10.0, 25.0], \"stop\", 100.0, #{ftype: \"cheby2\", rs: 60.0}), #{padtype: \"even\"})",
            0.0,
            {
                let sos = ws
                    .design_at("sosfiltfilt", 1, 8, &[10.0, 25.0], BandType::Stop, FilterKind::Cheby2(60.0))
                    .unwrap();
                timed("sosfiltfilt", runs, || {
                    ws.apply_sos("sosfiltfilt", 1, 2, &sos, Some((PadType::Even, None)))
                        .unwrap();
                })
            },
        ),
        (
            "filtfilt_ba",
            "filtfilt(1, 2, b, a) (butter(4, 5 Hz) as b/a)",
            0.0,
            {
                let zpk = iir_design::iirfilter(4, &[5.0], BandType::Low, FilterKind::Butter, FS).unwrap();
                let (b, a) = iir_design::zpk2tf(&zpk);
                timed("filtfilt_ba", runs, || {
                    ws.filtfilt_ba(1, 2, &b, &a, Edges::Pad(PadType::Odd, None)).unwrap();
                })
            },
        ),
        (
            "filtfilt_gust",
            "filtfilt(1, 2, b, a, #{method: \"gust\"})",
            0.0,
            {
                let zpk = iir_design::iirfilter(4, &[5.0], BandType::Low, FilterKind::Butter, FS).unwrap();
                let (b, a) = iir_design::zpk2tf(&zpk);
                timed("filtfilt_gust", 3, || {
                    ws.filtfilt_ba(1, 2, &b, &a, Edges::Gust).unwrap();
                })
            },
        ),
        (
            "lfilter_zi",
            "lfilter(1, 2, b, a, #{zi})",
            0.0,
            {
                let zpk = iir_design::iirfilter(4, &[5.0], BandType::Low, FilterKind::Butter, FS).unwrap();
                let (b, a) = iir_design::zpk2tf(&zpk);
                let zi = magic::dsp::filtfilt::lfilter_zi(&b, &a).unwrap();
                timed("lfilter_zi", runs, || {
                    ws.lfilter_zi("lfilter", 1, 2, &b, &a, Some(&zi)).unwrap();
                })
            },
        ),
        (
            "iirnotch",
            "iirnotch(1, 2, 10.0, 30.0)",
            0.0,
            timed("iirnotch", runs, || {
                let (b, a) = iir_design::notch_peak(10.0, 30.0, FS, false).unwrap();
                ws.lfilter_zi("iirnotch", 1, 2, &b, &a, None).unwrap();
            }),
        ),
        (
            "decimate",
            "decimate(1, 2, 4)",
            0.0,
            timed("decimate", runs, || {
                ws.decimate_opts(1, 2, 4, None, DecimateType::Iir, true).unwrap();
            }),
        ),
        (
            "resample_fft",
            "resample_fft(1, 2, 333333)",
            0.0,
            timed("resample_fft", runs, || {
                ws.resample_fft(1, 2, 333_333).unwrap();
            }),
        ),
        (
            "freqz",
            "freqz(firwin(101, 5.0, 100.0), 7, 8, #{worN: 8192})",
            0.0,
            {
                let taps = magic::dsp::fir::firwin(101, &[5.0], FS, magic::dsp::fir::Window::Hamming, true).unwrap();
                let d = magic::dsp::freqz::Design::Ba(taps, vec![1.0]);
                timed("freqz", runs, || {
                    ws.freqz(&d, 7, 8, 8192, None).unwrap();
                })
            },
        ),
    ];
    let py = scipy();
    println!("1 M points at 100 Hz, median of {runs} runs (ms)\n");
    println!(
        "| command | magic (ms) | goal (ms) | SciPy (ms) | SciPy call |\n|---|---:|---:|---:|---|"
    );
    let calls = [
        ("butter", "sosfilt(butter(6, 5, fs=100, output='sos'), x)"),
        ("filtfilt", "sosfiltfilt(sos, x)"),
        ("welch", "welch(x, fs=100, nperseg=4096)"),
        ("allan", "NumPy, same algorithm (cumsum, octave m)"),
        ("resample", "resample_poly(x, 3, 100)"),
        (
            "sosfilt",
            "sosfilt(ellip(8, 0.5, 60, [2, 10], 'band', fs=100, output='sos'), x)",
        ),
        (
            "cheby1",
            "sosfilt(cheby1(8, 0.5, 5, fs=100, output='sos'), x)",
        ),
        (
            "sosfiltfilt",
            "sosfiltfilt(cheby2(8, 60, [10, 25], 'stop', fs=100, output='sos'), x, padtype='even')",
        ),
        ("filtfilt_ba", "filtfilt(*butter(4, 5, fs=100), x)"),
        (
            "filtfilt_gust",
            "filtfilt(*butter(4, 5, fs=100), x, method='gust') (median of 3)",
        ),
        ("lfilter_zi", "lfilter(b, a, x, zi=lfilter_zi(b, a) * x[0])"),
        ("iirnotch", "lfilter(*iirnotch(10, 30, fs=100), x)"),
        ("decimate", "decimate(x, 4)"),
        ("resample_fft", "resample(x, 333333)"),
        ("freqz", "freqz(firwin(101, 5, fs=100), worN=8192)"),
    ];
    for (key, call, goal, ms) in rows.iter().filter(|r| !r.3.is_nan()) {
        let theirs = py
            .as_ref()
            .and_then(|p| p.iter().find(|(k, _)| k == key))
            .map(|(_, v)| format!("{:.1}", v.parse::<f64>().unwrap_or(f64::NAN)))
            .unwrap_or_else(|| "n/a".into());
        let scipy_call = calls.iter().find(|(k, _)| k == key).unwrap().1;
        let goal = if *goal == 0.0 {
            "≤ SciPy".to_string()
        } else {
            format!("≤ {goal}")
        };
        println!("| `{call}` | {ms:.1} | {goal} | {theirs} | `{scipy_call}` |");
    }
    // spectra (issue 23): median of 7 runs each, SciPy's call beside.
    let spectra_calls = [
        ("welch_opts", "welch(x, fs=100, window=('kaiser', 8.6), nperseg=4096, noverlap=3072, nfft=8192, detrend='linear', average='median')"),
        ("csd", "csd(x, y, fs=100, nperseg=4096)"),
        ("periodogram", "periodogram(x, fs=100)"),
        ("xcorr_full", "correlate(y, x, mode='full')"),
        ("xcorr_same", "correlate(y, x, mode='same')"),
        ("xcorr_valid", "correlate(y, x, mode='valid')"),
        ("interp_linear", "numpy.interp(tq, t, x)"),
        ("interp_nearest", "interp1d(t, x, kind='nearest')(tq)"),
        ("interp_quadratic", "interp1d(t, x, kind='quadratic')(tq)"),
        ("interp_cubic", "CubicSpline(t, x)(tq)"),
        ("interp_natural", "CubicSpline(t, x, bc_type='natural')(tq)"),
    ];
    println!(
        "\nSpectra, correlation and interpolation options (issue 23), median of \
         {spectra_runs} runs\n\n| command | magic (ms) | SciPy (ms) | SciPy call |\n|---|---:|---:|---|"
    );
    for (key, call, ms) in spectra_rows.iter().filter(|r| !r.2.is_nan()) {
        let theirs = py
            .as_ref()
            .and_then(|p| p.iter().find(|(k, _)| k == key))
            .map(|(_, v)| format!("{:.1}", v.parse::<f64>().unwrap_or(f64::NAN)))
            .unwrap_or_else(|| "n/a".into());
        let scipy_call = spectra_calls.iter().find(|(k, _)| k == key).unwrap().1;
        println!("| `{call}` | {ms:.1} | {theirs} | `{scipy_call}` |");
    }
    println!(
        "\n| Allan family, 1 M frequency samples | magic (ms) | allantools (ms) |\n|---|---:|---:|"
    );
    for (name, ms) in family.iter().filter(|r| !r.1.is_nan()) {
        let theirs = py
            .as_ref()
            .and_then(|p| p.iter().find(|(k, _)| k == name))
            .map(|(_, v)| format!("{:.1}", v.parse::<f64>().unwrap_or(f64::NAN)))
            .unwrap_or_else(|| "n/a".into());
        println!("| `{name}(7, 8, 9, #{{data_type: \"freq\", err: 10}})` | {ms:.1} | {theirs} |");
    }
    let theirs = py
        .as_ref()
        .and_then(|p| p.iter().find(|(k, _)| k == "curvefit"))
        .map(|(_, v)| format!("{:.1}", v.parse::<f64>().unwrap_or(f64::NAN)))
        .unwrap_or_else(|| "n/a".into());
    if !curvefit_ms.is_nan() {
        println!(
            "\n| curvefit, 1 M points, a·exp(−b·t) + c | magic (ms) | SciPy curve_fit (ms) |\n|---|---:|---:|\n\
             | solver with a Rust model ({nfev} model-vector evaluations) | {curvefit_ms:.1} | {theirs} |"
        );
    }
    match py
        .as_ref()
        .and_then(|p| p.iter().find(|(k, _)| k == "version"))
    {
        Some((_, v)) => println!("\nSciPy {v}, same machine, same run."),
        None => println!("\nSciPy not available (pip install scipy numpy) — its column is n/a."),
    }
}
