//! `magic sweep` end to end: the Schaevitz inclinometer's points against the
//! memo's Eqs. 12 and 13 (evaluated here, in closed form) and its Table 1,
//! the Humphrey pendulum's rising gain below its 3.2 Hz resonance, a sweep's
//! trial equal to `magic simulate`'s, the sine fits against Welch's H1, and
//! bad inputs refused before anything is written.

mod common;

use magic::memo::sensors as k;
use magic::rig::{SensorKind, TableKind, TrialSpec};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::MAGIC;

fn temp(name: &str) -> PathBuf {
    common::scratch_dir("sweep", name)
}

fn magic(args: &[&str]) -> Output {
    Command::new(MAGIC).args(args).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// bode.csv's rows as column name → value.
fn read_bode(path: &Path) -> Vec<BTreeMap<String, f64>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "freq_hz",
            "gain",
            "phase_deg",
            "delay_s",
            "model_gain",
            "model_phase_deg",
            "model_delay_s"
        ]
    );
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .cloned()
                .zip(r.iter().map(|v| v.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

/// The memo's Eq. 12, G = ω0² / [(ω0² − ω²)² + 4ζ²ω²]^½, and Eq. 13,
/// τ = atan[2ζω / (ω0² − ω²)] / ω (the angle taken in (0, π)), for a natural
/// frequency in Hz and a decay rate ζ in 1/s.
fn eqs_12_13(natural_hz: f64, zeta: f64, f_hz: f64) -> (f64, f64) {
    let w0 = 2.0 * PI * natural_hz;
    let w = 2.0 * PI * f_hz;
    let d = w0 * w0 - w * w;
    let gain = w0 * w0 / (d * d + 4.0 * zeta * zeta * w * w).sqrt();
    let mut angle = (2.0 * zeta * w / d).atan();
    if angle < 0.0 {
        angle += PI; // past the natural frequency
    }
    (gain, angle / w)
}

#[test]
fn schaevitz_points_follow_eqs_12_and_13_and_the_memos_table_1() {
    let root = temp("schinc");
    let out = root.join("schinc");
    // The memo's Table 1 frequencies, with one below and one well above.
    let run = magic(&[
        "sweep",
        "--sensor",
        "schinc",
        "--table",
        "vert",
        "--table-hz",
        "0.05,0.11,0.21,0.31,0.8",
        "--points",
        "1024",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = text(&run.stdout);
    assert!(run.status.success(), "{}\n{stdout}", text(&run.stderr));
    assert!(
        stdout.contains("freq_hz") && stdout.contains("0.31"),
        "{stdout}"
    );
    let rows = read_bode(&out.join("bode.csv"));
    assert_eq!(rows.len(), 5);
    // The memo's Table 1 (Eq. columns): gain and delay at 0.11, 0.21, 0.31 Hz.
    let table_1 = [(0.11, 0.93, 0.72), (0.21, 0.79, 0.67), (0.31, 0.66, 0.61)];
    for row in &rows {
        let f = row["freq_hz"];
        let (gain, delay) = eqs_12_13(
            k::SCHAEVITZ_INCLINOMETER_HZ,
            k::SCHAEVITZ_INCLINOMETER_DECAY_PER_S,
            f,
        );
        // Measured (fixed seeds, so the same every run): at most 6.8e-5 in
        // gain and 2.8e-4 s in delay (0.05 Hz), the residue of the A/D
        // noise, quantisation and the table's second harmonic
        // (docs/sweep.md); bounds at about three and two times that.
        assert!(
            (row["gain"] - gain).abs() <= 2e-4,
            "{f} Hz: gain {} against Eq. 12's {gain}",
            row["gain"]
        );
        assert!(
            (row["delay_s"] - delay).abs() <= 6e-4,
            "{f} Hz: delay {} s against Eq. 13's {delay} s",
            row["delay_s"]
        );
        assert!((row["delay_s"] + row["phase_deg"].to_radians() / (2.0 * PI * f)).abs() < 1e-4);
        assert!((row["model_gain"] - gain).abs() < 1e-5, "{row:?}");
        assert!((row["model_delay_s"] - delay).abs() < 1e-4, "{row:?}");
        if let Some((_, memo_gain, memo_delay)) = table_1.iter().find(|t| t.0 == f) {
            // memo.rs chose the decay rate to give the printed table within
            // 0.015 in gain and 0.016 s in delay (its values are rounded).
            assert!((row["gain"] - memo_gain).abs() <= 0.02, "{f} Hz: {row:?}");
            assert!(
                (row["delay_s"] - memo_delay).abs() <= 0.02,
                "{f} Hz: {row:?}"
            );
        }
    }
    let png = std::fs::read(out.join("bode.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    for name in ["f0.050", "f0.110", "f0.210", "f0.310", "f0.800"] {
        assert!(out.join(name).join("inc.mg2").is_file(), "{name}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn humphrey_gain_rises_toward_its_resonance_and_its_trials_equal_simulate() {
    let root = temp("humino");
    let out = root.join("humino");
    let options = magic::sweep::SweepOptions {
        points: 1024,
        jobs: 2,
        ..magic::sweep::SweepOptions::new(vec![0.1, 0.5, 1.0, 1.4], &out)
    };
    let sensor = magic::sweep::MemoSensor::new(SensorKind::Humino, TableKind::Vert).unwrap();
    let sweep = magic::sweep::run(&sensor, &options, &|_| {}).unwrap();
    let gains: Vec<f64> = sweep.points.iter().map(|p| p.gain).collect();
    for (p, next) in sweep.points.iter().zip(&gains[1..]) {
        assert!(
            *next > p.gain,
            "the gain must rise toward 3.2 Hz: {gains:?}"
        );
    }
    for p in &sweep.points {
        // Eq. 12 with damping RATIO 0.3: ζ = 0.3 ω0.
        let zeta = k::HUMPHREY_INCLINOMETER_DAMPING_RATIO * 2.0 * PI * k::HUMPHREY_INCLINOMETER_HZ;
        let (gain, delay) = eqs_12_13(k::HUMPHREY_INCLINOMETER_HZ, zeta, p.freq_hz);
        // Measured on these 1024-point trials: at most 1.1e-3 in gain (at
        // 1.4 Hz, near Nyquist) and 9e-5 s in delay; bounds about three times.
        assert!((p.gain - gain).abs() <= 3e-3, "{p:?} against {gain}");
        assert!((p.delay_s - delay).abs() <= 3e-4, "{p:?} against {delay} s");
    }
    assert!((gains[0] - 1.0).abs() < 0.005, "{gains:?}");
    assert!(
        gains[3] > 1.15,
        "at 1.4 Hz the pendulum overshoots: {gains:?}"
    );

    // A sweep's trial is the trial `magic simulate` makes with its arguments.
    let mut spec = TrialSpec::new(SensorKind::Humino, TableKind::Vert, 0.0, 0.5);
    spec.points = 1024;
    let single = root.join("single");
    magic::rig::simulate(&spec, &single, false).unwrap();
    assert_eq!(
        common::snapshot(&single),
        common::snapshot(&out.join("f0.500"))
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// Runs `magic sweep` with `args` (and --out `out`), expects a refusal
/// whose message holds every one of `wanted`.
fn refused(out: &Path, args: &[&str], wanted: &[&str]) {
    let mut all = vec!["sweep", "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    let run = magic(&all);
    let stderr = text(&run.stderr);
    assert!(!run.status.success(), "{args:?} was accepted");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.starts_with("error:"), "{args:?}: {stderr}");
    for w in wanted {
        assert!(stderr.contains(w), "{args:?}: '{w}' missing from: {stderr}");
    }
}

#[test]
fn bad_inputs_are_refused_before_anything_is_written() {
    let root = temp("bad");
    let fresh = root.join("never");
    let schinc = ["--sensor", "schinc", "--points", "256"];
    let cases: &[(&[&str], &[&str])] = &[
        (&["--table-hz", "0.1,2"], &["--table-hz 2", "1.4"]),
        (&["--table-hz", ""], &["--table-hz is empty"]),
        (
            &["--table-hz", "0.1,abc"],
            &["item 2", "'abc' is not a number"],
        ),
        (&["--table-hz", "0.1,,0.2"], &["item 2 is empty"]),
        (&["--table-hz", "0"], &["above 0 Hz"]),
        (&["--table-hz", "-0.1"], &["--table-hz -0.1", "above 0 Hz"]),
        (
            &["--table-hz", "0.1", "--amplitude-deg", "0"],
            &["--amplitude-deg 0"],
        ),
        (&["--table-hz", "0.1", "--arm-hz", "5"], &["arm_hz = 5"]),
        (&["--table-hz", "0.1,0.1"], &["twice"]),
        (&["--table-hz", "0.01"], &["cycles", "--points"]),
        (&["--table-hz", "0.1", "--jobs", "65"], &["--jobs 65"]),
    ];
    for (args, wanted) in cases {
        let mut all = schinc.to_vec();
        all.extend_from_slice(args);
        refused(&fresh, &all, wanted);
        assert!(!fresh.exists(), "{args:?} created the output folder");
    }
    refused(
        &fresh,
        &[
            "--sensor",
            "schinc",
            "--table-hz",
            "0.1,0.2",
            "--points",
            "1000000",
            "--jobs",
            "2",
            "--max-memory",
            "100",
        ],
        &["1000000 points", "--max-memory"],
    );
    refused(
        &fresh,
        &["--sensor", "watson", "--table-hz", "0.1"],
        &["watson", "humino, schinc or gyro"],
    );
    refused(
        &fresh,
        &[
            "--sensor",
            "schinc",
            "--table",
            "horiz",
            "--table-hz",
            "0.1",
        ],
        &["--table vert"],
    );
    assert!(!fresh.exists());

    // An output folder that is a trial folder is never written into.
    let trial = root.join("trial");
    let mut spec = TrialSpec::new(SensorKind::Schinc, TableKind::Vert, 0.12, 0.2);
    spec.points = 64;
    magic::rig::simulate(&spec, &trial, false).unwrap();
    let before = common::snapshot(&trial);
    refused(
        &trial,
        &["--sensor", "schinc", "--table-hz", "0.2", "--points", "256"],
        &["is a trial folder", "inc.mg2"],
    );
    assert_eq!(common::snapshot(&trial), before);
    let inside = trial.join("sweep");
    refused(
        &inside,
        &["--sensor", "schinc", "--table-hz", "0.2", "--points", "256"],
        &["lies inside the trial folder"],
    );
    assert!(!inside.exists());

    // An earlier sweep's trials are replaced only with --overwrite.
    let sweep = root.join("sweep");
    let args = ["--sensor", "schinc", "--table-hz", "0.2", "--points", "256"];
    let mut first = vec!["sweep", "--out", sweep.to_str().unwrap()];
    first.extend_from_slice(&args);
    assert!(magic(&first).status.success());
    let before = common::snapshot(&sweep);
    refused(&sweep, &args, &["already holds a trial", "--overwrite"]);
    assert_eq!(common::snapshot(&sweep), before);
    first.push("--overwrite");
    let again = magic(&first);
    assert!(again.status.success(), "{}", text(&again.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_number_of_jobs_changes_nothing_in_the_outputs() {
    let root = temp("jobs");
    let mut csvs = Vec::new();
    for jobs in ["1", "2"] {
        let out = root.join(format!("jobs{jobs}"));
        let run = magic(&[
            "sweep",
            "--sensor",
            "schinc",
            "--table-hz",
            "0.3,0.15",
            "--points",
            "256",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(run.status.success(), "{}", text(&run.stderr));
        csvs.push(std::fs::read(out.join("bode.csv")).unwrap());
        // Rows in the order given, not the order the trials finished.
        let rows = read_bode(&out.join("bode.csv"));
        assert_eq!(rows[0]["freq_hz"], 0.3);
        assert_eq!(rows[1]["freq_hz"], 0.15);
    }
    assert_eq!(csvs[0], csvs[1]);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_sine_fits_agree_with_welchs_transfer_function_estimate() {
    // A second estimator on one trial: H1 = Pxy/Pxx (tfestimate) at a
    // frequency on a bin centre (0.25 Hz = 8 × 3/96 Hz).
    let sensor = magic::sweep::MemoSensor::new(SensorKind::Schinc, TableKind::Vert).unwrap();
    let mut spec = TrialSpec::new(SensorKind::Schinc, TableKind::Vert, 0.0, 0.25);
    spec.points = 1024;
    let trial = magic::rig::simulate_in_memory(&spec).unwrap();
    use magic::sweep::SweepSensor;
    let (reading, input) = sensor.signals(&trial).unwrap();
    let point = magic::sweep::measure(&reading, &input, 0.25, sensor.model_response(0.25)).unwrap();
    let w = magic::dsp::welch::welch(&input.values, Some(&reading.values), 3.0, 96).unwrap();
    let (gain, phase) = magic::dsp::welch::tfestimate(&w).unwrap();
    let bin = (0.25 / w.df).round() as usize;
    assert_eq!(bin, 8);
    assert!(
        (gain[bin] - point.gain).abs() < 0.005,
        "{} against {point:?}",
        gain[bin]
    );
    // tfestimate unwraps from DC through the noise-only bins: compare modulo 360°.
    let d = (phase[bin] - point.phase_deg).rem_euclid(360.0);
    assert!(d.min(360.0 - d) < 0.5, "{} against {point:?}", phase[bin]);
}

#[test]
fn a_sensor_file_sweeps_like_the_sensor_it_describes_and_an_imu_is_refused() {
    let root = temp("file");
    let (by_name, by_file) = (root.join("name"), root.join("file"));
    let freqs = "0.1,0.3";
    let schinc = concat!(env!("CARGO_MANIFEST_DIR"), "/sensors/schinc.toml");
    for (out, how) in [
        (&by_name, ["--sensor", "schinc"]),
        (&by_file, ["--sensor-file", schinc]),
    ] {
        let r = magic(&[
            "sweep",
            how[0],
            how[1],
            "--table-hz",
            freqs,
            "--points",
            "1024",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{how:?}: {}", text(&r.stderr));
    }
    // The shipped file is the memo's Schaevitz: the same trials, the same
    // measured and model columns, byte for byte.
    assert_eq!(
        std::fs::read(by_name.join("bode.csv")).unwrap(),
        std::fs::read(by_file.join("bode.csv")).unwrap()
    );
    refused(
        &root.join("chan"),
        &[
            "--sensor-file",
            schinc,
            "--channel",
            "nope",
            "--table-hz",
            freqs,
        ],
        &["--channel nope", "has no such channel"],
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// Writes a sensor file into `dir` and returns its path.
fn sensor_file(dir: &Path, name: &str, text: &str) -> String {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

const MOUNTING: &str = r#"
[mounting]
on = "table"
horiz = { offset_m = { starboard = -0.148, fore = 0.0, up = -0.005 } }
vert = { offset_m = { starboard = -0.147, fore = 0.0, up = -0.112 } }
"#;

/// A channel of gain `k`, first-order lag `tau_s` and delay `delay_s`: the
/// reading over its input at `f_hz` is k/(1 + iωτ)·e^{−iωd}, so its gain is
/// k/√(1 + ω²τ²) and its phase −ωd − atan ωτ (degrees).
fn lagged(k: f64, tau_s: f64, delay_s: f64, f_hz: f64) -> (f64, f64) {
    let w = 2.0 * PI * f_hz;
    (
        k / (1.0 + w * w * tau_s * tau_s).sqrt(),
        (-w * delay_s - (w * tau_s).atan()).to_degrees(),
    )
}

/// Sweeps `channel` of `file` at `freqs` and checks each point's gain and
/// phase against `lagged(k, tau, delay)`, and the model columns against it
/// too (the model is the file's channel, the closed form is ours).
fn sweep_against_closed_form(
    out: &Path,
    file: &str,
    channel: &str,
    freqs: &str,
    (k, tau_s, delay_s): (f64, f64, f64),
    (gain_tol, phase_tol_deg): (f64, f64),
    label: &str,
) {
    let r = magic(&[
        "sweep",
        "--sensor-file",
        file,
        "--channel",
        channel,
        "--table-hz",
        freqs,
        "--points",
        "1024",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = text(&r.stdout);
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert!(stdout.contains(label), "{label} missing from: {stdout}");
    let rows = read_bode(&out.join("bode.csv"));
    assert_eq!(rows.len(), freqs.split(',').count());
    for row in rows {
        let f = row["freq_hz"];
        let (gain, phase) = lagged(k, tau_s, delay_s, f);
        assert!((row["model_gain"] - gain).abs() < 1e-5, "{f} Hz: {row:?}");
        assert!(
            (row["model_phase_deg"] - phase).abs() < 1e-3,
            "{f} Hz: {row:?}"
        );
        assert!(
            (row["gain"] / gain - 1.0).abs() < gain_tol,
            "{f} Hz: gain {} against {gain}",
            row["gain"]
        );
        assert!(
            (row["phase_deg"] - phase).abs() < phase_tol_deg,
            "{f} Hz: phase {} against {phase}",
            row["phase_deg"]
        );
        let delay = -phase.to_radians() / (2.0 * PI * f);
        assert!(
            (row["delay_s"] - delay).abs() < phase_tol_deg.to_radians() / (2.0 * PI * f),
            "{f} Hz: {row:?}"
        );
    }
}

#[test]
fn a_rate_gyro_channel_sweeps_against_the_table_rate_to_its_scale_and_lag() {
    let root = temp("gyro-channel");
    // Read at 3 deg/s/V, true 3.3: the reading is 3/3.3 of the rate.
    let file = sensor_file(
        &root,
        "ratex",
        &format!(
            r#"name = "ratex"
description = "a rate gyro about right with a lag and a delay"
{MOUNTING}
[encoders]
phi_calibration = "schinc"

[[channels]]
name = "rate"
senses = "angular_rate"
axis = [0.0, 1.0, 0.0]
scale = {{ true = 3.3, nominal = 3.0, unit = "deg/s/V" }}
dynamics = {{ kind = "first_order", tau = "80 ms", delay = "150 ms" }}
record = {{ to = "rig", file = "rate.mg2", calibration = {{ offset_counts = 0.0, units_per_count = 0.007413, added = 0.0 }}, adc_noise = "0.02 deg/s", quantity = "rate about right" }}
"#
        ),
    );
    // At 0.4 Hz the lag and delay turn the phase by 30.1°; the encoders'
    // rate and the reading share the Butterworth and the 3 Hz instants.
    sweep_against_closed_form(
        &root.join("out"),
        &file,
        "rate",
        "0.1,0.4",
        (3.0 / 3.3, 0.080, 0.150),
        (0.002, 0.2),
        "ratex rate.mg2 against the encoders' table rate",
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_logged_accelerometer_sweeps_against_accs_to_its_scale_and_lag() {
    let root = temp("logged-acc");
    // A digital part of 0.060 mg a count read at 0.061: the reading is
    // 61/60 of the specific force; 100 Hz logger, its clock 0.37 s ahead.
    let file = sensor_file(
        &root,
        "accx",
        &format!(
            r#"name = "accx"
description = "a logged accelerometer along forward with a lag and a delay"
{MOUNTING}
[encoders]
phi_calibration = "schinc"

[logger]
file = "acc.csv"
rate_hz = 100
bits = 16
clock_offset_s = 0.37
time_column = "t"

[[channels]]
name = "ax"
senses = "specific_force"
axis = [1.0, 0.0, 0.0]
scale = {{ true = 0.060, nominal = 0.061, unit = "mg/LSB" }}
dynamics = {{ kind = "first_order", tau = "50 ms", delay = "100 ms" }}
vrw = "0.05 m/s/sqrt(h)"
record = {{ to = "logger", quantity = "specific force, forward" }}
"#
        ),
    );
    sweep_against_closed_form(
        &root.join("out"),
        &file,
        "ax",
        "0.1,0.4",
        (61.0 / 60.0, 0.050, 0.100),
        (0.002, 0.2),
        "accx acc.csv:ax against the encoders' specific force (accs)",
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_channel_the_table_cannot_drive_is_refused_naming_it_and_the_table() {
    let root = temp("undriven");
    let imu = concat!(env!("CARGO_MANIFEST_DIR"), "/sensors/mems_imu.toml");
    let freqs = "0.1,0.3";
    // The pitching table turns the case about right: a yaw gyro sees nothing,
    // a down accelerometer −g cos φ at twice the drive's frequency.
    refused(
        &root.join("gz"),
        &["--sensor-file", imu, "--channel", "gz", "--table-hz", freqs],
        &[
            "--channel gz",
            "the vert table",
            "does not move its reading",
            "--table horiz",
        ],
    );
    refused(
        &root.join("az"),
        &["--sensor-file", imu, "--channel", "az", "--table-hz", freqs],
        &["--channel az", "the vert table", "other harmonics"],
    );
    // The yawing table does not pitch: the IMU's forward gyro and the
    // inclinometer's pitch are still.
    refused(
        &root.join("gx"),
        &[
            "--sensor-file",
            imu,
            "--channel",
            "gx",
            "--table",
            "horiz",
            "--table-hz",
            freqs,
        ],
        &["--channel gx", "the horiz table", "--table vert"],
    );
    // A file whose only channel is a yaw gyro: none to choose by default.
    let fog = sensor_file(
        &root,
        "fog",
        &format!(
            r#"name = "fog"
description = "a gyro about down"
{MOUNTING}
[encoders]
phi_calibration = "watson"

[logger]
file = "fog.csv"
rate_hz = 100
bits = 24
clock_offset_s = 0.0
time_column = "t"

[[channels]]
name = "rate"
senses = "angular_rate"
axis = [0.0, 0.0, 1.0]
record = {{ to = "logger", full_scale = "500 deg/s", quantity = "rate about down" }}
"#
        ),
    );
    refused(
        &root.join("inc"),
        &["--sensor-file", &fog, "--table-hz", freqs],
        &["--table vert", "drives none of its channels (rate)"],
    );
    // An encoder-referenced channel with the arm turning is refused.
    refused(
        &root.join("arm"),
        &[
            "--sensor-file",
            imu,
            "--channel",
            "gy",
            "--arm-hz",
            "0.2",
            "--table-hz",
            freqs,
        ],
        &["--arm-hz 0.2", "channel gy", "arm still"],
    );
    for name in ["gz", "az", "gx", "inc", "arm"] {
        assert!(!root.join(name).join("bode.csv").exists());
        assert!(!root.join(name).join("f0.100").exists(), "{name}");
    }
    let _ = std::fs::remove_dir_all(&root);
}
