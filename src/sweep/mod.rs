//! A Bode sweep on the rig's twin (`magic sweep`): one simulated trial per
//! table frequency, the sensor's gain and phase against its true input, the
//! model's response beside them, `bode.csv` and a Bode figure.
//!
//! Rules kept here:
//! - every input is checked before anything is written: the frequency list
//!   (numbers, positive, within the rig's range, distinct, enough cycles in
//!   the record), the sensor and table, the output folder (never a trial
//!   folder; an earlier sweep's trials only replaced with `overwrite`) and
//!   the memory the parallel trials need;
//! - the measurement compares two channels recorded by the same data system
//!   (the reading and the true input, e.g. an inclinometer's `inc.mg2`
//!   against the table angle `phi.mg2`, both through the 1 Hz Butterworth
//!   and the 3 Hz sampling), so their ratio at the drive frequency is the
//!   sensor's own response, with no filter model in between; each is a
//!   least-squares sine at the known frequency (`dsp::fit::sinefit`);
//! - the model's response comes from one method, [`SweepSensor::model_response`],
//!   so a sensor described another way (a sensor file) plugs in by
//!   implementing [`SweepSensor`];
//! - trials run in parallel (rayon, `jobs`), each written whole under
//!   `out/<name>/` by `rig::Trial::write`; `bode.csv` and the figure are
//!   written (atomically) only when every frequency was measured.
//!
//! The files, each one job: `options.rs` (what a sweep is given, how it
//! fails), `sensor.rs` (what can be swept), `plan.rs` (the checks before
//! anything is written), `measure.rs` (one frequency's gain and phase),
//! `report.rs` (bode.csv, the table, the figure); the flow is here.

mod measure;
mod options;
mod plan;
mod report;
mod sensor;

pub use measure::{measure, BodePoint, PointOutcome, Sweep};
pub use options::{SweepError, SweepOptions, BYTES_PER_POINT, MIN_CYCLES};
pub use plan::{check, default_frequencies, parse_frequencies, trial_name};
pub use report::{bode_csv, bode_data, table_text, write_outputs, CSV_HEADER};
pub use sensor::{
    data_system_signal, oscillator_response, FileSensor, MemoSensor, Signal, SweepSensor,
};

use rayon::prelude::*;
use std::path::Path;

/// Runs the sweep: checks, takes the output folder's lock, simulates and
/// writes one trial per frequency in parallel, measures each, then writes
/// `bode.csv` and `bode.png`. `on_done` is called as each trial ends.
pub fn run(
    sensor: &dyn SweepSensor,
    options: &SweepOptions,
    on_done: &(dyn Fn(&PointOutcome) + Sync),
) -> Result<Sweep, SweepError> {
    let dirs = check(sensor, options)?;
    let _lock = crate::batch::lock_out_dir(&options.out_dir)?;
    crate::batch::remove_stale_temporaries(&options.out_dir);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()?;
    let outcomes: Vec<PointOutcome> = pool.install(|| {
        options
            .frequencies_hz
            .par_iter()
            .zip(dirs.par_iter())
            .map(|(&f, dir)| {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    one_trial(sensor, options, f, dir)
                }))
                .unwrap_or_else(|_| {
                    Err("internal error (a bug in magic): the trial panicked".to_string())
                });
                let outcome = PointOutcome {
                    freq_hz: f,
                    dir: dir.clone(),
                    result,
                };
                on_done(&outcome);
                outcome
            })
            .collect()
    });
    let failed: Vec<String> = outcomes
        .iter()
        .filter_map(|o| {
            o.result
                .as_ref()
                .err()
                .map(|e| format!("  {} Hz ({}): {e}", o.freq_hz, o.dir.display()))
        })
        .collect();
    if !failed.is_empty() {
        return Err(SweepError::Incomplete {
            failures: failed,
            total: outcomes.len(),
        });
    }
    let sweep = Sweep {
        label: sensor.label(),
        model_label: sensor.model_label(),
        points: outcomes
            .iter()
            .filter_map(|o| o.result.clone().ok())
            .collect(),
        nyquist_hz: crate::memo::SAMPLE_HZ / 2.0,
        trials: dirs,
    };
    write_outputs(sensor, &sweep, &options.out_dir)?;
    Ok(sweep)
}

fn one_trial(
    sensor: &dyn SweepSensor,
    options: &SweepOptions,
    f: f64,
    dir: &Path,
) -> Result<BodePoint, String> {
    options
        .budget
        .check_time()
        .map_err(|e| format!("the sweep stopped: {e}"))?;
    let trial = sensor.simulate(f, options)?;
    trial
        .write(dir, options.overwrite)
        .map_err(|e| format!("{e}"))?;
    let (reading, input) = sensor.signals(&trial)?;
    measure(&reading, &input, f, sensor.model_response(f))
}

#[cfg(test)]
mod tests {
    use super::measure::wrap_deg;
    use super::*;
    use crate::dsp::oscillator::Oscillator;
    use rustfft::num_complex::Complex;
    use std::f64::consts::PI;

    #[test]
    fn frequency_lists_parse_or_say_which_item_is_wrong() {
        assert_eq!(
            parse_frequencies("0.05, 0.1,0.2").unwrap(),
            [0.05, 0.1, 0.2]
        );
        let e = parse_frequencies("0.05,abc").unwrap_err();
        assert!(
            e.contains("item 2") && e.contains("'abc' is not a number"),
            "{e}"
        );
        assert!(parse_frequencies("").unwrap_err().contains("empty"));
        assert!(parse_frequencies("0.1,,0.2")
            .unwrap_err()
            .contains("item 2 is empty"));
        assert!(parse_frequencies("nan").is_err());
    }

    #[test]
    fn default_frequencies_are_log_spaced_in_the_rigs_range() {
        let f = default_frequencies();
        assert_eq!(f.len(), 10);
        assert_eq!(f[0], 0.02);
        assert_eq!(*f.last().unwrap(), 1.4);
        for w in f.windows(2) {
            let ratio = w[1] / w[0];
            assert!((ratio - 70f64.powf(1.0 / 9.0)).abs() < 0.02, "{w:?}");
        }
        let names: Vec<String> = f.iter().map(|&f| trial_name(f)).collect();
        assert_eq!(names[0], "f0.020");
        assert_eq!(names[1], "f0.0321");
    }

    #[test]
    fn measure_recovers_a_known_gain_and_lag() {
        // Input 20 sin(2πft) + 3, reading 0.7·20 sin(2πf(t − 0.4 s)) − 1,
        // sampled at 3 Hz from t = 5 s.
        let f = 0.2;
        let sig = |gain: f64, lag: f64, offset: f64| Signal {
            values: (0..600)
                .map(|i| {
                    let t = 5.0 + i as f64 / 3.0;
                    offset + gain * 20.0 * (2.0 * PI * f * (t - lag)).sin()
                })
                .collect(),
            sample_hz: 3.0,
            start_s: 5.0,
        };
        let p = measure(
            &sig(0.7, 0.4, -1.0),
            &sig(1.0, 0.0, 3.0),
            f,
            Complex::new(1.0, 0.0),
        )
        .unwrap();
        assert!((p.gain - 0.7).abs() < 1e-9, "{p:?}");
        assert!((p.delay_s - 0.4).abs() < 1e-9, "{p:?}");
        assert!((p.phase_deg + 360.0 * f * 0.4).abs() < 1e-7, "{p:?}");
        let flat = Signal {
            values: vec![1.0; 600],
            sample_hz: 3.0,
            start_s: 0.0,
        };
        let e = measure(&sig(1.0, 0.0, 0.0), &flat, f, Complex::new(1.0, 0.0)).unwrap_err();
        assert!(e.contains("no motion"), "{e}");
    }

    #[test]
    fn the_response_agrees_with_the_oscillators_own_eqs_12_and_13() {
        for osc in [
            Oscillator::from_ratio(3.2, 0.3),
            Oscillator {
                natural_rad_s: PI,
                decay_per_s: 3.6,
            },
        ] {
            for f in [0.01, 0.11, 0.5, 1.4, 4.0] {
                let h = oscillator_response(&osc, f);
                assert!((h.norm() - osc.gain(f)).abs() < 1e-12);
                assert!((-h.arg() / (2.0 * PI * f) - osc.delay_s(f)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn the_bode_figure_plots_the_measured_table_and_the_memos_table_1() {
        let sensor =
            MemoSensor::new(crate::rig::SensorKind::Schinc, crate::rig::TableKind::Vert).unwrap();
        let points: Vec<BodePoint> = [(0.11, 0.95, -30.0), (0.21, 0.86, -52.0), (0.31, 0.8, -70.0)]
            .iter()
            .map(|&(f, g, ph): &(f64, f64, f64)| BodePoint {
                freq_hz: f,
                gain: g,
                phase_deg: ph,
                delay_s: -ph.to_radians() / (2.0 * PI * f),
                model: sensor.model_response(f),
            })
            .collect();
        let sweep = Sweep {
            label: sensor.label(),
            model_label: sensor.model_label(),
            points: points.clone(),
            nyquist_hz: 1.5,
            trials: vec![],
        };
        let d = bode_data(&sensor, &sweep);
        // The plotted points are bode.csv's rows, the delay in ms.
        assert_eq!(d.measured_hz, [0.11, 0.21, 0.31]);
        assert_eq!(d.measured_gain, [0.95, 0.86, 0.8]);
        assert_eq!(d.measured_phase_deg, [-30.0, -52.0, -70.0]);
        for (ms, p) in d.measured_delay_ms.iter().zip(&points) {
            assert_eq!(*ms, p.delay_s * 1e3);
        }
        // 30° at 0.11 Hz is 757.6 ms.
        assert!((d.measured_delay_ms[0] - 30.0 / 360.0 / 0.11 * 1e3).abs() < 1e-9);
        for ((f, ms), h) in d
            .model_hz
            .iter()
            .zip(&d.model_delay_ms)
            .zip(&d.model_phase_deg)
        {
            assert!((ms + h.to_radians() / (2.0 * PI * f) * 1e3).abs() < 1e-9);
        }
        // The memo's Table 1: calculated gains and delays, observed gains.
        assert_eq!(d.references.len(), 2);
        assert_eq!(d.references[0].hz, [0.11, 0.21, 0.31]);
        assert_eq!(d.references[0].gain, [0.93, 0.79, 0.66]);
        assert_eq!(d.references[0].delay_ms, [720.0, 670.0, 610.0]);
        assert_eq!(d.references[1].gain, [0.94, 0.87, 0.79]);
        assert!(d.references[1].delay_ms.is_empty());
        let panels = d.panels();
        assert_eq!(panels.len(), 3);
        assert_eq!(panels[2].series[1].y, d.measured_delay_ms);
        assert_eq!(panels[2].series[2].y, [720.0, 670.0, 610.0]);
        assert_eq!(panels[0].series[3].y, [0.94, 0.87, 0.79]);
        // Another sensor has no table to overlay.
        let humino =
            MemoSensor::new(crate::rig::SensorKind::Humino, crate::rig::TableKind::Vert).unwrap();
        assert!(bode_data(&humino, &sweep).references.is_empty());
    }

    #[test]
    fn phases_wrap_into_the_half_open_circle() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(-30.0), -30.0);
    }
}
