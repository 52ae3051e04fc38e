//! Golden-image tests: each figure kind of the memo, rendered from closed-form
//! synthetic data, compared by decoded pixels with `tests/golden/<name>.png`.
//!
//! On a mismatch the test writes `target/golden/<name>.new.png` and
//! `<name>.diff.png` and prints their paths. `UPDATE_GOLDEN=1 cargo test
//! --test golden` rewrites the goldens (look at them before committing).

use image::RgbImage;
use magic::dsp::spectrum::{power_spectrum, Window};
use magic::plot::{DelayBar, Figure, RefLine, Series};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Pass thresholds, in one place; a golden passes only if both hold.
///
/// Measured with image-compare 0.3.1 `rgb_hybrid_compare` (1.0 = identical)
/// on these four figures at 1000x700:
/// - untouched build: score 1.000000 and 0 changed pixels (output is
///   byte-identical run to run);
/// - one plotted series scaled by 1.01 (`a_one_percent_change_fails`):
///   fig07 0.988839 / 0.553 % of pixels changed, fig19 0.991380 / 0.468 %,
///   fig20 with the rate *signal* x1.01 (PSD x1.0201) 0.998980 / 0.049 %,
///   fig24 0.974094 / 0.924 %.
///
/// A 1% change of a PSD itself is 0.0043 decade on an 8-decade log axis,
/// about 0.3 px: it renders to identical pixels (score 1.000000), so no
/// image threshold can see it; spectra values are checked numerically in
/// `magic::dsp::spectrum`'s tests instead.
///
/// So the thresholds sit far above a 1% change yet leave a little room for
/// anti-aliasing noise from a future plotters or ab_glyph patch release.
const MIN_HYBRID_SCORE: f64 = 0.9999;
/// Largest fraction of pixels allowed to differ at all (0.01 % = 70 pixels).
const MAX_CHANGED_PIXEL_FRACTION: f64 = 0.0001;

// The rig (MAGIC-NOTES §1, §5): arm radius, 3 Hz sampling.
const ARM_RADIUS_M: f64 = 0.7523;
const DT_S: f64 = 1.0 / 3.0;
const DEG: f64 = PI / 180.0;

fn times(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 * DT_S).collect()
}

/// A deterministic stand-in for sensor noise: a sum of incommensurate sines.
fn wobble(t: f64, size: f64) -> f64 {
    size * (0.6 * (2.0 * PI * 0.93 * t).sin() + 0.4 * (2.0 * PI * 1.37 * t + 0.5).sin())
}

/// Fig. 7: vertical acceleration, gyro package, arm ω = 0.740 rad/s.
fn fig07_vertical_acceleration(measured_scale: f64) -> Figure {
    let omega = 0.740;
    let t = times(120);
    let calculated: Vec<f64> = t
        .iter()
        .map(|t| -ARM_RADIUS_M * omega * omega * (omega * t).cos())
        .collect();
    let measured: Vec<f64> = t
        .iter()
        .zip(&calculated)
        .map(|(t, a)| measured_scale * (a + wobble(*t, 0.01)))
        .collect();
    Figure::new("Vertical acceleration, Humphrey gyro package (cf. Fig. 7)")
        .y_label("Vertical acceleration (m/s²)")
        .caption(
            "Measured by the package (triangles) and calculated from the shaft encoders (curve). \
             Arm rotation at 0.12 Hz, table yaw at 0.13 Hz. Synthetic data.",
        )
        .with_series(Series::line("calculated", t.clone(), calculated))
        .with_series(Series::triangles("measured", t, measured))
}

/// Fig. 19: yaw rate on the left, accelerations (dashed) on the right.
fn fig19_rate_and_accelerations(measured_scale: f64) -> Figure {
    let (omega, nu, yaw_amp) = (0.758, 1.06, 22.0 * DEG);
    let t = times(120);
    let yaw = |t: f64| yaw_amp * (nu * t).sin();
    let rate_deg_s: Vec<f64> = t
        .iter()
        .map(|t| yaw_amp * nu * (nu * t).cos() / DEG)
        .collect();
    let measured: Vec<f64> = t
        .iter()
        .zip(&rate_deg_s)
        .map(|(t, r)| measured_scale * (r + wobble(*t, 0.4)))
        .collect();
    let accel = ARM_RADIUS_M * omega * omega;
    let fore_aft: Vec<f64> = t
        .iter()
        .map(|t| -accel * (omega * t).sin() * yaw(*t).cos())
        .collect();
    let vertical: Vec<f64> = t.iter().map(|t| -accel * (omega * t).cos()).collect();
    Figure::new("Yaw rate, Watson rate sensor, during accelerations (cf. Fig. 19)")
        .y_label("Yaw rate (deg/s)")
        .y_right_label("Acceleration (m/s²)")
        .caption(
            "Yaw rate (left scale) from the shaft encoders (solid) and the sensor (triangles); \
             accelerations (dashed, right scale). Arm 0.12 Hz, yaw 0.17 Hz. Synthetic data.",
        )
        .with_series(Series::line("rate, encoders", t.clone(), rate_deg_s))
        .with_series(Series::triangles("rate, sensor", t.clone(), measured))
        .with_series(Series::dashed("fore-aft", t.clone(), fore_aft).on_right())
        .with_series(
            Series::dashed("vertical", t, vertical)
                .on_right()
                .with_color(magic::plot::Rgb(90, 90, 90)),
        )
}

/// Fig. 20: spectra of yaw rate (×1000 below 0.132 Hz) and fore-aft acceleration.
/// `rate_scale` scales the sampled rate signal, so its PSD by `rate_scale²`.
fn fig20_spectra(rate_scale: f64) -> Figure {
    let (omega, nu, yaw_amp) = (0.758, 1.06, 22.0 * DEG);
    let t = times(2048);
    let accel = ARM_RADIUS_M * omega * omega;
    let fore_aft: Vec<f64> = t
        .iter()
        .map(|t| -accel * (omega * t).sin() * (yaw_amp * (nu * t).sin()).cos())
        .collect();
    // The rate sensor leaks well under 1/1000 of the acceleration (memo's conclusion).
    let rate: Vec<f64> = t
        .iter()
        .zip(&fore_aft)
        .map(|(t, a)| rate_scale * (yaw_amp * nu * (nu * t).cos() / DEG + 2e-4 * a))
        .collect();
    let rate_psd = power_spectrum(&rate, DT_S, Window::Hann)
        .and_then(|s| s.scaled_below(0.132, 1000.0))
        .expect("synthetic rate is finite");
    let accel_psd = power_spectrum(&fore_aft, DT_S, Window::Hann).expect("finite");
    Figure::new("Power spectra, Watson rate sensor trial (cf. Fig. 20)")
        .x_label("Frequency (Hz)")
        .x_range(0.0, 0.6)
        .y_label("Yaw-rate PSD ((deg/s)²/Hz)")
        .y_right_label("Fore-aft acceleration PSD ((m/s²)²/Hz)")
        .log_y()
        .log_y_right()
        .caption(
            "The rate-sensor spectrum is scaled 1000 times larger below 0.132 Hz. \
             Hann window, 2048 samples at 3 Hz. Synthetic data.",
        )
        .with_series(Series::line(
            "yaw rate (x1000 below 0.132 Hz)",
            rate_psd.frequency_hz,
            rate_psd.psd,
        ))
        .with_series(
            Series::dashed(
                "fore-aft acceleration",
                accel_psd.frequency_hz,
                accel_psd.psd,
            )
            .on_right(),
        )
}

/// Fig. 24: Schaevitz inclinometer, dashed bounds of true pitch, delay bar.
fn fig24_bounds_and_delay(measured_scale: f64) -> Figure {
    let (arm_hz, pitch_hz, pitch_amp_deg, delay_s, gain) = (0.16, 0.11, 10.0, 0.72, 0.93);
    let omega = 2.0 * PI * arm_hz;
    let nu = 2.0 * PI * pitch_hz;
    let g = 9.8062;
    let t = times(150);
    let expected_at = |t: f64| {
        let fore_aft = -ARM_RADIUS_M * omega * omega * (omega * t).sin();
        pitch_amp_deg * (nu * t).sin() + fore_aft / g / DEG
    };
    let expected: Vec<f64> = t.iter().map(|t| expected_at(*t)).collect();
    let measured: Vec<f64> = t
        .iter()
        .map(|t| measured_scale * gain * expected_at(t - delay_s))
        .collect();
    Figure::new("Pitch, Schaevitz inclinometer (cf. Fig. 24)")
        .y_label("Pitch (deg)")
        .caption(
            "Measured (triangles); expected inclinometer output allowing for fore-aft \
             acceleration (curve); dashed lines bound the true pitch; the bar is the \
             theoretical delay of 0.72 s. Arm 0.16 Hz, pitch 0.11 Hz. Synthetic data.",
        )
        .with_series(Series::line("expected", t.clone(), expected))
        .with_series(Series::triangles("measured", t, measured))
        .with_ref_line(RefLine::labelled(pitch_amp_deg, "true pitch bounds"))
        .with_ref_line(RefLine::new(-pitch_amp_deg))
        .with_bar(DelayBar::new(5.0, delay_s, 14.5, "0.72 s"))
}

// ---- comparison machinery ----

struct Outcome {
    score: f64,
    changed_fraction: f64,
    diff: image::DynamicImage,
}

impl Outcome {
    fn passes(&self) -> bool {
        self.score >= MIN_HYBRID_SCORE && self.changed_fraction <= MAX_CHANGED_PIXEL_FRACTION
    }
}

fn compare(expected: &RgbImage, actual: &RgbImage) -> Result<Outcome, String> {
    if expected.dimensions() != actual.dimensions() {
        return Err(format!(
            "size differs: golden {:?}, rendered {:?}",
            expected.dimensions(),
            actual.dimensions()
        ));
    }
    let similarity =
        image_compare::rgb_hybrid_compare(expected, actual).map_err(|e| e.to_string())?;
    let changed = expected
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .count();
    Ok(Outcome {
        score: similarity.score,
        changed_fraction: changed as f64 / (expected.width() * expected.height()) as f64,
        diff: similarity.image.to_color_map(),
    })
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

fn output_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
    target.join("golden")
}

fn render(figure: &Figure) -> RgbImage {
    let png = figure
        .render_png()
        .unwrap_or_else(|e| panic!("render failed: {e}"));
    image::load_from_memory(&png)
        .expect("own PNG decodes")
        .to_rgb8()
}

fn load_golden(name: &str) -> RgbImage {
    let path = golden_path(name);
    image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "cannot read golden '{}': {e}; run UPDATE_GOLDEN=1 cargo test --test golden",
                path.display()
            )
        })
        .to_rgb8()
}

fn check_golden(name: &str, figure: &Figure) {
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v != "0") {
        let path = golden_path(name);
        figure.save(&path).expect("write golden");
        eprintln!("rewrote {}", path.display());
        return;
    }
    let actual = render(figure);
    let outcome = compare(&load_golden(name), &actual).unwrap_or_else(|e| panic!("{name}: {e}"));
    if !outcome.passes() {
        let dir = output_dir();
        std::fs::create_dir_all(&dir).expect("create target/golden");
        let new = dir.join(format!("{name}.new.png"));
        let diff = dir.join(format!("{name}.diff.png"));
        actual.save(&new).expect("write .new.png");
        outcome.diff.to_rgb8().save(&diff).expect("write .diff.png");
        panic!(
            "{name}: score {:.6} (need >= {MIN_HYBRID_SCORE}), {:.4}% pixels changed \
             (allowed {:.4}%)\n  new:  {}\n  diff: {}\n  accept with UPDATE_GOLDEN=1 cargo test --test golden",
            outcome.score,
            100.0 * outcome.changed_fraction,
            100.0 * MAX_CHANGED_PIXEL_FRACTION,
            new.display(),
            diff.display()
        );
    }
}

#[test]
fn fig07_triangles_over_curve() {
    check_golden(
        "fig07_triangles_over_curve",
        &fig07_vertical_acceleration(1.0),
    );
}

#[test]
fn fig19_dual_axis() {
    check_golden("fig19_dual_axis", &fig19_rate_and_accelerations(1.0));
}

#[test]
fn fig20_log_spectrum() {
    check_golden("fig20_log_spectrum", &fig20_spectra(1.0));
}

#[test]
fn fig24_bounds_and_delay_bar() {
    check_golden("fig24_bounds_and_delay_bar", &fig24_bounds_and_delay(1.0));
}

/// The thresholds must catch a 1% change in one plotted series of every kind.
#[test]
fn a_one_percent_change_fails() {
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        return;
    }
    let cases: [(&str, Figure); 4] = [
        (
            "fig07_triangles_over_curve",
            fig07_vertical_acceleration(1.01),
        ),
        ("fig19_dual_axis", fig19_rate_and_accelerations(1.01)),
        ("fig20_log_spectrum", fig20_spectra(1.01)),
        ("fig24_bounds_and_delay_bar", fig24_bounds_and_delay(1.01)),
    ];
    for (name, figure) in cases {
        let outcome = compare(&load_golden(name), &render(&figure)).expect("same size");
        eprintln!(
            "{name} with one series x1.01: score {:.6}, {:.4}% pixels changed",
            outcome.score,
            100.0 * outcome.changed_fraction
        );
        assert!(!outcome.passes(), "{name}: a 1% change was not detected");
    }
}

#[test]
fn rendering_is_deterministic() {
    let figure = fig19_rate_and_accelerations(1.0);
    assert_eq!(figure.render_png().unwrap(), figure.render_png().unwrap());
    assert_eq!(figure.render_svg().unwrap(), figure.render_svg().unwrap());
}
