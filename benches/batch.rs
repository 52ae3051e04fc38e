//! Times `magic batch` over many simulated 2048-point Watson trials: armfit,
//! the sensor macro, `accs` and one PNG per trial, with 1 and 2 jobs, with
//! and without the PNG. Run with `cargo bench --bench batch`
//! (`BATCH_TRIALS=200` for a shorter run). The trials are simulated once
//! into target/batch-bench/ and reused; only the batch itself is timed.

use magic::batch::{BatchOptions, TrialOutcome};
use magic::rig::{SensorKind, TableKind, TrialSpec};
use magic::script::SessionOptions;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn trials(root: &Path, count: usize) -> Vec<PathBuf> {
    let dirs: Vec<PathBuf> = (0..count)
        .map(|i| root.join(format!("trial{i:04}")))
        .collect();
    let started = Instant::now();
    dirs.par_iter().enumerate().for_each(|(i, dir)| {
        if dir.join("bcoeff").is_file() {
            return;
        }
        // Arm and table speeds spread over the memo's range, fixed seeds.
        let arm_hz = 0.09 + 0.0005 * (i % 100) as f64;
        let table_hz = 0.11 + 0.002 * (i % 97) as f64;
        let mut spec = TrialSpec::new(SensorKind::Watson, TableKind::Horiz, arm_hz, table_hz);
        spec.seed = i as u64 + 1;
        magic::rig::simulate(&spec, dir, true).expect("simulate");
        magic::armfit::armfit_folder(dir).expect("armfit");
    });
    eprintln!(
        "{count} trials ready in {:.1} s (simulated once, then reused)",
        started.elapsed().as_secs_f64()
    );
    dirs
}

fn main() {
    let count: usize = std::env::var("BATCH_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/batch-bench");
    let dirs = trials(&root.join("trials"), count);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/batch_watson.rhai");

    println!(
        "{:>7} {:>5} {:>5} {:>9} {:>12} {:>8}",
        "trials", "jobs", "png", "wall_s", "ms_per_trial", "failed"
    );
    for png in [false, true] {
        for jobs in [1, 2] {
            let out = root.join(format!("out-{jobs}-{png}"));
            let options = BatchOptions {
                script: script.clone(),
                trials: dirs.clone(),
                out_dir: out,
                jobs,
                shard: None,
                vars: vec![("png".into(), magic::script::ScriptValue::Bool(png))],
                session: SessionOptions::default(),
            };
            let started = Instant::now();
            let outcomes: Vec<TrialOutcome> = magic::batch::run(&options, &|_| {}).expect("batch");
            let wall = started.elapsed().as_secs_f64();
            let failed = outcomes.iter().filter(|o| !o.ok()).count();
            if let Some(bad) = outcomes.iter().find(|o| !o.ok()) {
                eprintln!("first failure, {}: {:?}", bad.trial, bad.error);
            }
            println!(
                "{:>7} {:>5} {:>5} {:>9.3} {:>12.3} {:>8}",
                outcomes.len(),
                jobs,
                png,
                wall,
                wall * 1e3 / outcomes.len() as f64,
                failed
            );
        }
    }
}
