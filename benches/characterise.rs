//! `magic characterise --quick` on the shipped six-channel MEMS IMU: the
//! planned programme (a 2400 s static record and six 200 s sweeps on each
//! table, 13 trials at the 100 Hz logger) simulated and characterised in
//! memory, on two worker threads. The bound: 10 s on two cores.
//! Run: `cargo bench --bench characterise`.

use magic::characterise::{run, CharacteriseOptions, TableChoice};
use std::time::Instant;

fn main() {
    let path = "sensors/mems_imu.toml";
    let options = CharacteriseOptions {
        sensor_path: path.into(),
        sensor_text: std::fs::read_to_string(path).expect("run from the crate's folder"),
        out_dir: std::env::temp_dir().join("magic-bench-characterise"),
        trials: vec![],
        table: TableChoice::Both,
        seeds: 1,
        quick: true,
        jobs: 2,
        seed: 1,
        programme: None,
        budget: magic::budget::Budget::unlimited(),
    };
    let mut times = Vec::new();
    for _ in 0..3 {
        let start = Instant::now();
        let result = run(&options).expect("the programme runs");
        times.push(start.elapsed().as_secs_f64());
        assert_eq!(result.channels.len(), 6);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "characterise --quick mems_imu (13 trials, 6 channels, 2 jobs): best {:.2} s, median {:.2} s of {}",
        times[0],
        times[times.len() / 2],
        times.len()
    );
    assert!(times[0] < 10.0, "the issue's bound is 10 s on two cores");
}
