//! The whole-script comparison with NumPy of issue 12:
//!
//! 1. whole processes, start-up included: `magic run examples/watson.rhai
//!    --dump 1-40 --dump-csv F` (the release binary, built by `cargo build
//!    --release`) against `python3 benches/compare/numpy_watson.py run`,
//!    which does the same on the same 2048-point trial (reads the same
//!    files, computes frames 1-40 step by step as the macros do, writes the
//!    same 40-frame CSV). Each figure is the median of RUNS runs (default
//!    20 for ours, 10 for NumPy's). The two dumps are then read back and
//!    compared column by column: same header, same points, and every value
//!    within 1e-13 of its column's largest magnitude (see `TOLERANCE`).
//! 2. batch, one worker: `magic::batch::run` over BATCH_TRIALS (default 60)
//!    simulated Watson trials with examples/batch_watson.rhai (armfit, the
//!    fractional arm delay, watson, accs, the rate regression; no PNG)
//!    against a warm NumPy loop doing the same
//!    (`numpy_watson.py batch`), medians of 5 batches; each trial's
//!    summary numbers are compared too.
//!
//!     cargo build --release && cargo bench --bench compare_watson
//!
//! Python and NumPy (`pip install numpy`) are needed by this benchmark
//! only; without them it prints ours and says NumPy's was skipped.

mod common;

use common::median;
use magic::batch::BatchOptions;
use magic::rig::{SensorKind, TableKind, TrialSpec};
use magic::script::SessionOptions;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The dumps must agree to within this fraction of each column's largest
/// magnitude. Both sides evaluate the same formulas in binary64 from the
/// same integer counts; they differ only by rounding: NumPy's sin and cos
/// against the engine's (each within an ulp or so of the true value), the
/// Fourier series of Eqs. 6 and 8 evaluated harmonic by harmonic against
/// the engine's angle-addition recurrence (tested to 1e-13 of the largest
/// value for 64 harmonics, about 1e-15 for the 8 used), and sums in another
/// order. No frame is more than a few dozen operations from the counts,
/// so the rounding stays near 1e-15 of a column's scale (measured: at most
/// 1.5e-15, in the Fourier frames 22 and 23); 1e-13 leaves a margin of
/// nearly 100 and would still catch any real difference (a wrong constant,
/// a one-point slip, a missing step differ by 1e-6 or more). The check is
/// against the column's scale, not point by point, because a value near a
/// zero crossing carries the absolute rounding of its larger terms.
const TOLERANCE: f64 = 1e-13;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Median wall time of `runs` runs of a command (after one warm-up), ms.
fn time_process(runs: usize, mut command: impl FnMut() -> Command) -> Result<f64, String> {
    let mut times = Vec::with_capacity(runs);
    for i in 0..=runs {
        let t0 = Instant::now();
        let o = command().output().map_err(|e| e.to_string())?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if !o.status.success() {
            return Err(String::from_utf8_lossy(&o.stderr).into_owned());
        }
        if i > 0 {
            times.push(ms);
        }
    }
    Ok(median(times))
}

fn trial(dir: &Path, spec: &TrialSpec) {
    if !dir.join("bcoeff").is_file() {
        let _ = std::fs::remove_dir_all(dir);
        magic::rig::simulate(spec, dir, false).expect("simulate");
        magic::armfit::armfit_folder(dir).expect("armfit");
    }
}

/// A CSV of numbers: header and rows.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("read dump");
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").to_string();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect();
    (header, rows)
}

/// Compares the two dumps; returns (worst scaled difference, its column,
/// fields written identically, fields).
fn compare_dumps(ours: &Path, theirs: &Path) -> Result<(f64, String, usize, usize), String> {
    let (h1, a) = read_csv(ours);
    let (h2, b) = read_csv(theirs);
    if h1 != h2 {
        return Err(format!("headers differ:\n{h1}\n{h2}"));
    }
    if a.len() != b.len() {
        return Err(format!("{} rows against {}", a.len(), b.len()));
    }
    let names: Vec<&str> = h1.split(',').collect();
    let (mut worst, mut worst_col) = (0.0f64, String::new());
    for (c, name) in names.iter().enumerate() {
        let scale = a.iter().map(|r| r[c].abs()).fold(0.0, f64::max).max(1e-300);
        let diff = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x[c] - y[c]).abs())
            .fold(0.0, f64::max)
            / scale;
        if diff > worst {
            worst = diff;
            worst_col = name.to_string();
        }
    }
    let t1 = std::fs::read_to_string(ours).unwrap();
    let t2 = std::fs::read_to_string(theirs).unwrap();
    let (mut same, mut all) = (0, 0);
    for (l1, l2) in t1.lines().zip(t2.lines()).skip(1) {
        for (x, y) in l1.split(',').zip(l2.split(',')) {
            all += 1;
            same += usize::from(x == y);
        }
    }
    Ok((worst, worst_col, same, all))
}

fn python_numpy() -> bool {
    Command::new("python3")
        .args(["-c", "import numpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

fn main() {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = manifest.join("target/compare-bench");
    let out = root.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let data = root.join("trial");
    trial(
        &data,
        &TrialSpec::new(SensorKind::Watson, TableKind::Horiz, 0.1, 0.05),
    );
    let watson = manifest.join("examples/watson.rhai");
    let script = manifest.join("benches/compare/numpy_watson.py");
    let bin = manifest.join("target/release/magic");
    let numpy = python_numpy();
    if !numpy {
        println!("numpy: python3 with NumPy not found, NumPy's side skipped (pip install numpy)");
    }

    // 1. Whole processes.
    if bin.is_file() {
        let ours_csv = out.join("magic-dump.csv");
        let numpy_csv = out.join("numpy-dump.csv");
        let runs = env_usize("RUNS", 20);
        let ours = time_process(runs, || {
            let mut c = Command::new(&bin);
            c.arg("run")
                .arg(&watson)
                .arg("--data")
                .arg(&data)
                .arg("--out")
                .arg(&out)
                .args(["--dump", "1-40", "--dump-csv"])
                .arg(&ours_csv);
            c
        })
        .expect("magic run");
        println!(
            "process: magic run examples/watson.rhai --dump 1-40: {ours:.2} ms (median of {runs})"
        );
        let version = time_process(runs, || {
            let mut c = Command::new(&bin);
            c.arg("--version");
            c
        })
        .expect("magic --version");
        println!("process: magic --version: {version:.2} ms");
        if numpy {
            let py_runs = (runs / 2).max(3);
            let theirs = time_process(py_runs, || {
                let mut c = Command::new("python3");
                c.arg(&script).arg("run").arg(&data).arg(&numpy_csv);
                c
            })
            .expect("numpy_watson.py run");
            let start = time_process(py_runs, || {
                let mut c = Command::new("python3");
                c.args(["-c", "import numpy"]);
                c
            })
            .expect("python3 -c 'import numpy'");
            println!(
                "process: numpy_watson.py run (the same work): {theirs:.2} ms (median of {py_runs}; python3 -c 'import numpy' alone {start:.2} ms)"
            );
            println!(
                "process: ratio NumPy/magic {:.1} (NumPy less its start-up / magic: {:.1})",
                theirs / ours,
                (theirs - start) / ours
            );
            match compare_dumps(&ours_csv, &numpy_csv) {
                Ok((worst, column, same, all)) => {
                    println!(
                        "dumps: worst difference {worst:.2e} of its column's largest value (column {column}); {same} of {all} fields written identically"
                    );
                    assert!(
                        worst <= TOLERANCE,
                        "the NumPy dump differs from ours by {worst:e} of column {column}'s scale (tolerance {TOLERANCE:e})"
                    );
                }
                Err(e) => panic!("the dumps differ in shape: {e}"),
            }
        }
    } else {
        println!(
            "process: {} missing: cargo build --release first",
            bin.display()
        );
    }

    // 2. Batch, one worker.
    let count = env_usize("BATCH_TRIALS", 60);
    let dirs: Vec<PathBuf> = (0..count)
        .map(|i| root.join(format!("trials/trial{i:04}")))
        .collect();
    for (i, dir) in dirs.iter().enumerate() {
        // The spread of benches/batch.rs: arm and table speeds over the
        // memo's range, fixed seeds.
        let arm_hz = 0.09 + 0.0005 * (i % 100) as f64;
        let table_hz = 0.11 + 0.002 * (i % 97) as f64;
        let mut spec = TrialSpec::new(SensorKind::Watson, TableKind::Horiz, arm_hz, table_hz);
        spec.seed = i as u64 + 1;
        trial(dir, &spec);
    }
    let options = BatchOptions {
        script: manifest.join("examples/batch_watson.rhai"),
        trials: dirs.clone(),
        out_dir: root.join("batch-out"),
        jobs: 1,
        shard: None,
        vars: vec![("png".into(), magic::script::ScriptValue::Bool(false))],
        session: SessionOptions::default(),
    };
    let mut outcomes = magic::batch::run(&options, &|_| {}).expect("batch");
    let ours = median(
        (0..5)
            .map(|_| {
                let t0 = Instant::now();
                outcomes = magic::batch::run(&options, &|_| {}).expect("batch");
                t0.elapsed().as_secs_f64() * 1e3 / count as f64
            })
            .collect(),
    );
    assert!(outcomes.iter().all(|o| o.ok()), "a trial failed");
    println!("batch: one worker, {count} trials, batch_watson.rhai without PNG: {ours:.3} ms a trial (median of 5 batches)");
    if numpy {
        let summary = root.join("numpy-summary.csv");
        let o = Command::new("python3")
            .arg(&script)
            .arg("batch")
            .arg("5")
            .arg(&summary)
            .args(&dirs)
            .output()
            .expect("python3");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        let theirs: f64 = text
            .split_whitespace()
            .nth(1)
            .and_then(|v| v.parse().ok())
            .expect("numpy_batch_ms_per_trial");
        println!(
            "batch: warm NumPy loop, the same work: {theirs:.3} ms a trial; ratio NumPy/magic {:.1}",
            theirs / ours
        );
        // The summaries: the same numbers to rounding.
        let (_, rows) = {
            let text = std::fs::read_to_string(&summary).unwrap();
            let mut lines = text.lines();
            let header = lines.next().unwrap().to_string();
            let rows: Vec<Vec<String>> = lines
                .map(|l| l.split(',').map(str::to_string).collect())
                .collect();
            (header, rows)
        };
        let mut worst = 0.0f64;
        for (o, row) in outcomes.iter().zip(&rows) {
            assert_eq!(o.trial, row[0]);
            let get = |k: &str| -> f64 {
                o.results
                    .iter()
                    .find(|(name, _)| name == k)
                    .map(|(_, v)| v.parse().unwrap())
                    .unwrap()
            };
            assert_eq!(get("repaired"), row[2].parse::<f64>().unwrap());
            for (k, col) in [
                ("omega0", 1),
                ("rate_rms_diff", 3),
                ("scale_deg_s_per_v", 4),
            ] {
                let (x, y) = (get(k), row[col].parse::<f64>().unwrap());
                worst = worst.max((x - y).abs() / x.abs());
            }
        }
        println!("batch: summaries agree to {worst:.1e} (relative, worst of omega0, rate_rms_diff, scale over {count} trials)");
        // Both fit the same normal equations (Cholesky here, LU there) and sum
        // the same values: rounding only (measured 3.6e-15).
        assert!(
            worst < 1e-12,
            "the NumPy batch's summaries differ by {worst:e}"
        );
    }
}
