//! Issue 23's spectra, correlation, smoothing and interpolation options
//! against SciPy/NumPy outputs recorded in
//! `tests/fixtures/sigproc/spectra_fixtures.txt` (each case with the exact
//! call that made it; `make_spectra.py` beside it made them), and against
//! MATLAB's documented examples for `xcorr`, `finddelay`, `movmean` and
//! `movmedian` (cited at each). Tolerances: SciPy's own tests compare
//! spectra with `assert_allclose` at rtol 1e-7 or tighter and windows at
//! 1e-13 or so; these take 1e-10 of the largest magnitude for spectra and
//! splines, 1e-13 for windows.

mod common;

use common::fixtures::{self, assert_close};

use magic::budget::Budget;
use magic::dsp::interp1d::{interp1d_within, Bc, Kind, Outside};
use magic::dsp::lags::{xcorr_with, Mode, Normalize};
use magic::dsp::periodogram::{
    periodogram_options, spectra_within, Average, Detrend, Scaling, SpectralOptions, Window,
};
use magic::dsp::smooth::{detrend_within, Trend};
use magic::dsp::welch::coherence;
use magic::dsp::window::{get_window, WindowSpec};
use magic::script::{Session, SessionOptions};
use std::collections::HashMap;
use std::sync::OnceLock;

fn fixtures() -> &'static HashMap<String, Vec<f64>> {
    static F: OnceLock<HashMap<String, Vec<f64>>> = OnceLock::new();
    F.get_or_init(|| {
        let mut m = HashMap::new();
        let text = fixtures::read("spectra_fixtures.txt");
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let mut parts = line.split('\t');
            let name = parts.next().unwrap().to_string();
            let _call = parts.next().unwrap();
            let values = parts
                .next()
                .unwrap()
                .split(' ')
                .map(|v| v.parse().unwrap())
                .collect();
            m.insert(name, values);
        }
        for name in ["x", "y"] {
            m.insert(name.to_string(), fixtures::column(&format!("{name}.txt")));
        }
        m
    })
}

fn fx(name: &str) -> &'static [f64] {
    fixtures()
        .get(name)
        .unwrap_or_else(|| panic!("no fixture {name}"))
}

const FS: f64 = 100.0;

fn spec(name: &str, param: Option<f64>) -> WindowSpec {
    WindowSpec {
        name: name.into(),
        param,
    }
}

#[test]
fn windows_match_get_window_periodic_and_symmetric() {
    let cases: &[(&str, &str, Option<f64>)] = &[
        ("boxcar", "boxcar", None),
        ("hann", "hann", None),
        ("hamming", "hamming", None),
        ("blackman", "blackman", None),
        ("blackmanharris", "blackmanharris", None),
        ("nuttall", "nuttall", None),
        ("flattop", "flattop", None),
        ("bartlett", "bartlett", None),
        ("triang", "triang", None),
        ("bohman", "bohman", None),
        ("parzen", "parzen", None),
        ("cosine", "cosine", None),
        ("barthann", "barthann", None),
        ("exponential", "exponential", None),
        ("tukey", "tukey", None),
        ("kaiser_8.6", "kaiser", Some(8.6)),
        ("tukey_0.25", "tukey", Some(0.25)),
        ("gaussian_2.5", "gaussian", Some(2.5)),
        ("general_hamming_0.6", "general_hamming", Some(0.6)),
    ];
    for (label, name, p) in cases {
        for n in [16, 15] {
            let w = get_window(&spec(name, *p), n, true).unwrap();
            assert_close(label, &w, fx(&format!("win_{label}_{n}")), 1e-13);
            let w = get_window(&spec(name, *p), n, false).unwrap();
            assert_close(label, &w, fx(&format!("winsym_{label}_{n}")), 1e-13);
        }
    }
    assert_eq!(
        get_window(&WindowSpec::named("rectangular"), 3, true).unwrap(),
        vec![1.0; 3]
    );
}

fn opts(f: impl FnOnce(&mut SpectralOptions)) -> SpectralOptions {
    let mut o = SpectralOptions::default();
    f(&mut o);
    o
}

fn psd(o: &SpectralOptions) -> Vec<f64> {
    spectra_within(fx("x"), None, FS, o, &Budget::unlimited())
        .unwrap()
        .pxx
}

#[test]
fn welch_options_match_scipy() {
    let hann = |n| Window::Spec(WindowSpec::named(n));
    let cases: Vec<(&str, SpectralOptions)> = vec![
        (
            "welch_kaiser",
            opts(|o| {
                o.nperseg = Some(128);
                o.window = Window::Spec(spec("kaiser", Some(8.6)));
            }),
        ),
        (
            "welch_overlap_nfft",
            opts(|o| {
                o.nperseg = Some(100);
                o.noverlap = Some(75);
                o.nfft = Some(256);
                o.window = hann("hamming");
            }),
        ),
        (
            "welch_linear_spectrum",
            opts(|o| {
                o.nperseg = Some(64);
                o.detrend = Detrend::Linear;
                o.scaling = Scaling::Spectrum;
            }),
        ),
        (
            "welch_median",
            opts(|o| {
                o.nperseg = Some(64);
                o.average = Average::Median;
            }),
        ),
        (
            "welch_median_even",
            opts(|o| {
                o.nperseg = Some(128);
                o.noverlap = Some(8);
                o.average = Average::Median;
            }),
        ),
        (
            "welch_nodetrend_twosided",
            opts(|o| {
                o.nperseg = Some(50);
                o.detrend = Detrend::None;
                o.onesided = false;
            }),
        ),
        ("welch_default", SpectralOptions::default()),
        (
            "welch_flattop_odd",
            opts(|o| {
                o.nperseg = Some(99);
                o.noverlap = Some(33);
                o.window = hann("flattop");
            }),
        ),
    ];
    for (name, o) in &cases {
        let w = spectra_within(fx("x"), None, FS, o, &Budget::unlimited()).unwrap();
        assert_close(name, &w.pxx, fx(name), 1e-10);
        // The frequencies: bin k at k·df (two-sided: modulo fs).
        let f = fx(&format!("{name}_f"));
        for (k, &want) in f.iter().enumerate() {
            let got = k as f64 * w.df;
            let got = if want < 0.0 { got - FS } else { got };
            assert!((got - want).abs() < 1e-9, "{name} f[{k}]: {got} vs {want}");
        }
    }
    // A window given by its values is that window.
    let values = get_window(&spec("kaiser", Some(8.6)), 128, true).unwrap();
    let by_values = psd(&opts(|o| o.window = Window::Values(values)));
    assert_close("welch values", &by_values, fx("welch_kaiser"), 1e-10);
}

#[test]
fn periodogram_matches_scipy() {
    let n = fx("x").len();
    let boxcar = || Window::Spec(WindowSpec::named("boxcar"));
    for (name, o) in [
        ("periodogram_default", opts(|o| o.window = boxcar())),
        ("periodogram_hann_nfft", opts(|o| o.nfft = Some(1024))),
        (
            "periodogram_short_nfft",
            opts(|o| {
                o.window = boxcar();
                o.nfft = Some(500);
                o.scaling = Scaling::Spectrum;
            }),
        ),
        (
            "periodogram_linear_twosided",
            opts(|o| {
                o.window = boxcar();
                o.detrend = Detrend::Linear;
                o.onesided = false;
            }),
        ),
    ] {
        assert_close(name, &psd(&periodogram_options(n, o)), fx(name), 1e-10);
    }
}

#[test]
fn csd_and_coherence_match_scipy() {
    let (x, y) = (fx("x"), fx("y"));
    let u = Budget::unlimited();
    for (name, o) in [
        ("csd_default", opts(|o| o.nperseg = Some(128))),
        (
            "csd_tukey_median",
            opts(|o| {
                o.nperseg = Some(64);
                o.window = Window::Spec(spec("tukey", Some(0.25)));
                o.average = Average::Median;
            }),
        ),
        (
            "csd_spectrum_nfft",
            opts(|o| {
                o.nperseg = Some(100);
                o.nfft = Some(128);
                o.scaling = Scaling::Spectrum;
                o.detrend = Detrend::Linear;
            }),
        ),
    ] {
        let w = spectra_within(x, Some(y), FS, &o, &u).unwrap();
        let re: Vec<f64> = w.pxy.iter().map(|c| c.re).collect();
        let im: Vec<f64> = w.pxy.iter().map(|c| c.im).collect();
        // Both parts against the larger of the two (a near-zero imaginary
        // part is compared at the spectrum's own scale).
        let scale = fx(&format!("{name}_re"))
            .iter()
            .chain(fx(&format!("{name}_im")))
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for (got, want) in [
            (&re, fx(&format!("{name}_re"))),
            (&im, fx(&format!("{name}_im"))),
        ] {
            assert_eq!(got.len(), want.len(), "{name}");
            for (i, (g, w)) in got.iter().zip(want).enumerate() {
                assert!((g - w).abs() <= 1e-10 * scale, "{name}[{i}]: {g} vs {w}");
            }
        }
    }
    for (name, o) in [
        (
            "coherence_hamming",
            opts(|o| {
                o.nperseg = Some(64);
                o.noverlap = Some(48);
                o.window = Window::Spec(WindowSpec::named("hamming"));
            }),
        ),
        (
            "coherence_nfft",
            opts(|o| {
                o.nperseg = Some(100);
                o.nfft = Some(200);
                o.detrend = Detrend::Linear;
            }),
        ),
    ] {
        let w = spectra_within(x, Some(y), FS, &o, &u).unwrap();
        assert_close(name, &coherence(&w).unwrap(), fx(name), 1e-10);
    }
}

#[test]
fn correlation_modes_match_scipy_correlate() {
    let (x, y) = (fx("x"), fx("y"));
    let u = Budget::unlimited();
    let (a, b) = (&x[..150], &y[..200]);
    for (mode, m) in [
        ("full", Mode::Full),
        ("same", Mode::Same),
        ("valid", Mode::Valid),
    ] {
        let c = xcorr_with(a, b, m, Normalize::None, None, &u).unwrap();
        assert_close(mode, &c.values, fx(&format!("correlate_{mode}")), 1e-12);
    }
    // correlate(a, b, "valid") is our xcorr(b, a, valid).
    let c = xcorr_with(b, a, Mode::Valid, Normalize::None, None, &u).unwrap();
    assert_close(
        "valid swapped",
        &c.values,
        fx("correlate_valid_swapped"),
        1e-12,
    );
    assert_eq!(c.first_lag, -50);
}

#[test]
fn detrend_with_breakpoints_matches_scipy() {
    let u = Budget::unlimited();
    let x = fx("x");
    let d = detrend_within(x, Trend::Linear, &[100, 250, 251, 400], &u).unwrap();
    assert_close("detrend_bp", &d, fx("detrend_bp"), 1e-12);
    let d = detrend_within(x, Trend::Constant, &[], &u).unwrap();
    assert_close("detrend_constant", &d, fx("detrend_constant"), 1e-12);
    assert!(detrend_within(x, Trend::Linear, &[601], &u).is_err());
}

#[test]
fn interpolation_kinds_match_interp1d_and_cubicspline() {
    let (kx, ky, tq, te) = (
        fx("knots_x"),
        fx("knots_y"),
        fx("targets"),
        fx("targets_wide"),
    );
    let u = Budget::unlimited();
    let inside = Outside::default();
    let extrap = Outside {
        extrapolate: true,
        ..inside
    };
    let run = |y: &[f64], at: &[f64], k: Kind, o: Outside| {
        interp1d_within(kx, y, at, k, o, None, &u).unwrap()
    };
    for (name, kind) in [
        ("interp1d_linear", Kind::Linear),
        ("interp1d_nearest", Kind::Nearest),
        ("interp1d_previous", Kind::Previous),
        ("interp1d_next", Kind::Next),
        ("interp1d_quadratic", Kind::Quadratic),
        ("interp1d_cubic", Kind::Cubic(Bc::NotAKnot)),
        ("cubicspline_not-a-knot", Kind::Cubic(Bc::NotAKnot)),
        ("cubicspline_natural", Kind::Cubic(Bc::Natural)),
        ("cubicspline_clamped", Kind::Cubic(Bc::Clamped)),
    ] {
        assert_close(name, &run(ky, tq, kind, inside), fx(name), 1e-10);
    }
    for (name, kind) in [
        ("cubicspline_natural_extrap", Kind::Cubic(Bc::Natural)),
        ("interp1d_quadratic_extrap", Kind::Quadratic),
        ("interp1d_linear_extrap", Kind::Linear),
    ] {
        assert_close(name, &run(ky, te, kind, extrap), fx(name), 1e-10);
    }
    let lr = Outside {
        left: Some(-5.0),
        right: Some(7.0),
        extrapolate: false,
    };
    assert_close(
        "numpy_interp_left_right",
        &run(ky, te, Kind::Linear, lr),
        fx("numpy_interp_left_right"),
        1e-12,
    );
    assert_close(
        "cubicspline_periodic",
        &run(fx("periodic_y"), te, Kind::Cubic(Bc::Periodic), extrap),
        fx("cubicspline_periodic"),
        1e-10,
    );
    // Outside without a rule: the error names the point.
    let e = interp1d_within(kx, ky, te, Kind::Linear, inside, None, &u).unwrap_err();
    assert!(e.to_string().contains("point 1 (x = "), "{e}");
}

// --- MATLAB's documented examples, through scripts -----------------------

fn session(name: &str) -> (common::Scratch, Session) {
    let root = common::Scratch::new("spectra", name);
    let data = root.join("data");
    let out = root.join("out");
    std::fs::create_dir_all(&data).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let s = Session::new(SessionOptions {
        data_dir: data,
        out_dir: out,
        ..SessionOptions::default()
    })
    .unwrap();
    (root, s)
}

fn int(s: &mut Session, expr: &str) -> i64 {
    let v = s
        .run_source("probe.rhai", expr)
        .unwrap_or_else(|e| panic!("{expr}: {}", e.message));
    v.as_int()
        .unwrap_or_else(|_| panic!("{expr}: {v} is not an integer"))
}

fn values(s: &mut Session, script: &str, frame: usize) -> Vec<f64> {
    let _ = s
        .run_source("run.rhai", script)
        .unwrap_or_else(|e| panic!("{script}: {}", e.message));
    s.workspace().frame(frame).unwrap().values.clone()
}

fn error(s: &mut Session, script: &str) -> String {
    match s.run_source("bad.rhai", script) {
        Ok(v) => panic!("{script}: no error, gave {v}"),
        Err(e) => e.message,
    }
}

/// MATLAB finddelay documentation, "X and Y Are Vectors, and maxlag Is Not
/// Specified", "X Is a Vector, Y Is a Matrix, and maxlag Is a Scalar" (per
/// column), "X and Y Are Matrices" (per column, with and without the extra
/// row of zeros) and "X and Y Are Matrices, and maxlag Is Specified".
#[test]
fn finddelay_gives_matlabs_documented_delays() {
    let (_root, mut s) = session("finddelay");
    let cases: &[(&str, &str, Option<i64>, i64)] = &[
        ("[1, 2, 3]", "[0, 0, 1, 2, 3]", None, 2),
        ("[0, 0, 0, 1, 2, 3, 0, 0]", "[1, 2, 3, 0]", None, -3),
        (
            "[0, 0, 1, 2, 3, 0]",
            "[0.02, 0.12, 1.08, 2.21, 2.95, -0.09]",
            None,
            0,
        ),
        // Periodic: the smallest absolute delay.
        (
            "[0, 1, 2, 3]",
            "[1, 2, 3, 0, 0, 0, 0, 1, 2, 3, 0, 0]",
            None,
            -1,
        ),
        ("[0, 1, 2]", "[0, 1, 2, 0]", Some(3), 0),
        ("[0, 1, 2]", "[1, 2, 0, 0]", Some(3), -1),
        ("[0, 1, 2]", "[0, 0, 1, 2]", Some(3), 1),
        ("[0, 1, 2]", "[0, 0, 0, 1]", Some(3), 1),
        ("[0, 1, 2, 1, 0]", "[0, 1, 2, 1, 0]", None, 0),
        ("[1, 2, 0, 0, 0]", "[0, 1, 2, 0, 0]", None, 1),
        ("[0, 0, 1, 2, 0]", "[1, 2, 0, 0, 0]", None, -2),
        ("[0, 0, 0, 1, 2]", "[0, 0, 1, 2, 0]", None, -1),
        ("[0, 1, 2, 1, 0]", "[0, 0, 1, 2, 1, 0]", None, 1),
        ("[1, 2, 0, 0, 0]", "[0, 0, 1, 2, 0, 0]", None, 2),
        ("[0, 0, 1, 2, 0]", "[1, 0, 2, 0, 0, 0]", None, -1),
        ("[0, 0, 0, 1, 2]", "[0, 0, 0, 1, 2, 0]", None, 0),
        ("[1, 3, 2, 0, 0, 0, 0, 0]", "[0, 0, 0, 1, 3, 2]", Some(8), 3),
        (
            "[0, 0, 0, 0, 0, 1, 3, 2]",
            "[1, 3, 2, 0, 0, 0]",
            Some(8),
            -5,
        ),
    ];
    for (x, y, maxlag, want) in cases {
        let opts = match maxlag {
            Some(m) => format!("#{{integer: true, demean: false, maxlag: {m}}}"),
            None => "#{integer: true, demean: false}".to_string(),
        };
        let script = format!(
            "frame(1, {x}); setscale(1, 0.0, 1.0, \"s\"); frame(2, {y}); \
             setscale(2, 0.0, 1.0, \"s\"); finddelay(1, 2, {opts}).lag"
        );
        assert_eq!(int(&mut s, &script), *want, "finddelay({x}, {y})");
    }
    // The default stays the refined, mean-removed estimate; lag_s is in x.
    let lag_s = s
        .run_source(
            "d.rhai",
            "frame(1, [1, 2, 3]); setscale(1, 0.0, 0.5, \"s\"); frame(2, [0, 0, 1, 2, 3]); \
             setscale(2, 0.0, 0.5, \"s\"); finddelay(1, 2, #{integer: true, demean: false}).lag_s",
        )
        .unwrap()
        .as_float()
        .unwrap();
    assert_eq!(lag_s, 1.0);
    let e = error(&mut s, "finddelay(1, 2, #{integer: false, maxlag: 3})");
    assert!(
        e.starts_with("finddelay: maxlag needs integer: true"),
        "{e}"
    );
    let e = error(&mut s, "finddelay(1, 2, #{integr: true})");
    assert!(e.contains("no option named 'integr'"), "{e}");
}

/// MATLAB xcorr documentation, "Cross-Correlation of Two Vectors": x =
/// 0.84.^(0:15), y = circshift(x, 5); MATLAB's xcorr(x, y) peaks at lag −5,
/// so ours (B later is positive) at +5.
#[test]
fn xcorr_normalisations_follow_matlab() {
    let (_root, mut s) = session("xcorr");
    let x: Vec<f64> = (0..16).map(|i| 0.84f64.powi(i)).collect();
    let mut y = x.clone();
    y.rotate_right(5);
    let arr = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|a| format!("{a:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let setup = format!(
        "frame(1, {}); setscale(1, 0.0, 1.0, \"s\"); frame(2, {}); setscale(2, 0.0, 1.0, \"s\");",
        arr(&x),
        arr(&y)
    );
    let c = values(&mut s, &format!("{setup} xcorr(1, 2, 9);"), 9);
    assert_eq!(c.len(), 31);
    let peak = (0..31).max_by(|&i, &j| c[i].total_cmp(&c[j])).unwrap();
    assert_eq!(peak as i64 - 15, 5);
    assert_eq!(s.workspace().frame(9).unwrap().x_axis.x(1), -15.0);
    // Sum-by-sum checks of each normalisation at lag 5 (N = 16).
    let raw: f64 = (0..11).map(|n| x[n] * y[n + 5]).sum();
    let ex: f64 = x.iter().map(|v| v * v).sum();
    for (norm, want) in [
        ("none", raw),
        ("biased", raw / 16.0),
        ("unbiased", raw / 11.0),
        ("coeff", raw / ex),
    ] {
        let c = values(
            &mut s,
            &format!("{setup} xcorr(1, 2, 9, #{{normalize: \"{norm}\"}});"),
            9,
        );
        assert!(
            (c[20] - want).abs() < 1e-12 * want.abs(),
            "{norm}: {} vs {want}",
            c[20]
        );
    }
    // Autocorrelation with "coeff" is 1 at lag 0 (MATLAB's definition).
    let c = values(&mut s, "xcorr(1, 1, 9, #{normalize: \"coeff\"});", 9);
    assert!((c[15] - 1.0).abs() < 1e-14);
    // maxlag: −3 … 3; the valid mode of equal lengths is lag 0 alone.
    let c = values(&mut s, "xcorr(1, 2, 9, #{maxlag: 3});", 9);
    assert_eq!(c.len(), 7);
    assert_eq!(s.workspace().frame(9).unwrap().x_axis.x(1), -3.0);
    let c = values(&mut s, "xcorr(1, 2, 9, #{mode: \"valid\"});", 9);
    assert_eq!(c.len(), 1);
    let e = error(&mut s, "xcorr(1, 2, 9, #{mode: \"wide\"})");
    assert!(
        e.starts_with("xcorr: mode must be one of \"full\", \"same\", \"valid\""),
        "{e}"
    );
}

/// MATLAB movmean documentation, "Centered Moving Average of Vector",
/// "Trailing Moving Average of Vector" and "Moving Average Excluding
/// Endpoints"; movmedian's "Centered Moving Median of Vector" and
/// "Trailing Moving Median of Vector": A = [4 8 6 -1 -2 -3 -1 3 4 5].
#[test]
fn moving_windows_give_matlabs_documented_outputs() {
    let (_root, mut s) = session("moving");
    let a = "frame(1, [4, 8, 6, -1, -2, -3, -1, 3, 4, 5]); setscale(1, 0.0, 1.0, \"s\");";
    let close = |got: &[f64], want: &[f64]| {
        assert_eq!(got.len(), want.len(), "{got:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-4, "{got:?} vs {want:?}");
        }
    };
    let third = 1.0 / 3.0;
    close(
        &values(&mut s, &format!("{a} movmean(1, 9, 3);"), 9),
        &[
            6.0,
            6.0,
            4.0 + third,
            1.0,
            -2.0,
            -2.0,
            -third,
            2.0,
            4.0,
            4.5,
        ],
    );
    close(
        &values(&mut s, &format!("{a} movmean(1, 9, [2, 0]);"), 9),
        &[
            4.0,
            6.0,
            6.0,
            4.0 + third,
            1.0,
            -2.0,
            -2.0,
            -third,
            2.0,
            4.0,
        ],
    );
    close(
        &values(
            &mut s,
            &format!("{a} movmean(1, 9, 3, #{{endpoints: \"discard\"}});"),
            9,
        ),
        &[6.0, 4.0 + third, 1.0, -2.0, -2.0, -third, 2.0, 4.0],
    );
    assert_eq!(s.workspace().frame(9).unwrap().x_axis.x(1), 1.0);
    close(
        &values(&mut s, &format!("{a} movmedian(1, 9, 3);"), 9),
        &[6.0, 6.0, 6.0, -1.0, -2.0, -2.0, -1.0, 3.0, 4.0, 4.5],
    );
    close(
        &values(&mut s, &format!("{a} movmedian(1, 9, [2, 0]);"), 9),
        &[4.0, 6.0, 6.0, 6.0, -1.0, -2.0, -2.0, -1.0, 3.0, 4.0],
    );
    // An even window: n/2 before, n/2 − 1 after (MATLAB's rule), so
    // movmean(A, 4) is movmean(A, [2, 1]); a number fills the short ends.
    let even = values(&mut s, &format!("{a} movmean(1, 9, 4);"), 9);
    close(
        &even,
        &values(&mut s, &format!("{a} movmean(1, 9, [2, 1]);"), 9),
    );
    close(&even[..3], &[6.0, 6.0, 4.25]);
    let filled = values(
        &mut s,
        &format!("{a} movmean(1, 9, 4, #{{endpoints: -9}});"),
        9,
    );
    assert_eq!((filled[0], filled[1], filled[9]), (-9.0, -9.0, -9.0));
    close(&filled[2..9], &even[2..9]);
    let e = error(
        &mut s,
        &format!("{a} movmean(1, 9, 3, #{{endpoints: \"fill\"}})"),
    );
    assert!(e.contains("give the fill value as a number"), "{e}");
}

#[test]
fn script_forms_reach_the_options() {
    let (_root, mut s) = session("forms");
    let x = fx("x");
    let arr = format!(
        "[{}]",
        x.iter()
            .map(|a| format!("{a:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let y = fx("y");
    let arr_y = format!(
        "[{}]",
        y.iter()
            .map(|a| format!("{a:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let setup = format!(
        "frame(1, {arr}); setscale(1, 0.0, 0.01, \"s\"); frame(2, {arr_y}); \
         setscale(2, 0.0, 0.01, \"s\");"
    );
    let _ = s.run_source("setup.rhai", &setup).unwrap();
    let got = values(&mut s, "welch(1, 9, 128, #{window: [\"kaiser\", 8.6]});", 9);
    assert_close("welch script", &got, fx("welch_kaiser"), 1e-10);
    let got = values(
        &mut s,
        "welch(1, 9, #{nperseg: 64, average: \"median\"});",
        9,
    );
    assert_close("welch median script", &got, fx("welch_median"), 1e-10);
    let got = values(&mut s, "periodogram(1, 9);", 9);
    assert_close("periodogram script", &got, fx("periodogram_default"), 1e-10);
    let got = values(
        &mut s,
        "periodogram(1, 9, #{window: \"hann\", nfft: 1024});",
        9,
    );
    assert_close(
        "periodogram hann script",
        &got,
        fx("periodogram_hann_nfft"),
        1e-10,
    );
    let _ = s
        .run_source("csd.rhai", "csd(1, 2, 9, 10, #{nperseg: 128});")
        .unwrap();
    let re = s.workspace().frame(9).unwrap().values.clone();
    assert_close("csd script", &re, fx("csd_default_re"), 1e-10);
    assert_eq!(s.workspace().frame(10).unwrap().x_axis.unit, "Hz");
    let got = values(
        &mut s,
        "coherence(1, 2, 9, 64, #{window: \"hamming\", noverlap: 48});",
        9,
    );
    assert_close("coherence script", &got, fx("coherence_hamming"), 1e-10);
    let got = values(
        &mut s,
        "detrend(1, 9, #{type: \"linear\", bp: [100, 250, 251, 400]});",
        9,
    );
    assert_close("detrend script", &got, fx("detrend_bp"), 1e-12);
    // interp_xy through the irregular knots.
    let list = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|a| format!("{a:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let knots = format!(
        "frame(3, {}); frame(4, {}); frame(5, {});",
        list(fx("knots_x")),
        list(fx("knots_y")),
        list(fx("targets_wide"))
    );
    let got = values(
        &mut s,
        &format!("{knots} interp_xy(3, 4, 5, 9, #{{kind: \"cubic\", bc_type: \"natural\", extrapolate: true}});"),
        9,
    );
    assert_close(
        "interp_xy script",
        &got,
        fx("cubicspline_natural_extrap"),
        1e-10,
    );
    let e = error(&mut s, "interp_xy(3, 4, 5, 9, \"cubic\")");
    assert!(e.contains("lies outside the knots' x range"), "{e}");
    let e = error(&mut s, "welch(1, 9, #{window: \"hannn\"})");
    assert!(e.starts_with("welch: no window named \"hannn\""), "{e}");
    let e = error(&mut s, "welch(1, 9, #{nperseg: 64, noverlap: 64})");
    assert!(
        e.contains("noverlap 64 must be less than nperseg 64"),
        "{e}"
    );
    let e = error(&mut s, "welch(1, 9, #{scaling: \"power\"})");
    assert!(
        e.starts_with("welch: scaling must be one of \"density\", \"spectrum\""),
        "{e}"
    );
}
