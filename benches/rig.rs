//! Times the rig's simulate and armfit on 512-, 2048- and 8192-point trials
//! (run with `cargo bench --bench rig`; plain std::time, best of a few runs).

use magic::armfit::fit_counts;
use magic::rig::engine::{self, SensorTrialSpec};
use magic::rig::simulate::run_builtin;
use magic::rig::{simulate_in_memory, SensorDef, SensorKind, TableKind, TrialSpec};
use std::path::Path;
use std::time::{Duration, Instant};

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut best = Duration::MAX;
    let mut last = None;
    for _ in 0..runs {
        let start = Instant::now();
        let value = f();
        best = best.min(start.elapsed());
        last = Some(value);
    }
    (best, last.expect("runs > 0"))
}

fn main() {
    println!(
        "{:>8} {:>8} {:>14} {:>12}",
        "sensor", "points", "simulate_ms", "armfit_ms"
    );
    for sensor in [SensorKind::Watson, SensorKind::Gyro] {
        for points in [512, 2048, 8192] {
            let mut spec = TrialSpec::new(sensor, TableKind::Horiz, 0.12, 0.17);
            spec.points = points;
            let (sim_time, trial) = best_of(3, || simulate_in_memory(&spec).expect("simulate"));
            let roti = trial.channel("roti.mg2").expect("roti.mg2");
            let (fit_time, _) = best_of(5, || {
                fit_counts(roti, 4092.0, Path::new("roti.mg2")).expect("armfit")
            });
            println!(
                "{:>8} {:>8} {:>14.2} {:>12.2}",
                sensor.name(),
                points,
                sim_time.as_secs_f64() * 1e3,
                fit_time.as_secs_f64() * 1e3
            );
        }
    }

    // Sensor files: a memo sensor through its shipped file against the
    // built-in model (the same bytes), and the shipped MEMS IMU: a 2048-point
    // trial and a one-hour static trial (360 000 samples × 6 channels),
    // imu.csv text included.
    println!();
    println!("{:>28} {:>12}", "sensor-file trial", "ms");
    let spec = TrialSpec::new(SensorKind::Watson, TableKind::Horiz, 0.12, 0.17);
    let (builtin, _) = best_of(3, || run_builtin(&spec).expect("builtin"));
    println!(
        "{:>28} {:>12.2}",
        "watson 2048 built-in",
        builtin.as_secs_f64() * 1e3
    );
    let file_spec = SensorTrialSpec::from_spec(&spec);
    let (file, _) = best_of(3, || engine::run(&file_spec).expect("file"));
    println!(
        "{:>28} {:>12.2}",
        "watson 2048 sensor file",
        file.as_secs_f64() * 1e3
    );
    let imu = SensorDef::shipped("mems_imu").expect("mems_imu");
    let moving = SensorTrialSpec::new(imu.clone(), TableKind::Vert, 0.16, 0.2);
    let (t, _) = best_of(3, || engine::run(&moving).expect("imu"));
    println!(
        "{:>28} {:>12.2}",
        "mems_imu 2048 pitching",
        t.as_secs_f64() * 1e3
    );
    let still = SensorTrialSpec::at_rest(imu, TableKind::Vert, 3600.0);
    let (t, trial) = best_of(3, || engine::run(&still).expect("imu static"));
    println!(
        "{:>28} {:>12.2}   ({} imu.csv bytes)",
        "mems_imu static 1 h",
        t.as_secs_f64() * 1e3,
        trial.log("imu.csv").map_or(0, str::len)
    );
}
