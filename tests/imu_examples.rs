//! The MEMS IMU of `sensors/mems_imu.toml` through the two examples a lab
//! would run first, exactly as the README gives them: `magic simulate
//! --sensor-file`, `magic armfit`, then the script.
//! - `examples/imu_fusion.rhai` on a pitching-table trial (arm 0.16 Hz,
//!   table 0.2 Hz, 20°): the Mahony filter's pitch against `accs`.
//! - `examples/allan.rhai` on a one-hour static trial: the file's noise
//!   figures recovered from the Allan deviation.

mod common;

use magic::script::{Session, SessionOptions};
use rhai::Map;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::MAGIC;
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("imuex", name)
}

fn magic(args: &[&str]) {
    let out = Command::new(MAGIC).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "magic {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs an example on a trial folder and returns the map it ends with.
fn run_example(example: &str, data: &Path, out: &Path) -> Map {
    let mut session = Session::new(SessionOptions {
        data_dir: data.to_path_buf(),
        out_dir: out.to_path_buf(),
        ..SessionOptions::default()
    })
    .unwrap();
    let path = Path::new(ROOT).join("examples").join(example);
    session
        .run_file(&path)
        .unwrap_or_else(|e| panic!("{example}: {}", e.rendered))
        .cast::<Map>()
}

fn number(map: &Map, key: &str) -> f64 {
    map.get(key)
        .unwrap_or_else(|| panic!("no `{key}` in {map:?}"))
        .as_float()
        .unwrap()
}

#[test]
fn the_mahony_filter_in_a_script_holds_pitch_where_an_inclinometer_cannot() {
    let dir = scratch("fusion");
    let trial = dir.join("imu1");
    let sensor = format!("{ROOT}/sensors/mems_imu.toml");
    magic(&[
        "simulate",
        "--sensor-file",
        &sensor,
        "--table",
        "vert",
        "--arm-hz",
        "0.16",
        "--table-hz",
        "0.2",
        "--out",
        trial.to_str().unwrap(),
    ]);
    magic(&["armfit", trial.to_str().unwrap()]);
    let out = dir.join("out");
    let r = run_example("imu_fusion.rhai", &trial, &out);
    let pitch = number(&r, "pitch_rms_err_deg");
    let inclinometer = number(&r, "inclinometer_rms_err_deg");
    // The issue's target: the fused pitch within 0.3° RMS of `accs`.
    // Measured: 0.093° (kp 0.02, ki kp²; the set-up's seed, 0.098° at seed 1).
    // Asserted at the measured value plus a quarter (0.027°), room for a
    // changed noise stream, not for a worse filter.
    assert!(pitch <= 0.12, "pitch error {pitch}° RMS (measured 0.093°)");
    // The accelerometer alone sees the tilt of the specific force: on the
    // arm (ω²R = 1.01²·0.75 ≈ 0.76 m/s² at 0.16 Hz) the error swings by
    // about atan(0.76/9.8) ≈ 4.4°, the memo's inclinometer excess, so its
    // RMS is about 4.4/√2 ≈ 3.1° (measured 3.16°).
    assert!(
        (2.5..4.0).contains(&inclinometer),
        "accelerometer-only error {inclinometer}° RMS"
    );
    assert!(inclinometer > 10.0 * pitch);
    // Roll on the pitching table is only the incidental β (≈ 0.5°): the
    // filter tracks it (measured 0.069° RMS).
    assert!(number(&r, "roll_rms_err_deg") < 0.2);
    // The cross-correlation that aligned the clocks found the motion.
    assert!(number(&r, "r") > 0.99);
    assert!(number(&r, "imu_rate_hz") == 100.0);
    for file in ["imu_fusion.png", "imu_fusion.csv", "imu_attitude.csv"] {
        assert!(out.join(file).is_file(), "{file} not written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_allan_deviation_recovers_the_sensor_files_noise_figures() {
    let dir = scratch("allan");
    let trial = dir.join("static");
    let sensor = format!("{ROOT}/sensors/mems_imu.toml");
    magic(&[
        "simulate",
        "--sensor-file",
        &sensor,
        "--static",
        "--duration-s",
        "3600",
        "--table",
        "vert",
        "--out",
        trial.to_str().unwrap(),
    ]);
    let out = dir.join("out");
    let r = run_example("allan.rhai", &trial, &out);
    // The file: gyros ARW 0.2 °/√h and bias instability 5 °/h; accelerometers
    // VRW 0.05 m/s/√h and 50 µg.
    let declared = [
        ("gx", 0.2, 5.0),
        ("gy", 0.2, 5.0),
        ("gz", 0.2, 5.0),
        ("ax", 0.05, 50.0),
        ("ay", 0.05, 50.0),
        ("az", 0.05, 50.0),
    ];
    let mut bias_sum = [0.0f64; 2];
    for (name, walk, bias) in declared {
        let m = r[name].clone().cast::<Map>();
        let (got_walk, got_bias) = (number(&m, "random_walk"), number(&m, "bias_instability"));
        // Random walk, read at τ = 1 s: within the issue's 15 %. σ(1 s)
        // also holds the flicker floor, which lifts it by √(1 + (0.664 B /
        // N)²): +3.7 % for the gyros, +7.4 % for the accelerometers
        // (measured +2.5 … +7.2 % on seed 1).
        assert!(
            (got_walk / walk - 1.0).abs() <= 0.15,
            "{name}: random walk {got_walk} against {walk}"
        );
        // Bias instability from the fitted floor. On one hour of record the
        // floor rests on a few tens of independent averages: over seeds 1-7
        // (42 estimates) the relative error's RMS was 6.6 %, its extremes
        // −18.9 % and +16.2 % (this seed's gy), 40 of 42 within the issue's
        // 15 %. A test per channel at 15 % would fail for one seed in three,
        // so each channel is held to 3 × 6.6 % ≈ 20 %, and the mean of the
        // three axes, whose scatter is √3 smaller, to the issue's 15 %.
        assert!(
            (got_bias / bias - 1.0).abs() <= 0.20,
            "{name}: bias instability {got_bias} against {bias}"
        );
        bias_sum[usize::from(name.starts_with('a'))] += got_bias / bias / 3.0;
    }
    for (kind, mean) in ["gyro", "accelerometer"].iter().zip(bias_sum) {
        assert!(
            (mean - 1.0).abs() <= 0.15,
            "{kind}s: mean bias instability ratio {mean}"
        );
    }
    assert!(out.join("allan.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
