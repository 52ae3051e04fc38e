//! `paper --seeds N`: each row over seeds 1..=N.

use super::{CheckKind, CheckRow};

/// One §6 row over seeds 1..=N: its value on each seed and how many pass.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedSpread {
    pub id: &'static str,
    pub kind: CheckKind,
    pub claim: String,
    pub unit: &'static str,
    /// The value on seeds 1, 2, … (NaN where a seed lacked the row).
    pub values: Vec<f64>,
    pub passes: usize,
    pub seeds: usize,
}

impl SeedSpread {
    /// (min, median, max) of the finite values (NaNs if none).
    pub fn min_median_max(&self) -> (f64, f64, f64) {
        let mut v: Vec<f64> = self
            .values
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            return (f64::NAN, f64::NAN, f64::NAN);
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        (v[0], median, v[n - 1])
    }
    /// "PASS" on every seed, "FAIL" on none, otherwise "SPLIT".
    pub fn verdict(&self) -> &'static str {
        if self.passes == self.seeds {
            "PASS"
        } else if self.passes == 0 {
            "FAIL"
        } else {
            "SPLIT"
        }
    }
}

/// Gathers the rows of `fixed` (the figures' run, for the order and the
/// wording) over the per-seed runs.
pub fn spread_over_seeds(fixed: &[CheckRow], per_seed: &[Vec<CheckRow>]) -> Vec<SeedSpread> {
    fixed
        .iter()
        .map(|row| {
            let found: Vec<Option<&CheckRow>> = per_seed
                .iter()
                .map(|rows| rows.iter().find(|r| r.id == row.id))
                .collect();
            SeedSpread {
                id: row.id,
                kind: row.kind,
                claim: row.claim.clone(),
                unit: row.unit,
                values: found
                    .iter()
                    .map(|r| r.map_or(f64::NAN, |r| r.value))
                    .collect(),
                passes: found.iter().filter(|r| r.is_some_and(|r| r.pass)).count(),
                seeds: per_seed.len(),
            }
        })
        .collect()
}
