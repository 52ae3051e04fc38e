//! `magic batch` end to end: simulated Watson trials (true scale 3.18 °/s/V),
//! a broken trial and a missing folder, run through the real binary.

mod common;

use magic::rig::{SensorKind, TableKind, TrialSpec};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::MAGIC;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/batch_watson.rhai")
}

fn temp(name: &str) -> PathBuf {
    common::scratch_dir("batch", name)
}

/// Simulates `count` Watson trials on the yawing table, seeds 1, 2, …, and
/// fits their arm speed.
fn watson_trials(root: &Path, count: u64) -> Vec<PathBuf> {
    (1..=count)
        .map(|seed| {
            let dir = root.join(format!("watson{seed}"));
            let mut spec = TrialSpec::new(SensorKind::Watson, TableKind::Horiz, 0.12, 0.17);
            spec.seed = seed;
            spec.points = 1024;
            magic::rig::simulate(&spec, &dir, false).unwrap();
            // The memo's FORTRAN step, as `magic armfit DIR` runs it.
            magic::armfit::armfit_folder(&dir).unwrap();
            dir
        })
        .collect()
}

fn read_summary(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

fn batch(args: &[&str]) -> std::process::Output {
    Command::new(MAGIC)
        .arg("batch")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn good_trials_are_measured_and_bad_ones_reported_and_skipped() {
    let root = temp("mixed");
    let mut trials = watson_trials(&root.join("data"), 3);
    // A broken recording: an empty phi.mg2 beside real files.
    let broken = root.join("data/broken");
    std::fs::create_dir_all(&broken).unwrap();
    for f in [
        "roti.mg2",
        "rate.mg2",
        "limfr",
        "acoeff",
        "bcoeff",
        "trial.toml",
    ] {
        std::fs::copy(trials[0].join(f), broken.join(f)).unwrap();
    }
    std::fs::write(broken.join("phi.mg2"), b"").unwrap();
    trials.push(broken);
    trials.push(root.join("data/missing"));
    let before = common::snapshot(&root.join("data"));

    let out = root.join("out");
    let mut args = vec![
        "--script".to_string(),
        script().display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--quiet".into(),
        "--jobs".into(),
        "2".into(),
    ];
    args.extend(trials.iter().map(|t| t.display().to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let result = batch(&args);
    let stderr = String::from_utf8_lossy(&result.stderr);

    assert!(
        !result.status.success(),
        "a failed trial must fail the batch"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("3 ok, 2 failed"), "{stderr}");
    assert!(
        stderr.contains("phi.mg2") && stderr.contains("broken"),
        "the error names the trial and the file: {stderr}"
    );
    assert!(
        stderr.contains("'") && stderr.contains("missing"),
        "{stderr}"
    );

    let rows = read_summary(&out.join("summary.csv"));
    assert_eq!(rows.len(), 5);
    let by_trial: BTreeMap<&str, &BTreeMap<String, String>> =
        rows.iter().map(|r| (r["trial"].as_str(), r)).collect();
    for seed in 1..=3 {
        let row = by_trial[format!("watson{seed}").as_str()];
        assert_eq!(row["status"], "ok", "{row:?}");
        // The simulated sensor's true scale is 3.18 °/s/V (the memo's
        // calibration); the regression through the filtered, quantised
        // channels recovers it to a few parts per thousand.
        let scale: f64 = row["scale_deg_s_per_v"].parse().unwrap();
        assert!((scale - 3.18).abs() < 0.02, "scale {scale}");
        // ω0 of a 0.12 Hz arm, from armfit() inside the script.
        let omega0: f64 = row["omega0"].parse().unwrap();
        assert!((omega0 - 0.12 * std::f64::consts::TAU).abs() < 1e-3 * omega0);
        assert!(out.join(format!("watson{seed}/rate.png")).is_file());
    }
    for name in ["broken", "missing"] {
        let row = by_trial[name];
        assert_eq!(row["status"], "failed");
        assert!(!row["error"].is_empty());
        assert_eq!(row["scale_deg_s_per_v"], "");
    }
    assert_eq!(
        common::snapshot(&root.join("data")),
        before,
        "the batch changed a data folder"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn shards_split_the_folders_and_one_or_two_jobs_agree() {
    let root = temp("shard");
    let trials = watson_trials(&root.join("data"), 4);
    let names: Vec<String> = trials.iter().map(|t| t.display().to_string()).collect();
    let script = script();
    let run = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "--script",
            script.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--set",
            "png=false",
        ];
        args.extend(extra);
        args.extend(names.iter().map(String::as_str));
        let r = batch(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    };

    let whole = root.join("whole");
    run(&whole, &["--jobs", "1"]);
    let one_job = read_summary(&whole.join("summary.csv"));
    let two = root.join("two");
    run(&two, &["--jobs", "2"]);
    let two_jobs = read_summary(&two.join("summary.csv"));
    let results = |rows: &[BTreeMap<String, String>]| -> Vec<(String, String)> {
        rows.iter()
            .map(|r| (r["trial"].clone(), r["scale_deg_s_per_v"].clone()))
            .collect()
    };
    assert_eq!(results(&one_job), results(&two_jobs));
    assert!(
        !whole.join("watson1/rate.png").exists(),
        "png=false skips the figure"
    );

    let shards = root.join("shards");
    let mut seen = Vec::new();
    for index in 0..2 {
        run(&shards, &["--shard", &format!("{index}/2")]);
        let rows = read_summary(&shards.join(format!("summary-shard-{index}-of-2.csv")));
        assert_eq!(rows.len(), 2);
        seen.extend(results(&rows));
    }
    seen.sort();
    assert_eq!(
        seen,
        results(&one_job),
        "the shards together are the whole batch"
    );
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn refuses_an_output_folder_inside_a_trial_and_clashing_names() {
    let root = temp("refuse");
    let trials = watson_trials(&root.join("a"), 1);
    let before = common::snapshot(&trials[0]);
    let inside = trials[0].join("out");
    let r = batch(&[
        "--script",
        script().to_str().unwrap(),
        "--out",
        inside.to_str().unwrap(),
        trials[0].to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(stderr.contains("lies inside the trial folder"), "{stderr}");

    // An output folder holding the trials would put outputs beside recordings.
    let r = batch(&[
        "--script",
        script().to_str().unwrap(),
        "--out",
        root.join("a").to_str().unwrap(),
        trials[0].to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(stderr.contains("lies inside the output folder"), "{stderr}");

    // Two folders named watson1 would mix their outputs.
    let twin = watson_trials(&root.join("b"), 1);
    let r = batch(&[
        "--script",
        script().to_str().unwrap(),
        "--out",
        root.join("out").to_str().unwrap(),
        trials[0].to_str().unwrap(),
        twin[0].to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(stderr.contains("share the name 'watson1'"), "{stderr}");

    // A script that does not compile stops the batch before any trial runs.
    let bad = root.join("bad.rhai");
    std::fs::write(&bad, "point(1, 2;\n").unwrap();
    let r = batch(&[
        "--script",
        bad.to_str().unwrap(),
        "--out",
        root.join("out2").to_str().unwrap(),
        trials[0].to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(stderr.contains("bad.rhai:1:"), "{stderr}");
    assert!(!root.join("out2/summary.csv").exists());
    // The inside-the-trial check came before anything was made there.
    assert!(!inside.exists());
    assert_eq!(common::snapshot(&trials[0]), before);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn runaway_recursion_in_a_worker_thread_is_stopped_not_crashed() {
    // Worker threads need the stack the call-depth cap was sized for: the
    // deepest allowed recursion must end in an error, not a stack overflow.
    let root = temp("recursion");
    let trials: Vec<PathBuf> = (0..2).map(|i| root.join(format!("t{i}"))).collect();
    for t in &trials {
        std::fs::create_dir_all(t).unwrap();
    }
    let script = root.join("rec.rhai");
    std::fs::write(&script, "fn f(n) { f(n + 1) }\nf(0)\n").unwrap();
    let r = batch(&[
        "--script",
        script.to_str().unwrap(),
        "--out",
        root.join("out").to_str().unwrap(),
        "--jobs",
        "2",
        "--max-call-depth",
        "256",
        "--quiet",
        trials[0].to_str().unwrap(),
        trials[1].to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("0 ok, 2 failed"), "{stderr}");
    assert_eq!(stderr.matches("call-depth limit").count(), 2, "{stderr}");
    let _ = std::fs::remove_dir_all(&root);
}
