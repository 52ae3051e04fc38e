//! examples/imu_complementary.rhai on a simulated pitching-table trial: a
//! 100 Hz IMU log made from the trial's truth (cubic-spline interpolated,
//! with sensor noise, a gyro bias and a clock offset), aligned by
//! `finddelay` and compared with `accs` frame 6 by the script itself.

mod common;

use magic::dsp::resample::{interp, Interp};
use magic::rig::{SensorKind, TableKind, TrialSpec};
use magic::script::{Session, SessionOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

#[test]
fn imu_complementary_filter_matches_accs_pitch() {
    let root = common::scratch_path("imu", "complementary");
    let data = root.join("trial");
    let mut spec = TrialSpec::new(SensorKind::Schacc, TableKind::Vert, 0.12, 0.17);
    spec.points = 1024;
    let trial = magic::rig::simulate_in_memory(&spec).unwrap();
    trial.write(&data, false).unwrap();
    magic::armfit::armfit_folder(&data).unwrap();

    // The IMU: truth at 3 Hz, spline-interpolated to 100 Hz; its clock
    // reads 1000 s at the trial's t = −0.4 s (so it lags by 0.4 s).
    let truth = &trial.truth;
    let column = |f: fn(&magic::rig::TruthRow) -> f64| truth.iter().map(f).collect::<Vec<f64>>();
    let fore = column(|r| r.strap_fore_m_s2);
    let vert = column(|r| r.strap_vert_m_s2);
    let rate = column(|r| r.pitch_rate_deg_s);
    let t_end = truth.last().unwrap().t_s;
    let fs = 100.0;
    let offset = 0.4;
    let times: Vec<f64> = (0..)
        .map(|i| i as f64 / fs)
        .take_while(|t| t - offset <= t_end)
        .filter(|t| t - offset >= 0.0)
        .collect();
    let at: Vec<f64> = times.iter().map(|t| t - offset).collect();
    let dx = 1.0 / 3.0;
    let ax = interp(&fore, 0.0, dx, &at, Interp::Cubic).unwrap();
    let az = interp(&vert, 0.0, dx, &at, Interp::Cubic).unwrap();
    let gy = interp(&rate, 0.0, dx, &at, Interp::Cubic).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut csv = String::from("# simulated MEMS IMU, 100 Hz\nt,ax,az,gy\n");
    for i in 0..times.len() {
        writeln!(
            csv,
            "{},{},{},{}",
            1000.0 + times[i],
            ax[i] + 0.02 * normal(&mut rng),
            // Forward-right-down axes, as sensors/mems_imu.toml logs: az ≈ −g.
            -az[i] + 0.02 * normal(&mut rng),
            gy[i] + 0.3 + 0.05 * normal(&mut rng),
        )
        .unwrap();
    }
    std::fs::write(data.join("imu.csv"), csv).unwrap();

    let out = root.join("out");
    let mut session = Session::new(SessionOptions {
        data_dir: data.clone(),
        out_dir: out.clone(),
        ..SessionOptions::default()
    })
    .unwrap();
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/imu_complementary.rhai"
    );
    let result = session
        .run_file(std::path::Path::new(script))
        .unwrap_or_else(|e| panic!("{}", e.rendered));
    let map = result.cast::<rhai::Map>();
    let get = |k: &str| map[k].as_float().unwrap();
    let rms = get("pitch_rms_error_deg");
    let lag = get("lag_s");
    eprintln!("lag {lag} s, r {}, rms {rms} deg", get("r"));
    // Measured 0.442° (README: 0.44°); asserted at that plus 0.04° (a
    // changed noise stream moves it by a few hundredths), not at 0.6°.
    assert!(rms < 0.48, "pitch error {rms}° RMS (measured 0.442°)");
    // The lag is the clock offset (1000 + 0.4 s) less what frame 6 carries:
    // accs labels point p at (p − 1)/3 s, truth's own clock, and the data
    // system's 1 Hz 6-pole Butterworth delays phi by its phase delay at the
    // table frequency.
    let want = 1000.4 - magic::dsp::butterworth::butterworth_phase_delay(6, 1.0, 0.17);
    assert!((lag - want).abs() < 0.02, "lag {lag} s, expected {want}");
    assert!(get("r") > 0.99);
    assert!((get("imu_rate_hz") - 100.0).abs() < 1e-6);
    assert!(out.join("imu_pitch.csv").exists());

    // The worked example of docs/commands.md ("Signal processing") runs in
    // the same session (accs has left its frame 9).
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/commands.md")).unwrap();
    let section = &docs[docs.find("## Signal processing").unwrap()..];
    let start = section.find("```rhai\n").unwrap() + 8;
    let example = &section[start..start + section[start..].find("```").unwrap()];
    assert!(example.contains("finddelay(6, 9)"), "{example}");
    let _ = session
        .run_source("docs-example.rhai", example)
        .unwrap_or_else(|e| panic!("{}", e.rendered));
    assert!(out.join("adev.png").exists());
    let lag = session
        .run_source("lag.rhai", "finddelay(6, 9).lag_s")
        .unwrap()
        .as_float()
        .unwrap();
    // The rig's rate record lags the IMU's by the clock offset less frame
    // 9's own lags (as above, with the sign the other way round).
    assert!((lag + want).abs() < 0.05, "{lag} vs {}", -want);
    let _ = std::fs::remove_dir_all(&root);
}
