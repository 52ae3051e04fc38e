//! The peers' recorded outputs under `tests/fixtures/sigproc/` (SciPy,
//! NumPy, allantools; each file's generating call beside it) and the
//! comparisons the signal suites make against them.

use std::collections::HashMap;

/// The text of `tests/fixtures/sigproc/<rel>`, or a panic naming it.
pub fn read(rel: &str) -> String {
    let path = format!(
        "{}/tests/fixtures/sigproc/{rel}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A file of one number a line, `#` lines skipped.
pub fn column(rel: &str) -> Vec<f64> {
    read(rel)
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|l| {
            l.trim()
                .parse()
                .unwrap_or_else(|e| panic!("{rel}: {l}: {e}"))
        })
        .collect()
}

/// A file of `name v v v …` records (one a line, `#` lines skipped).
pub fn records(rel: &str) -> HashMap<String, Vec<f64>> {
    read(rel)
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|l| {
            let mut it = l.split(' ');
            let name = it.next().expect("a name").to_string();
            let values = it
                .map(|v| {
                    v.parse()
                        .unwrap_or_else(|e| panic!("{rel}: {name}: {v}: {e}"))
                })
                .collect();
            (name, values)
        })
        .collect()
}

/// The rows of `text` whose first word is `tag`, as numbers.
pub fn rows(text: &str, tag: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| l.split_whitespace().next() == Some(tag))
        .map(|l| {
            l.split_whitespace()
                .skip(1)
                .map(|v| v.parse().unwrap_or_else(|e| panic!("{l}: {e}")))
                .collect()
        })
        .collect()
}

/// |got − want| / |want|, or |got| when want is 0.
pub fn rel_err(got: f64, want: f64) -> f64 {
    if want == 0.0 {
        got.abs()
    } else {
        ((got - want) / want).abs()
    }
}

/// `got` within `tol` of `want`, relatively.
pub fn assert_rel(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        rel_err(got, want) <= tol,
        "{what}: {got:e} vs {want:e} (relative error {:e} > {tol:e})",
        rel_err(got, want)
    );
}

/// Every value within `rel` of the reference's largest magnitude (the
/// scale SciPy's own tests compare signals at).
pub fn assert_close(name: &str, got: &[f64], want: &[f64], rel: f64) {
    assert_eq!(got.len(), want.len(), "{name}: length");
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= rel * scale,
            "{name}[{i}]: {g} vs the reference {w} (scale {scale})"
        );
    }
}
