//! One channel's measurements from the trials: per table trial, the
//! reading's complex gain against what the encoders say it should read, at
//! the harmonic of the drive its input carries most (`BodeMeasure`), or,
//! when its own input is not excited, the pickup of the excited
//! perpendicular input (`PickupMeasure`, the misalignment); per trial, the
//! reading's mean offset (the bias); per static record, the residual for
//! the Allan deviation.

use super::options::CharacteriseError;
use crate::reference::lsq::LsqFit;
use crate::reference::model::{expected, harmonic_fit, sensed, sensed_vector, CaseState, RigModel};
use crate::reference::recording::{Recording, Series};
use crate::rig::channel::ChannelDef;
use crate::rig::sensor_file::column;
use crate::rig::TableKind;
use nalgebra::Vector3;
use rustfft::num_complex::Complex64;

/// Harmonics fitted to a reading at once (so none leaks into another).
const HARMONICS: usize = 3;
/// An input is excited when its amplitude is this many times the reading's
/// noise on one amplitude (the gain then resolved to 5 %).
pub const MIN_SNR: f64 = 20.0;

/// A gain measured on one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeMeasure {
    pub trial: String,
    pub table: TableKind,
    /// The frequency measured at: harmonic × the drive's.
    pub freq_hz: f64,
    pub harmonic: usize,
    /// Reading over expected reading.
    pub gain: Complex64,
    /// Standard error of each of the gain's two components.
    pub sigma: f64,
    /// The input's amplitude at that frequency, reading units.
    pub input_amplitude: f64,
}

/// The pickup of a perpendicular input on one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct PickupMeasure {
    pub trial: String,
    pub table: TableKind,
    pub freq_hz: f64,
    /// The excited direction, case FRD, unit.
    pub direction: Vector3<f64>,
    pub gain: Complex64,
    pub sigma: f64,
}

/// A trial's mean reading against its mean expected reading.
#[derive(Debug, Clone, PartialEq)]
pub struct OffsetMeasure {
    pub trial: String,
    pub reading_mean: f64,
    pub reading_mean_sigma: f64,
    pub input_mean: f64,
}

/// Everything one trial says about one channel.
#[derive(Debug, Clone, Default)]
pub struct TrialMeasures {
    pub bode: Option<BodeMeasure>,
    pub pickup: Option<PickupMeasure>,
    pub offset: Option<OffsetMeasure>,
    /// For a static record: the reading less its mean, and its rate.
    pub residual: Option<(Vec<f64>, f64)>,
    /// Why the trial says nothing of the gain (for messages).
    pub unexcited: Option<String>,
}

fn phasor(fit: &LsqFit, k: usize) -> (Complex64, f64) {
    // a cos + b sin = A sin(ωt + φ) with A e^{iφ} = b + i a.
    let (ia, ib) = (1 + 2 * (k - 1), 2 + 2 * (k - 1));
    let p = Complex64::new(fit.coef[ib], fit.coef[ia]);
    let var = fit.cov[ia][ia] + fit.cov[ib][ib];
    (p, (var / 2.0).sqrt())
}

/// Measures `ch` (with its nominal sense `axis` on this table) on one trial.
pub fn measure(
    rec: &Recording,
    model: &RigModel,
    ch: &ChannelDef,
    nominal: &ChannelDef,
    states: Option<&[CaseState]>,
) -> Result<TrialMeasures, CharacteriseError> {
    let series = rec.channels.get(&ch.name).ok_or_else(|| {
        CharacteriseError::Trial(format!("{}: no recording of channel {}", rec.name, ch.name))
    })?;
    let axis = nominal.axis[column(rec.table)];
    let eval = |value: &dyn Fn(&CaseState) -> f64| -> Result<Vec<f64>, CharacteriseError> {
        match states {
            Some(s) if !series.filtered && s.len() == series.values.len() => {
                Ok(s.iter().map(value).collect())
            }
            _ => Ok(expected(model, rec, series, value)?),
        }
    };
    let mut out = TrialMeasures::default();
    let n = series.values.len() as f64;
    let mean = series.values.iter().sum::<f64>() / n;
    if rec.table_hz == 0.0 {
        let x0 = sensed(nominal, &axis, &model.state(0.0));
        let residual: Vec<f64> = series.values.iter().map(|v| v - mean).collect();
        let sd = (residual.iter().map(|r| r * r).sum::<f64>() / (n - 1.0)).sqrt();
        out.offset = Some(OffsetMeasure {
            trial: rec.name.clone(),
            reading_mean: mean,
            reading_mean_sigma: sd / n.sqrt(),
            input_mean: x0,
        });
        out.residual = Some((residual, series.rate_hz));
        return Ok(out);
    }
    let f = rec.table_hz;
    let x = eval(&|s| sensed(nominal, &axis, s))?;
    let fit_r = harmonic_fit(series, &series.values, f, HARMONICS).ok_or_else(|| {
        CharacteriseError::Trial(format!(
            "{}: channel {} cannot be fitted",
            rec.name, ch.name
        ))
    })?;
    let fit_x = harmonic_fit(series, &x, f, HARMONICS).ok_or_else(|| {
        CharacteriseError::Trial(format!(
            "{}: channel {}'s input cannot be fitted",
            rec.name, ch.name
        ))
    })?;
    out.offset = Some(OffsetMeasure {
        trial: rec.name.clone(),
        reading_mean: fit_r.coef[0],
        reading_mean_sigma: fit_r.cov[0][0].sqrt(),
        input_mean: fit_x.coef[0],
    });
    let h = if phasor(&fit_x, 2).0.norm() > phasor(&fit_x, 1).0.norm() {
        2
    } else {
        1
    };
    let (px, _) = phasor(&fit_x, h);
    let (pr, sr) = phasor(&fit_r, h);
    // The encoders' error on the input (φ's fundamental, h times over at
    // the h-th harmonic) adds to the reading's.
    let rel = h as f64 * model.table_angle().relative_error;
    if px.norm() >= MIN_SNR * sr && px.norm() > 0.0 {
        let gain = pr / px;
        out.bode = Some(BodeMeasure {
            trial: rec.name.clone(),
            table: rec.table,
            freq_hz: h as f64 * f,
            harmonic: h,
            gain,
            sigma: ((sr / px.norm()).powi(2) + (rel * gain.norm()).powi(2)).sqrt(),
            input_amplitude: px.norm(),
        });
        return Ok(out);
    }
    out.unexcited = Some(format!(
        "{} (table {}, {f} Hz): its input's amplitude {:.3e} is under {MIN_SNR}× the reading's noise {:.3e}",
        rec.name,
        rec.table.name(),
        px.norm(),
        sr
    ));
    // Not excited itself: how much of the excited perpendicular input it
    // reads (only a force or a rate channel has a direction to tilt).
    if sensed_vector(nominal, &model.state(0.0)).is_none() {
        return Ok(out);
    }
    let comps: Vec<Vec<f64>> = (0..3)
        .map(|i| eval(&|s| sensed_vector(nominal, s).expect("a vector")[i]))
        .collect::<Result<_, _>>()?;
    let ph: Vec<Complex64> = comps
        .iter()
        .map(|c| harmonic_fit(series, c, f, HARMONICS).map(|fit| phasor(&fit, 1).0))
        .collect::<Option<_>>()
        .ok_or_else(|| {
            CharacteriseError::Trial(format!("{}: the inputs cannot be fitted", rec.name))
        })?;
    let pv = Vector3::new(ph[0], ph[1], ph[2]);
    let along = pv[0] * axis[0] + pv[1] * axis[1] + pv[2] * axis[2];
    let perp: Vec<Complex64> = (0..3).map(|i| pv[i] - along * axis[i]).collect();
    let big = (0..3)
        .max_by(|&a, &b| perp[a].norm().total_cmp(&perp[b].norm()))
        .expect("3");
    if perp[big].norm() == 0.0 {
        return Ok(out);
    }
    let reference = perp[big] / perp[big].norm();
    let mut dir = Vector3::new(
        (perp[0] * reference.conj()).re,
        (perp[1] * reference.conj()).re,
        (perp[2] * reference.conj()).re,
    );
    dir /= dir.norm();
    // Snap a direction within 1e-6 of an axis onto it, so the sheet names it.
    for i in 0..3 {
        if (dir[i].abs() - 1.0).abs() < 1e-6 {
            dir = Vector3::zeros();
            dir[i] = if perp[i].re * reference.re + perp[i].im * reference.im >= 0.0 {
                1.0
            } else {
                -1.0
            };
        }
    }
    let xe = eval(&|s| sensed_vector(nominal, s).expect("a vector").dot(&dir))?;
    let fit_e = harmonic_fit(series, &xe, f, HARMONICS).ok_or_else(|| {
        CharacteriseError::Trial(format!("{}: the inputs cannot be fitted", rec.name))
    })?;
    let (pe, _) = phasor(&fit_e, 1);
    let (pr1, sr1) = phasor(&fit_r, 1);
    if pe.norm() >= MIN_SNR * sr1 {
        out.pickup = Some(PickupMeasure {
            trial: rec.name.clone(),
            table: rec.table,
            freq_hz: f,
            direction: dir,
            gain: pr1 / pe,
            sigma: ((sr1 / pe.norm()).powi(2)
                + (model.table_angle().relative_error * (pr1 / pe).norm()).powi(2))
            .sqrt(),
        });
    }
    Ok(out)
}

/// The states at a logger's instants, shared by its channels.
pub fn logger_states(model: &RigModel, series: &Series) -> Vec<CaseState> {
    (0..series.values.len())
        .map(|k| model.state(series.time(k)))
        .collect()
}
