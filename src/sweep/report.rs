//! A finished sweep's outputs: `bode.csv`, the table `magic sweep` prints
//! and the Bode figure, written whole or not at all.

use super::measure::{BodePoint, Sweep};
use super::sensor::SweepSensor;
use rustfft::num_complex::Complex;
use std::fmt::Write as _;
use std::path::Path;

/// Points on the model's curve in the figure.
const MODEL_CURVE_POINTS: usize = 241;

/// The columns of `bode.csv`.
pub const CSV_HEADER: &str =
    "freq_hz,gain,phase_deg,delay_s,model_gain,model_phase_deg,model_delay_s";

/// `bode.csv`: one row per frequency, in the order given.
pub fn bode_csv(points: &[BodePoint]) -> String {
    let mut out = format!("{CSV_HEADER}\n");
    for p in points {
        let _ = writeln!(
            out,
            "{},{:.6},{:.4},{:.5},{:.6},{:.4},{:.5}",
            p.freq_hz,
            p.gain,
            p.phase_deg,
            p.delay_s,
            p.model_gain(),
            p.model_phase_deg(),
            p.model_delay_s()
        );
    }
    out
}

/// The table `magic sweep` prints.
pub fn table_text(sweep: &Sweep) -> String {
    let mut out = format!("{}\n{}\n", sweep.label, sweep.model_label);
    let _ = writeln!(
        out,
        "{:>8} {:>8} {:>10} {:>9} {:>10} {:>11} {:>13}",
        "freq_hz", "gain", "phase_deg", "delay_s", "model_gain", "model_phase", "model_delay_s"
    );
    for p in &sweep.points {
        let _ = writeln!(
            out,
            "{:>8} {:>8.4} {:>10.2} {:>9.4} {:>10.4} {:>11.2} {:>13.4}",
            p.freq_hz,
            p.gain,
            p.phase_deg,
            p.delay_s,
            p.model_gain(),
            p.model_phase_deg(),
            p.model_delay_s()
        );
    }
    out
}

/// The Bode figure's data: the points (gain, phase and delay, the delay in
/// ms as bode.csv's `delay_s` × 1000), the sensor's reference points (the
/// memo's Table 1 for the Schaevitz), and the model drawn from half the
/// lowest frequency to twice the highest, or on to 1.5 × a resonance within
/// a decade of the points (the Humphrey's 3.2 Hz), with the Nyquist
/// frequency marked when the curve passes it.
pub fn bode_data(sensor: &dyn SweepSensor, sweep: &Sweep) -> crate::plot::BodeData {
    let fs: Vec<f64> = sweep.points.iter().map(|p| p.freq_hz).collect();
    let lo = fs.iter().copied().fold(f64::INFINITY, f64::min) / 2.0;
    let mut hi = fs.iter().copied().fold(0.0, f64::max) * 2.0;
    if let Some(r) = sensor.resonance_hz() {
        if r < 10.0 * hi {
            hi = hi.max(1.5 * r);
        }
    }
    let model_hz: Vec<f64> = (0..MODEL_CURVE_POINTS)
        .map(|i| lo * (hi / lo).powf(i as f64 / (MODEL_CURVE_POINTS - 1) as f64))
        .collect();
    let model: Vec<Complex<f64>> = model_hz.iter().map(|&f| sensor.model_response(f)).collect();
    let marker = (hi > sweep.nyquist_hz).then(|| {
        (
            sweep.nyquist_hz,
            format!(
                "Nyquist frequency of the {} Hz sampling: no point can be measured beyond it",
                2.0 * sweep.nyquist_hz
            ),
        )
    });
    let references = sensor.references();
    crate::plot::BodeData {
        title: format!("Bode sweep: {}", sweep.label),
        caption: format!(
            "{} table frequencies, one simulated trial each; gain and phase from sine fits at the drive frequency, delay = −phase/(2πf).{}",
            fs.len(),
            if references.is_empty() {
                ""
            } else {
                " Dots: the memo's values, not measured here."
            }
        ),
        measured_label: "measured (sine fits)".into(),
        measured_gain: sweep.points.iter().map(|p| p.gain).collect(),
        measured_phase_deg: sweep.points.iter().map(|p| p.phase_deg).collect(),
        measured_hz: fs,
        model_label: sweep.model_label.clone(),
        model_gain: model.iter().map(|h| h.norm()).collect(),
        model_phase_deg: model.iter().map(|h| h.arg().to_degrees()).collect(),
        measured_delay_ms: sweep.points.iter().map(|p| p.delay_s * 1e3).collect(),
        model_delay_ms: model
            .iter()
            .zip(&model_hz)
            .map(|(h, f)| -h.arg() / (2.0 * std::f64::consts::PI * f) * 1e3 + 0.0)
            .collect(),
        model_hz,
        marker,
        references,
    }
}

/// Writes `bode.csv` and `bode.png` into `out_dir`, each whole or not at all.
pub fn write_outputs(
    sensor: &dyn SweepSensor,
    sweep: &Sweep,
    out_dir: &Path,
) -> Result<(), String> {
    let png = out_dir.join("bode.png");
    bode_data(sensor, sweep)
        .save(&png)
        .map_err(|e| format!("the Bode figure '{}': {e}", png.display()))?;
    crate::io::atomic::write(
        &out_dir.join("bode.csv"),
        bode_csv(&sweep.points).as_bytes(),
    )
    .map_err(|e| format!("{e}"))?;
    Ok(())
}
