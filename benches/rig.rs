//! Times the rig's simulate and armfit on 512-, 2048- and 8192-point trials
//! (run with `cargo bench --bench rig`; plain std::time, best of a few runs).

use magic::armfit::fit_counts;
use magic::rig::{simulate_in_memory, SensorKind, TableKind, TrialSpec};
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
}
