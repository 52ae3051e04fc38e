//! The signal-processing functions against SciPy and NumPy outputs recorded
//! as data in `tests/fixtures/sigproc/` (each file's first lines give the
//! exact call; `make_fixtures.py` there made them). No Python is needed to
//! run these tests.

use filter::Band;
use magic::dsp::{correlate, filter, fit, resample, welch};

mod common;

use common::fixtures::{self, assert_close};

fn fixture(name: &str) -> Vec<f64> {
    fixtures::column(&format!("{name}.txt"))
}

const FS: f64 = 100.0;

#[test]
fn butter_sosfilt_matches_scipy() {
    let x = fixture("x");
    for (name, order, band) in [
        ("sosfilt_low4_5", 4, Band::Low(5.0)),
        ("sosfilt_high3_10", 3, Band::High(10.0)),
        ("sosfilt_band2_2_8", 2, Band::Pass(2.0, 8.0)),
        ("sosfilt_band3_5_20", 3, Band::Pass(5.0, 20.0)),
    ] {
        let sos = filter::butter(order, band, FS).unwrap();
        assert_close(
            name,
            &filter::sosfilt(&sos, &x, None),
            &fixture(name),
            1e-10,
        );
    }
}

#[test]
fn butter_sosfiltfilt_matches_scipy() {
    let x = fixture("x");
    for (name, order, band) in [
        ("sosfiltfilt_low5_4", 5, Band::Low(4.0)),
        ("sosfiltfilt_high2_1", 2, Band::High(1.0)),
        ("sosfiltfilt_band3_5_20", 3, Band::Pass(5.0, 20.0)),
    ] {
        let sos = filter::butter(order, band, FS).unwrap();
        let y = filter::sosfiltfilt(&sos, &x).unwrap();
        assert_close(name, &y, &fixture(name), 1e-10);
    }
}

#[test]
fn lfilter_matches_scipy() {
    let x = fixture("x");
    let y = filter::lfilter(&[0.2, 0.3, -0.1], &[1.0, -0.5, 0.1], &x).unwrap();
    assert_close("lfilter", &y, &fixture("lfilter"), 1e-12);
    let y = filter::lfilter(&[1.0, 2.0], &[2.0, -0.4, 0.3, 0.05], &x).unwrap();
    assert_close("lfilter_a0", &y, &fixture("lfilter_a0"), 1e-12);
}

#[test]
fn welch_csd_and_coherence_match_scipy() {
    let x = fixture("x");
    let y = fixture("y");
    for n in [128, 99] {
        let w = welch::welch(&x, None, FS, n).unwrap();
        assert_close(
            &format!("welch_{n}"),
            &w.pxx,
            &fixture(&format!("welch_{n}")),
            1e-9,
        );
        assert!((w.df - FS / n as f64).abs() < 1e-15);
    }
    let w = welch::welch(&x, Some(&y), FS, 128).unwrap();
    assert_close("welch x", &w.pxx, &fixture("welch_128"), 1e-9);
    assert_close("welch_y_128", &w.pyy, &fixture("welch_y_128"), 1e-9);
    let re: Vec<f64> = w.pxy.iter().map(|c| c.re).collect();
    let im: Vec<f64> = w.pxy.iter().map(|c| c.im).collect();
    assert_close("csd_re", &re, &fixture("csd_re"), 1e-9);
    assert_close("csd_im", &im, &fixture("csd_im"), 1e-9);
    let coh = welch::coherence(&w).unwrap();
    assert_close("coherence_128", &coh, &fixture("coherence_128"), 1e-9);
}

#[test]
fn resample_and_decimate_match_scipy() {
    let x = fixture("x");
    for (name, up, down) in [
        ("resample_poly_3_100", 3, 100),
        ("resample_poly_3_2", 3, 2),
        ("resample_poly_5_1", 5, 1),
    ] {
        let y = resample::resample_poly(&x, up, down).unwrap();
        assert_close(name, &y, &fixture(name), 1e-12);
    }
    for (name, q) in [("decimate_4", 4), ("decimate_10", 10)] {
        assert_close(
            name,
            &resample::decimate(&x, q).unwrap(),
            &fixture(name),
            1e-12,
        );
    }
}

#[test]
fn interpolation_matches_scipy_and_numpy() {
    let x = fixture("x");
    let at: Vec<f64> = (0..500).map(|i| 0.0123 + i as f64 * 0.01191).collect();
    let dx = 1.0 / FS;
    let cubic = resample::interp(&x, 0.0, dx, &at, resample::Interp::Cubic).unwrap();
    assert_close("cubic_spline", &cubic, &fixture("cubic_spline"), 1e-11);
    let linear = resample::interp(&x, 0.0, dx, &at, resample::Interp::Linear).unwrap();
    assert_close("linear_interp", &linear, &fixture("linear_interp"), 1e-12);
}

#[test]
fn fits_match_scipy_and_numpy() {
    let x = fixture("x");
    assert_close(
        "detrend",
        &fit::detrend(&x).unwrap(),
        &fixture("detrend"),
        1e-12,
    );
    let t: Vec<f64> = (0..x.len()).map(|i| i as f64 / FS).collect();
    assert_close(
        "polyfit_3",
        &fit::polyfit(&t, &x, 3).unwrap(),
        &fixture("polyfit_3"),
        1e-9,
    );
}

#[test]
fn xcorr_matches_numpy_correlate() {
    let x = fixture("x");
    let y = fixture("y");
    let c = correlate::xcorr(&x[..150], &y[..200]).unwrap();
    assert_close("correlate_full", &c, &fixture("correlate_full"), 1e-12);
}
