//! The filter designs and the filtering options against SciPy, recorded in
//! `tests/fixtures/sigproc/filters.txt` by `make_filters.py` beside it
//! (each record's call is written above it). Designs are checked to 1e-10
//! of their largest coefficient (SciPy's own tests use rtol 1e-10 to 1e-13
//! for designs); filtered signals to 1e-10 of the signal's scale.

use magic::budget::Budget;
use magic::dsp::decimate::{self, Background, DecimateType};
use magic::dsp::filter::{self, Section};
use magic::dsp::filtfilt::{self, PadType};
use magic::dsp::fir::{self, Window};
use magic::dsp::freqz::{self, Design};
use magic::dsp::iir_design::{self, BandType, FilterKind};
use std::collections::HashMap;
use std::sync::OnceLock;

mod common;

use common::fixtures::{self, assert_close as close};

fn records() -> &'static HashMap<String, Vec<f64>> {
    static R: OnceLock<HashMap<String, Vec<f64>>> = OnceLock::new();
    R.get_or_init(|| fixtures::records("filters.txt"))
}

fn rec(name: &str) -> &'static [f64] {
    records()
        .get(name)
        .unwrap_or_else(|| panic!("no record {name}"))
}

fn x() -> Vec<f64> {
    fixtures::column("x.txt")
}

const FS: f64 = 100.0;

/// The designs of make_filters.py: (name, order, corners, btype, kind).
fn designs() -> Vec<(&'static str, usize, Vec<f64>, BandType, FilterKind)> {
    use BandType::*;
    use FilterKind::*;
    vec![
        ("butter_low_4", 4, vec![5.0], Low, Butter),
        ("butter_high_5", 5, vec![10.0], High, Butter),
        ("butter_band_3", 3, vec![5.0, 20.0], Pass, Butter),
        ("butter_stop_4", 4, vec![10.0, 25.0], Stop, Butter),
        ("butter_high_28", 28, vec![21.5], High, Butter),
        ("butter_band_12", 12, vec![2.5, 15.0], Pass, Butter),
        ("cheby1_low_4", 4, vec![5.0], Low, Cheby1(0.5)),
        ("cheby1_high_5", 5, vec![10.0], High, Cheby1(1.0)),
        ("cheby1_band_3", 3, vec![5.0, 20.0], Pass, Cheby1(0.5)),
        ("cheby1_stop_4", 4, vec![10.0, 25.0], Stop, Cheby1(3.0)),
        ("cheby1_high_24", 24, vec![10.0], High, Cheby1(0.7)),
        ("cheby2_low_4", 4, vec![5.0], Low, Cheby2(40.0)),
        ("cheby2_high_5", 5, vec![10.0], High, Cheby2(60.0)),
        ("cheby2_band_3", 3, vec![5.0, 20.0], Pass, Cheby2(40.0)),
        ("cheby2_stop_5", 5, vec![10.0, 25.0], Stop, Cheby2(30.0)),
        ("cheby2_high_26", 26, vec![15.0], High, Cheby2(60.0)),
        ("ellip_low_4", 4, vec![5.0], Low, Ellip(0.5, 40.0)),
        ("ellip_low_5", 5, vec![5.0], Low, Ellip(0.1, 60.0)),
        ("ellip_high_3", 3, vec![10.0], High, Ellip(1.0, 50.0)),
        ("ellip_band_3", 3, vec![5.0, 20.0], Pass, Ellip(0.5, 40.0)),
        ("ellip_stop_4", 4, vec![10.0, 25.0], Stop, Ellip(1.0, 60.0)),
        ("ellip_high_24", 24, vec![15.0], High, Ellip(1.0, 80.0)),
        ("ellip_low_1", 1, vec![5.0], Low, Ellip(1.0, 40.0)),
        ("bessel_low_4", 4, vec![5.0], Low, Bessel),
        ("bessel_high_5", 5, vec![10.0], High, Bessel),
        ("bessel_band_3", 3, vec![5.0, 20.0], Pass, Bessel),
        ("bessel_stop_4", 4, vec![10.0, 25.0], Stop, Bessel),
        ("bessel_low_25", 25, vec![10.0], Low, Bessel),
        ("bessel_low_51", 51, vec![10.0], Low, Bessel),
        ("bessel_high_72", 72, vec![20.0], High, Bessel),
        ("bessel_band_36", 36, vec![5.0, 20.0], Pass, Bessel),
    ]
}

fn flat(sos: &[Section]) -> Vec<f64> {
    sos.iter()
        .flat_map(|s| s.b.into_iter().chain(s.a))
        .collect()
}

fn pairs(v: &[rustfft::num_complex::Complex<f64>]) -> Vec<f64> {
    v.iter().flat_map(|c| [c.re, c.im]).collect()
}

#[test]
fn iirfilter_sos_zpk_and_ba_match_scipy_for_every_family_and_band() {
    for (name, order, wn, band, kind) in designs() {
        let zpk = iir_design::iirfilter(order, &wn, band, kind, FS)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let sos = iir_design::zpk2sos(&zpk).unwrap();
        // Section by section, in SciPy's order: the same pairing.
        close(
            &format!("{name}.sos"),
            &flat(&sos),
            rec(&format!("{name}.sos")),
            1e-10,
        );
        close(
            &format!("{name}.p"),
            &pairs(&zpk.p),
            rec(&format!("{name}.p")),
            1e-10,
        );
        close(
            &format!("{name}.z"),
            &pairs(&zpk.z),
            rec(&format!("{name}.z")),
            1e-10,
        );
        close(
            &format!("{name}.k"),
            &[zpk.k],
            rec(&format!("{name}.k")),
            1e-10,
        );
        if order <= 5 {
            let (b, a) = iir_design::zpk2tf(&zpk);
            close(&format!("{name}.b"), &b, rec(&format!("{name}.b")), 1e-10);
            close(&format!("{name}.a"), &a, rec(&format!("{name}.a")), 1e-10);
            let y = filter::sosfilt(&sos, &x(), None);
            close(
                &format!("{name}.sosfilt"),
                &y,
                rec(&format!("{name}.sosfilt")),
                1e-10,
            );
        }
    }
}

#[test]
fn notch_and_peak_match_scipy() {
    let (b, a) = iir_design::notch_peak(10.0, 30.0, FS, false).unwrap();
    close("iirnotch.b", &b, rec("iirnotch.b"), 1e-14);
    close("iirnotch.a", &a, rec("iirnotch.a"), 1e-14);
    let (b2, a2) = iir_design::notch_peak(12.5, 5.0, FS, true).unwrap();
    close("iirpeak.b", &b2, rec("iirpeak.b"), 1e-14);
    close("iirpeak.a", &a2, rec("iirpeak.a"), 1e-14);
    let y = filter::lfilter(&b, &a, &x()).unwrap();
    close("iirnotch.lfilter", &y, rec("iirnotch.lfilter"), 1e-12);
}

#[test]
fn firwin_matches_scipy_for_each_window_and_band() {
    let cases: [(&str, usize, Vec<f64>, Window, bool); 6] = [
        ("firwin_hamming", 31, vec![10.0], Window::Hamming, true),
        (
            "firwin_hann_band",
            31,
            vec![10.0, 20.0],
            Window::Hann,
            false,
        ),
        (
            "firwin_blackman_high",
            33,
            vec![15.0],
            Window::Blackman,
            false,
        ),
        (
            "firwin_boxcar_stop",
            41,
            vec![10.0, 20.0],
            Window::Boxcar,
            true,
        ),
        (
            "firwin_kaiser_multi",
            51,
            vec![5.0, 15.0, 30.0],
            Window::Kaiser(8.6),
            false,
        ),
        ("firwin_even", 40, vec![12.0], Window::Hamming, true),
    ];
    for (name, n, cut, w, pz) in cases {
        let h = fir::firwin(n, &cut, FS, w, pz).unwrap();
        close(name, &h, rec(name), 1e-13);
    }
}

fn check_freqz(name: &str, d: &Design, n: usize, hz: bool) {
    let h = freqz::freqz_within(d, n, &Budget::unlimited()).unwrap();
    let gain: Vec<f64> = h.iter().map(|c| c.norm()).collect();
    let phase: Vec<f64> = freqz::unwrap(&h.iter().map(|c| c.arg()).collect::<Vec<_>>())
        .into_iter()
        .map(f64::to_degrees)
        .collect();
    let w: Vec<f64> = (0..n)
        .map(|k| {
            if hz {
                k as f64 * FS / (2.0 * n as f64)
            } else {
                k as f64 * std::f64::consts::PI / n as f64
            }
        })
        .collect();
    close(&format!("{name}.w"), &w, rec(&format!("{name}.w")), 1e-14);
    close(
        &format!("{name}.gain"),
        &gain,
        rec(&format!("{name}.gain")),
        1e-10,
    );
    close(
        &format!("{name}.phase"),
        &phase,
        rec(&format!("{name}.phase")),
        1e-9,
    );
}

#[test]
fn freqz_matches_scipy_for_sos_ba_and_taps() {
    let sos = filter::butter(4, filter::Band::Low(5.0), FS).unwrap();
    check_freqz("freqz_butter_sos", &Design::Sos(sos), 512, true);
    let zpk = iir_design::iirfilter(3, &[5.0, 20.0], BandType::Pass, FilterKind::Cheby1(1.0), FS)
        .unwrap();
    let (b, a) = iir_design::zpk2tf(&zpk);
    check_freqz("freqz_cheby1_ba", &Design::Ba(b, a), 200, false);
    let taps = fir::firwin(31, &[10.0], FS, Window::Hamming, true).unwrap();
    check_freqz("freqz_fir", &Design::Ba(taps, vec![1.0]), 512, true);
}

#[test]
fn filtfilt_pad_types_and_gustafsson_match_scipy() {
    let x = x();
    let u = Budget::unlimited();
    let ba = rec("ba_butter4");
    let (b, a) = ba.split_at(5);
    for (name, pad, padlen) in [
        ("filtfilt_odd", PadType::Odd, None),
        ("filtfilt_even_20", PadType::Even, Some(20)),
        ("filtfilt_constant", PadType::Constant, None),
        ("filtfilt_none", PadType::None, None),
    ] {
        let y = filtfilt::filtfilt_within(b, a, &x, pad, padlen, &u).unwrap();
        close(name, &y, rec(name), 1e-10);
    }
    let y = filtfilt::filtfilt_gust_within(b, a, &x, &u).unwrap();
    close("filtfilt_gust", &y, rec("filtfilt_gust"), 1e-9);
    let ba = rec("ba_cheby1_3_high");
    let (b, a) = ba.split_at(4);
    let y = filtfilt::filtfilt_gust_within(b, a, &x, &u).unwrap();
    close(
        "filtfilt_gust_cheby1",
        &y,
        rec("filtfilt_gust_cheby1"),
        1e-9,
    );
    let zpk = iir_design::iirfilter(
        4,
        &[5.0, 20.0],
        BandType::Pass,
        FilterKind::Ellip(0.5, 40.0),
        FS,
    )
    .unwrap();
    let sos = iir_design::zpk2sos(&zpk).unwrap();
    let y = filtfilt::sosfiltfilt_opts_within(&sos, &x, PadType::Even, Some(30), &u).unwrap();
    close(
        "sosfiltfilt_ellip_even_30",
        &y,
        rec("sosfiltfilt_ellip_even_30"),
        1e-10,
    );
    let sos = filter::butter(4, filter::Band::Stop(10.0, 25.0), FS).unwrap();
    let y = filter::sosfiltfilt(&sos, &x).unwrap();
    close(
        "sosfiltfilt_butter_stop",
        &y,
        rec("sosfiltfilt_butter_stop"),
        1e-10,
    );
}

#[test]
fn lfilter_with_initial_state_and_lfilter_zi_match_scipy() {
    let u = Budget::unlimited();
    let (y, zf) = filtfilt::lfilter_zi_within(
        &[0.2, 0.3, -0.1],
        &[1.0, -0.5, 0.1],
        &x(),
        Some(&[0.5, -0.25]),
        &u,
    )
    .unwrap();
    close("lfilter_zi", &y, rec("lfilter_zi"), 1e-12);
    close("lfilter_zi.zf", &zf, rec("lfilter_zi.zf"), 1e-12);
    let zi = filtfilt::lfilter_zi(&[0.2, 0.3, -0.1], &[2.0, -0.5, 0.1]).unwrap();
    close("lfilter_zi_of", &zi, rec("lfilter_zi_of"), 1e-14);
}

#[test]
fn decimate_iir_default_and_options_match_scipy() {
    let x = x();
    let u = Budget::unlimited();
    for (name, q, n, ftype, zp) in [
        ("decimate_iir_4", 4, None, DecimateType::Iir, true),
        ("decimate_iir_10", 10, None, DecimateType::Iir, true),
        ("decimate_iir_3_n6", 3, Some(6), DecimateType::Iir, true),
        ("decimate_iir_3_causal", 3, None, DecimateType::Iir, false),
        ("decimate_fir_5_causal", 5, None, DecimateType::Fir, false),
        ("decimate_fir_4_n30", 4, Some(30), DecimateType::Fir, true),
    ] {
        let y = decimate::decimate_opts_within(&x, q, n, ftype, zp, &u).unwrap();
        close(name, &y, rec(name), 1e-10);
    }
}

#[test]
fn resample_fft_and_resample_poly_options_match_scipy() {
    let x = x();
    let u = Budget::unlimited();
    for num in [450, 777, 1200, 600, 301] {
        let name = format!("resample_fft_{num}");
        let y = decimate::resample_fft_within(&x, num, &u).unwrap();
        close(&name, &y, rec(&name), 1e-12);
    }
    let y = decimate::resample_fft_within(&x[..599], 300, &u).unwrap();
    close(
        "resample_fft_odd_300",
        &y,
        rec("resample_fft_odd_300"),
        1e-12,
    );
    for (name, ratio, w, bg) in [
        (
            "resample_poly_hann_3_2",
            1.5,
            Some(Window::Hann),
            Background::Constant,
        ),
        ("resample_poly_mean_1_4", 0.25, None, Background::Mean),
        ("resample_poly_median_3_100", 0.03, None, Background::Median),
    ] {
        let r = decimate::resample_to_opts(&x, ratio, w, bg, &u).unwrap();
        close(name, &r.values, rec(name), 1e-12);
    }
}

// ---- The commands, through a script session ----

use magic::frames::XAxis;
use magic::script::Session;

/// A session on empty folders with the 600-point test signal in frame 1
/// (100 Hz).
fn session(name: &str) -> (Session, common::SessionDirs) {
    let dirs = common::SessionDirs::new("sigproc-filters", name);
    let s = dirs.session();
    s.workspace_mut()
        .put("test", 1, x(), XAxis::uniform(0.0, 1.0 / FS, "s"))
        .unwrap();
    (s, dirs)
}

fn run(s: &mut Session, src: &str) -> rhai::Dynamic {
    s.run_source("t.rhai", src)
        .unwrap_or_else(|e| panic!("{src}: {}", e.message))
}

/// The message of a script that must fail.
fn refusal(s: &mut Session, src: &str) -> String {
    s.run_source("t.rhai", src).expect_err(src).message
}

fn values(s: &Session, f: usize) -> Vec<f64> {
    s.workspace().frame(f).unwrap().values.clone()
}

/// A script's array of numbers, or of rows of numbers, row by row.
fn floats(v: rhai::Dynamic) -> Vec<f64> {
    v.into_array()
        .unwrap()
        .into_iter()
        .flat_map(|x| {
            if x.is_array() {
                floats(x)
            } else {
                vec![x.as_float().unwrap()]
            }
        })
        .collect()
}

/// Runs each call and compares frame `frame` with its recorded output.
fn frames_match(s: &mut Session, frame: usize, cases: &[(&str, &str, f64)]) {
    for &(call, name, tol) in cases {
        let _ = run(s, call);
        close(call, &values(s, frame), rec(name), tol);
    }
}

#[test]
fn iirfilter_returns_scipys_sos_ba_and_zpk_maps() {
    let (mut s, _dirs) = session("iirfilter");
    for (src, name) in [
        (
            "let f = iirfilter(4, [10.0, 25.0], \"stop\", 100.0, #{ftype: \"ellip\", rp: 1.0, rs: 60.0}); f.sos",
            "ellip_stop_4.sos",
        ),
        (
            "iirfilter(3, 10.0, \"highpass\", 100.0, #{ftype: \"ellip\", rp: 1.0, rs: 50.0, output: \"ba\"}).b",
            "ellip_high_3.b",
        ),
        (
            "iirfilter(5, 10.0, \"high\", 100.0, #{ftype: \"bessel\", output: \"zpk\"}).p",
            "bessel_high_5.p",
        ),
    ] {
        close(
            &format!("{name} (script)"),
            &floats(run(&mut s, src)),
            rec(name),
            1e-10,
        );
    }
    // A Chebyshev design without its ripple is refused, naming the option;
    // so is a misspelt option.
    for (src, said) in [
        (
            "iirfilter(4, 5.0, \"low\", 100.0, #{ftype: \"cheby1\"})",
            "iirfilter: a cheby1 design needs rp",
        ),
        (
            "iirfilter(4, 5.0, \"low\", 100.0, #{ftyp: \"cheby1\"})",
            "no option named 'ftyp'",
        ),
    ] {
        let e = refusal(&mut s, src);
        assert!(e.contains(said), "{e}");
    }
}

#[test]
fn design_and_apply_commands_filter_forward_as_sosfilt() {
    let (mut s, _dirs) = session("apply");
    let cases = [
        (
            "cheby1(1, 2, 4, 0.5, 5.0, \"low\")",
            "cheby1_low_4.sosfilt",
            1e-10,
        ),
        (
            "cheby2(1, 2, 3, 40.0, [5.0, 20.0], \"bandpass\")",
            "cheby2_band_3.sosfilt",
            1e-10,
        ),
        (
            "ellip(1, 2, 4, 1.0, 60.0, [10.0, 25.0], \"stop\")",
            "ellip_stop_4.sosfilt",
            1e-10,
        ),
        (
            "bessel(1, 2, 5, 10.0, \"high\")",
            "bessel_high_5.sosfilt",
            1e-10,
        ),
        (
            "butter(1, 2, 4, [10.0, 25.0], \"stop\")",
            "butter_stop_4.sosfilt",
            1e-10,
        ),
        ("iirnotch(1, 2, 10.0, 30.0)", "iirnotch.lfilter", 1e-10),
        (
            "sosfilt(1, 2, iirfilter(5, 10.0, \"high\", 100.0, #{ftype: \"cheby1\", rp: 1.0}))",
            "cheby1_high_5.sosfilt",
            1e-10,
        ),
    ];
    for case in cases {
        frames_match(&mut s, 2, &[case]);
        assert_eq!(s.workspace().frame(2).unwrap().x_axis.step(), 0.01);
    }
}

#[test]
fn zero_phase_commands_take_scipys_options() {
    let (mut s, _dirs) = session("zero-phase");
    let ba = rec("ba_butter4");
    let arr = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let (b, a) = (arr(&ba[..5]), arr(&ba[5..]));
    for (opts, name) in [
        ("", "filtfilt_odd"),
        (", #{padtype: \"even\", padlen: 20}", "filtfilt_even_20"),
        (", #{padtype: \"none\"}", "filtfilt_none"),
        (", #{method: \"gust\"}", "filtfilt_gust"),
    ] {
        let _ = run(&mut s, &format!("filtfilt(1, 2, {b}, {a}{opts})"));
        close(name, &values(&s, 2), rec(name), 1e-9);
    }
    frames_match(
        &mut s,
        2,
        &[
            (
                "sosfiltfilt(1, 2, iirfilter(4, [5.0, 20.0], \"band\", 100.0, #{ftype: \"ellip\", rp: 0.5, rs: 40.0}), #{padtype: \"even\", padlen: 30})",
                "sosfiltfilt_ellip_even_30",
                1e-10,
            ),
            (
                "lfilter(1, 2, [0.2, 0.3, -0.1], [1.0, -0.5, 0.1], #{zi: [0.5, -0.25]})",
                "lfilter_zi",
                1e-12,
            ),
            // The positional Butterworth form still works, stop band included.
            (
                "filtfilt(1, 2, 4, [10.0, 25.0], \"stop\")",
                "sosfiltfilt_butter_stop",
                1e-10,
            ),
        ],
    );
    let e = refusal(
        &mut s,
        "filtfilt(1, 2, [1.0], [1.0], #{padtype: \"odd\", padlen: 600})",
    );
    assert!(e.starts_with("filtfilt: ") && e.contains("600"), "{e}");
}

#[test]
fn firwin_and_freqz_give_scipys_taps_and_response_frames() {
    let (mut s, _dirs) = session("freqz");
    let h = run(
        &mut s,
        "firwin(51, [5.0, 15.0, 30.0], 100.0, #{window: [\"kaiser\", 8.6], pass_zero: false})",
    );
    close(
        "firwin_kaiser_multi (script)",
        &floats(h),
        rec("firwin_kaiser_multi"),
        1e-13,
    );
    let _ = run(&mut s, "freqz(firwin(31, 10.0, 100.0), 3, 4, #{fs: 100.0})");
    close(
        "freqz_fir.gain",
        &values(&s, 3),
        rec("freqz_fir.gain"),
        1e-10,
    );
    close(
        "freqz_fir.phase",
        &values(&s, 4),
        rec("freqz_fir.phase"),
        1e-9,
    );
    let axis = s.workspace().frame(3).unwrap().x_axis;
    assert_eq!(axis.unit, "Hz");
    assert!((axis.step() - 100.0 / 1024.0).abs() < 1e-15);
    frames_match(
        &mut s,
        3,
        &[(
            "freqz(iirfilter(3, [5.0, 20.0], \"band\", 100.0, #{ftype: \"cheby1\", rp: 1.0, output: \"ba\"}), 3, 4, #{worN: 200})",
            "freqz_cheby1_ba.gain",
            1e-10,
        )],
    );
    let axis = s.workspace().frame(4).unwrap().x_axis;
    assert_eq!(axis.unit, "rad/sample");
    assert!((axis.step() - std::f64::consts::PI / 200.0).abs() < 1e-15);
}

#[test]
fn decimate_defaults_to_scipys_iir_and_resample_fft_sets_the_new_step() {
    let (mut s, _dirs) = session("rate");
    // Each call against its recording, and the step of the new rate (the
    // signal is at 0.01 s).
    for (call, name, tol, step) in [
        ("decimate(1, 2, 4)", "decimate_iir_4", 1e-10, 0.04),
        (
            "decimate(1, 2, 5, #{ftype: \"fir\", zero_phase: false})",
            "decimate_fir_5_causal",
            1e-10,
            0.05,
        ),
        (
            "resample_fft(1, 2, 450)",
            "resample_fft_450",
            1e-12,
            0.01 * 600.0 / 450.0,
        ),
        (
            "resample(1, 2, 150.0, #{window: \"hann\"})",
            "resample_poly_hann_3_2",
            1e-12,
            1.0 / 150.0,
        ),
        (
            "resample(1, 2, 25.0, #{padtype: \"mean\"})",
            "resample_poly_mean_1_4",
            1e-12,
            0.04,
        ),
    ] {
        frames_match(&mut s, 2, &[(call, name, tol)]);
        let got = s.workspace().frame(2).unwrap().x_axis.step();
        assert!((got - step).abs() < 1e-15, "{call}: step {got}");
    }
}
