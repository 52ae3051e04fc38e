//! The data system and the trial folder: the filter's measured delay and
//! gain, byte-identical reproducibility, refusal to overwrite a recording,
//! the Schaevitz inclinometer's gain and delay (Eqs. 12 and 13), and the
//! calibrations recovering physical units.

mod common;

use magic::dsp::butterworth::{butterworth_phase_delay, low_pass};
use magic::dsp::sine_fit::fit_sine;
use magic::rig::calibration::{self, Calibration};
use magic::rig::sensors::sensor_dynamics;
use magic::rig::{simulate, simulate_in_memory, RigError, SensorKind, TableKind, TrialSpec};
use std::f64::consts::PI;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    common::scratch_path("rig", name)
}

/// Phase lag of `output` behind `input` at `f_hz`, as a time (s).
fn measured_delay(
    input: &[f64],
    output: &[f64],
    sample_hz: f64,
    start_s: f64,
    f_hz: f64,
) -> (f64, f64) {
    let fin = fit_sine(input, sample_hz, start_s, f_hz).unwrap();
    let fout = fit_sine(output, sample_hz, start_s, f_hz).unwrap();
    let lag = (fin.phase_rad - fout.phase_rad).rem_euclid(2.0 * PI);
    (lag / (2.0 * PI * f_hz), fout.amplitude / fin.amplitude)
}

#[test]
fn filter_delay_and_corner_gain() {
    let sample_hz = 300.0;
    for &f_hz in &[0.05, 0.1, 0.2, 0.4, 0.7] {
        // Ten periods after a 20 s settling time.
        let settle = (20.0 * sample_hz) as usize;
        let n = settle + (10.0 / f_hz * sample_hz) as usize;
        let input: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * f_hz * i as f64 / sample_hz).sin())
            .collect();
        let output = low_pass(6, 1.0, sample_hz, &input).unwrap();
        let (delay, gain) = measured_delay(
            &input[settle..],
            &output[settle..],
            sample_hz,
            settle as f64 / sample_hz,
            f_hz,
        );
        let analytic = butterworth_phase_delay(6, 1.0, f_hz);
        eprintln!("{f_hz} Hz: measured {delay:.5} s, analytic {analytic:.5} s, gain {gain:.5}");
        assert!((0.61..0.67).contains(&delay), "{f_hz} Hz: {delay}");
        // Measured: within 3e-5 s of the analytic delay, and the gain within
        // 1e-5 of the Butterworth magnitude 1/sqrt(1 + f^12); bounds at
        // about three and ten times that (a sine fit over ten periods).
        assert!(
            (delay - analytic).abs() < 1e-4,
            "{f_hz} Hz: {delay} vs {analytic}"
        );
        let magnitude = 1.0 / (1.0 + f_hz.powi(12)).sqrt();
        assert!(
            (gain - magnitude).abs() < 1e-4,
            "{f_hz} Hz: {gain} vs {magnitude}"
        );
    }
    let n = 30 * 300;
    let input: Vec<f64> = (0..n)
        .map(|i| (2.0 * PI * i as f64 / sample_hz).sin())
        .collect();
    let output = low_pass(6, 1.0, sample_hz, &input).unwrap();
    let (_, gain) = measured_delay(&input[6000..], &output[6000..], sample_hz, 20.0, 1.0);
    // Measured 0.707107: the corner's 1/sqrt(2) to six figures.
    assert!(
        (gain - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-4,
        "gain at 1 Hz {gain}"
    );
}

fn small_spec(sensor: SensorKind, table: TableKind, seed: u64) -> TrialSpec {
    let mut spec = TrialSpec::new(sensor, table, 0.12, 0.16);
    spec.points = 300;
    spec.seed = seed;
    spec
}

#[test]
fn same_seed_same_bytes_and_recordings_are_never_overwritten_silently() {
    let (one, two) = (temp_dir("bytes-1"), temp_dir("bytes-2"));
    let spec = small_spec(SensorKind::Gyro, TableKind::Vert, 42);
    let summary = simulate(&spec, &one, false).unwrap();
    simulate(&spec, &two, false).unwrap();
    let expected = [
        "roti.mg2",
        "phi.mg2",
        "pit.mg2",
        "roll.mg2",
        "faac.mg2",
        "laac.mg2",
        "vacc.mg2",
        "limfr",
        "trial.toml",
        "truth.csv",
    ];
    assert_eq!(summary.files, expected.map(String::from).to_vec());
    let mut listed: Vec<String> = std::fs::read_dir(&one)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    // The trial's files and the manifest listing them (issue 20, item 7).
    let mut wanted = expected.map(String::from).to_vec();
    wanted.push(".magic-manifest".into());
    wanted.sort();
    assert_eq!(listed, wanted, "nothing else is written");
    for file in expected {
        assert_eq!(
            std::fs::read(one.join(file)).unwrap(),
            std::fs::read(two.join(file)).unwrap(),
            "{file}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(one.join("limfr")).unwrap().trim(),
        "4092"
    );
    assert_eq!(std::fs::read(one.join("roti.mg2")).unwrap().len(), 600);

    let other = small_spec(SensorKind::Gyro, TableKind::Vert, 43);
    let err = simulate(&other, &one, false).unwrap_err();
    assert!(matches!(err, RigError::WouldOverwrite { .. }), "{err}");
    assert_eq!(
        std::fs::read(one.join("pit.mg2")).unwrap(),
        std::fs::read(two.join("pit.mg2")).unwrap()
    );
    // Told to overwrite: the old recording (including stale channels) is replaced.
    let watson = small_spec(SensorKind::Watson, TableKind::Horiz, 43);
    simulate(&watson, &one, true).unwrap();
    assert!(!one.join("pit.mg2").exists() && one.join("rate.mg2").exists());
    assert_ne!(
        std::fs::read(one.join("roti.mg2")).unwrap(),
        std::fs::read(two.join("roti.mg2")).unwrap()
    );
    std::fs::remove_dir_all(&one).unwrap();
    std::fs::remove_dir_all(&two).unwrap();
}

#[test]
fn schaevitz_constants_give_the_memos_table() {
    let osc = sensor_dynamics(SensorKind::Schinc).unwrap();
    let table = [(0.11, 0.93, 0.72), (0.21, 0.79, 0.67), (0.31, 0.66, 0.61)];
    for (f_hz, gain, delay) in table {
        assert!(
            (osc.gain(f_hz) - gain).abs() < 0.02,
            "G({f_hz}) = {}",
            osc.gain(f_hz)
        );
        assert!(
            (osc.delay_s(f_hz) - delay).abs() < 0.03,
            "τ({f_hz}) = {}",
            osc.delay_s(f_hz)
        );
    }
}

fn decode(counts: &[i16], cal: Calibration) -> Vec<f64> {
    counts.iter().map(|&d| cal.to_value(d as f64)).collect()
}

#[test]
fn simulated_schaevitz_follows_eqs_12_and_13() {
    let osc = sensor_dynamics(SensorKind::Schinc).unwrap();
    for &f_hz in &[0.11, 0.21, 0.31] {
        // Arm still, table pitching: the inclinometer sees pitch alone.
        let mut spec = TrialSpec::new(SensorKind::Schinc, TableKind::Vert, 0.0, f_hz);
        spec.points = 320;
        let trial = simulate_in_memory(&spec).unwrap();
        let pitch = decode(
            trial.channel("phi.mg2").unwrap(),
            calibration::table_angle(SensorKind::Schinc),
        );
        let inc = decode(trial.channel("inc.mg2").unwrap(), calibration::SCHINC_ANGLE);
        // Both channels pass the same filter, so their ratio is the sensor's.
        let (delay, gain) = measured_delay(&pitch, &inc, 3.0, 0.0, f_hz);
        eprintln!(
            "{f_hz} Hz: gain {gain:.4} (Eq. 12 {:.4}), delay {delay:.4} s (Eq. 13 {:.4})",
            osc.gain(f_hz),
            osc.delay_s(f_hz)
        );
        // Measured on these 320-point trials: at most 2e-4 in gain and
        // 3e-4 s in delay (the noise and quantisation); bounds five times.
        assert!(
            (gain - osc.gain(f_hz)).abs() < 1e-3,
            "{f_hz} Hz: gain {gain}"
        );
        assert!(
            (delay - osc.delay_s(f_hz)).abs() < 1.5e-3,
            "{f_hz} Hz: delay {delay}"
        );
    }
}

/// Truth delayed by the filter (cubic interpolation at t − delay).
fn delayed(truth: &[f64], delay_s: f64) -> Vec<f64> {
    magic::dsp::delay::fractional_delay(truth, delay_s * 3.0).unwrap()
}

fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    (a[10..n]
        .iter()
        .zip(&b[10..n])
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        / (n - 10) as f64)
        .sqrt()
}

fn remove_mean(v: &[f64]) -> Vec<f64> {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| x - mean).collect()
}

#[test]
fn macro_calibrations_recover_physical_units() {
    // Gyro package, yawing table: readrig's faac and vacc against the truth
    // (level frame), both over the filter's ~0.62 s delay.
    let mut spec = small_spec(SensorKind::Gyro, TableKind::Horiz, 5);
    spec.noise_scale = 0.0;
    let trial = simulate_in_memory(&spec).unwrap();
    let delay = butterworth_phase_delay(6, 1.0, 0.14);
    let fore = remove_mean(&decode(
        trial.channel("faac.mg2").unwrap(),
        calibration::GYRO_FORE,
    ));
    let truth_fore: Vec<f64> = trial.truth.iter().map(|r| r.level_fore_m_s2).collect();
    let err = rms_difference(&fore, &remove_mean(&delayed(&truth_fore, delay)));
    assert!(err < 0.01, "fore-aft rms error {err} m/s²");
    let vert = decode(trial.channel("vacc.mg2").unwrap(), calibration::GYRO_VERT);
    let truth_vert: Vec<f64> = trial.truth.iter().map(|r| r.level_vert_m_s2).collect();
    let err = rms_difference(&vert, &delayed(&truth_vert, delay));
    assert!(
        err < 0.05,
        "vertical rms error {err} m/s² (platform tilt 0.2° costs 6e-5 g)"
    );
    // Watson: the macro reads the true rate × 3/3.18.
    let mut spec = small_spec(SensorKind::Watson, TableKind::Horiz, 6);
    spec.noise_scale = 0.0;
    let trial = simulate_in_memory(&spec).unwrap();
    let rate = decode(trial.channel("rate.mg2").unwrap(), calibration::WATSON_RATE);
    let truth_rate: Vec<f64> = trial
        .truth
        .iter()
        .map(|r| r.yaw_rate_deg_s * 3.0 / 3.18)
        .collect();
    let err = rms_difference(&rate, &delayed(&truth_rate, delay));
    assert!(err < 0.05, "rate rms error {err} deg/s");
}

/// The programme's fields are declared once (`rig::spec::with_programme!`)
/// for the three specs of the flow; the flow carries them unchanged and
/// trial.toml's `[spec]` keeps its keys and their order.
#[test]
fn the_three_specs_share_one_programme_and_the_spec_table_keeps_its_keys() {
    use magic::rig::engine::SensorTrialSpec;
    use magic::rig::{RecordedSpec, SensorDef};
    let mut spec = TrialSpec::new(SensorKind::Schinc, TableKind::Vert, 0.1, 0.2);
    spec.amplitude_deg = 12.5;
    spec.points = 600;
    spec.seed = 7;
    spec.noise_scale = 0.5;
    let sensor = SensorTrialSpec::from_spec(&spec);
    assert_eq!(sensor.programme(), spec.programme());
    let recorded = RecordedSpec::from(&sensor);
    assert_eq!(recorded.programme(), spec.programme());
    let text = toml::to_string(&recorded).unwrap();
    assert_eq!(
        text,
        "sensor = \"schinc\"\ntable = \"vert\"\narm_hz = 0.1\ntable_hz = 0.2\n\
         amplitude_deg = 12.5\npoints = 600\nseed = 7\nnoise_scale = 0.5\n"
    );
    assert_eq!(toml::from_str::<RecordedSpec>(&text).unwrap(), recorded);

    // A sensor file's and a static trial's keys follow the programme's.
    let mut at_rest =
        SensorTrialSpec::at_rest(SensorDef::memo(SensorKind::Schinc), TableKind::Vert, 60.0);
    at_rest.sensor_file = Some("sensors/schinc.toml".into());
    let text = toml::to_string(&RecordedSpec::from(&at_rest)).unwrap();
    assert!(
        text.ends_with(
            "points = 180\nseed = 1\nnoise_scale = 1.0\n\
             sensor_file = \"sensors/schinc.toml\"\nstatic = true\n"
        ),
        "{text}"
    );

    // One check for every spec: the same refusal, word for word.
    let short = TrialSpec {
        points: 8,
        ..spec.clone()
    };
    let memo = short.validate().unwrap_err().to_string();
    let file = SensorTrialSpec::from_spec(&short)
        .validate()
        .unwrap_err()
        .to_string();
    assert_eq!(memo, file);
    assert!(
        memo.contains("points = 8 must lie in 16..=1000000"),
        "{memo}"
    );
}
