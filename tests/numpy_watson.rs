//! The Watson analysis against NumPy, in `cargo test` (issue 27): frames
//! 1-40 of `magic run examples/watson.rhai --dump 1-40` on a simulated
//! trial, compared with the same analysis written independently in NumPy
//! (benches/compare/numpy_watson.py, step by step as the macros do), whose
//! dump of the same trial is committed as a fixture
//! (tests/fixtures/numpy_watson/dump.csv; its generating commands in
//! make_dump.sh beside it). The benchmark compare_watson makes the same
//! comparison live; this test keeps it when Python is absent.

mod common;

use common::{magic, scratch_dir};
use std::path::Path;

/// Both sides evaluate the same formulas in binary64 from the same integer
/// counts and differ only by rounding (NumPy's sin/cos against the engine's,
/// the Fourier series harmonic by harmonic against the angle-addition
/// recurrence, sums in another order): measured at most 1.5e-15 of a
/// column's largest value (the Fourier frames 22 and 23). 1e-13 leaves a
/// margin near 100 and still catches a wrong constant or a one-point slip
/// (1e-6 or more). Scaled by the column because a value near a zero
/// crossing carries the absolute rounding of its larger terms.
const TOLERANCE: f64 = 1e-13;

fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("").to_string();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or_else(|e| panic!("{l}: {e}")))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn the_watson_dump_agrees_with_numpys_to_rounding() {
    let dir = scratch_dir("numpy_watson", "trial");
    let trial = dir.join("trial");
    let out = magic()
        .args(["simulate", "--sensor", "watson", "--table", "horiz"])
        .args([
            "--arm-hz",
            "0.1",
            "--table-hz",
            "0.05",
            "--seed",
            "1",
            "--out",
        ])
        .arg(&trial)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = magic().arg("armfit").arg(&trial).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ours = dir.join("magic-dump.csv");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/watson.rhai");
    let out = magic()
        .arg("run")
        .arg(&script)
        .arg("--data")
        .arg(&trial)
        .args(["--dump", "1-40", "--dump-csv"])
        .arg(&ours)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/numpy_watson/dump.csv");
    let (h1, a) = read_csv(&ours);
    let (h2, b) = read_csv(&fixture);
    assert_eq!(h1, h2, "the dumps' headers differ");
    assert_eq!(h1.split(',').count(), 42, "point, x and frames 1-40");
    assert_eq!(a.len(), b.len(), "the dumps' point counts differ");
    assert!(
        a.len() > 2000,
        "a 2048-point trial from point 5: {}",
        a.len()
    );
    for (c, name) in h1.split(',').enumerate() {
        let scale = a.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x[c] - y[c]).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= TOLERANCE * scale.max(f64::MIN_POSITIVE),
            "column {name}: NumPy differs by {worst:e} against a scale of {scale:e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
