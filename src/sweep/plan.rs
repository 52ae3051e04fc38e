//! The plan of a sweep, checked before anything is written: the
//! frequencies (parsed, or the default ten), each trial's folder, and the
//! output folder and memory the parallel trials need.

use super::options::{SweepError, SweepOptions, BYTES_PER_POINT, MIN_CYCLES};
use super::sensor::SweepSensor;
use std::path::{Path, PathBuf};

/// The default frequencies: ten, log-spaced from 0.02 Hz to the rig's
/// 1.4 Hz, rounded to three significant figures.
pub fn default_frequencies() -> Vec<f64> {
    let (lo, hi, n) = (0.02f64, 1.4f64, 10);
    (0..n)
        .map(|k| {
            let f = lo * (hi / lo).powf(k as f64 / (n - 1) as f64);
            let scale = 10f64.powi(2 - f.log10().floor() as i32);
            (f * scale).round() / scale
        })
        .collect()
}

/// Parses `F1,F2,…` (Hz). Each item must be a finite number; the list may
/// not be empty.
pub fn parse_frequencies(text: &str) -> Result<Vec<f64>, String> {
    if text.trim().is_empty() {
        return Err(
            "--table-hz is empty: give one or more frequencies in Hz, as 0.05,0.1,0.2".into(),
        );
    }
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            let item = item.trim();
            let bad = |why: &str| {
                format!(
                    "--table-hz item {} {why}: give frequencies in Hz separated by commas, as 0.05,0.1,0.2",
                    i + 1
                )
            };
            if item.is_empty() {
                return Err(bad("is empty"));
            }
            match item.parse::<f64>() {
                Ok(f) if f.is_finite() => Ok(f),
                _ => Err(bad(&format!(
                    "'{}' is not a number",
                    item.chars().take(40).collect::<String>().escape_debug()
                ))),
            }
        })
        .collect()
}

/// The folder a frequency's trial goes in: `f0.050` (three decimals, or as
/// many as the frequency needs).
pub fn trial_name(f_hz: f64) -> String {
    let milli = f_hz * 1000.0;
    if (milli - milli.round()).abs() < 1e-9 * milli.abs().max(1.0) {
        format!("f{f_hz:.3}")
    } else {
        format!("f{f_hz}")
    }
}

/// Checks everything before anything is written; returns the trial folders.
pub fn check(sensor: &dyn SweepSensor, options: &SweepOptions) -> Result<Vec<PathBuf>, SweepError> {
    let freqs = &options.frequencies_hz;
    if freqs.is_empty() {
        return Err(SweepError::Refused(
            "no frequencies to sweep: give --table-hz F1,F2,…".into(),
        ));
    }
    if options.jobs > crate::batch::MAX_JOBS {
        return Err(format!(
            "--jobs {} is more than the {} worker threads a sweep may start (0 means one per core)",
            options.jobs,
            crate::batch::MAX_JOBS
        )
        .into());
    }
    if !(options.amplitude_deg.is_finite() && options.amplitude_deg > 0.0) {
        return Err(format!(
            "--amplitude-deg {}: the table must move to be swept; give an amplitude above 0 (at most 45)",
            options.amplitude_deg
        ).into());
    }
    let record_s = options.points as f64 / crate::memo::SAMPLE_HZ;
    let mut names: Vec<String> = Vec::with_capacity(freqs.len());
    for &f in freqs {
        if !(f.is_finite() && f > 0.0) {
            return Err(format!(
                "--table-hz {f}: a sweep frequency must be above 0 Hz (0 is the table still)"
            )
            .into());
        }
        sensor.check(f, options)?;
        if f * record_s < MIN_CYCLES {
            return Err(format!(
                "--table-hz {f}: {} points at {} Hz hold {:.1} cycles, fewer than the {MIN_CYCLES} a sine fit needs; give --points {} or more",
                options.points,
                crate::memo::SAMPLE_HZ,
                f * record_s,
                (MIN_CYCLES / f * crate::memo::SAMPLE_HZ).ceil()
            ).into());
        }
        let name = trial_name(f);
        if names.contains(&name) {
            return Err(format!("--table-hz lists {f} Hz twice (trial folder '{name}')").into());
        }
        names.push(name);
    }
    let workers = match options.jobs {
        0 => rayon::current_num_threads(),
        n => n,
    }
    .min(freqs.len()) as u64;
    options
        .budget
        .check_bytes(
            &format!("{workers} trials of {} points held at once", options.points),
            workers * options.points as u64 * sensor.samples_per_point() * BYTES_PER_POINT,
        )
        .map_err(|e| format!("{e}; give fewer --points or --jobs"))?;

    let out = &options.out_dir;
    if let Ok(meta) = std::fs::symlink_metadata(out) {
        if !meta.is_dir() {
            return Err(format!("--out '{}' exists and is not a folder", out.display()).into());
        }
        if let Some(file) = recording_in(out)? {
            return Err(format!(
                "--out '{}' is a trial folder (it holds {file}); a sweep writes its trials into folders of its own, never into a data folder: give --out a new folder",
                out.display()
            ).into());
        }
    }
    let resolved = crate::script::paths::resolve_lenient(out);
    if let Some(parent) = resolved.parent().filter(|p| p.is_dir()) {
        if let Some(file) = recording_in(parent)? {
            return Err(format!(
                "--out '{}' lies inside the trial folder '{}' (it holds {file}); outputs never go into a data folder: give --out a folder of its own",
                out.display(),
                parent.display()
            ).into());
        }
    }
    let dirs: Vec<PathBuf> = names.iter().map(|n| out.join(n)).collect();
    for dir in &dirs {
        let Ok(meta) = std::fs::symlink_metadata(dir) else {
            continue;
        };
        if !meta.is_dir() {
            return Err(format!(
                "'{}' exists and is not a folder, so this frequency's trial cannot go there; move it away",
                dir.display()
            ).into());
        }
        // A folder magic did not make (no manifest) is refused now, before
        // any trial runs, rather than by the trial's own writer half-way.
        if let Err(e @ crate::io::staging::OutputFolderError::Foreign { .. }) =
            crate::io::staging::inspect(dir, "sweep", true)
        {
            return Err(e.to_string().into());
        }
        if !options.overwrite {
            if let Some(file) = recording_in(dir)? {
                return Err(format!(
                    "'{}' already holds a trial ({file}) from an earlier sweep; give --overwrite to replace the sweep's trials, or another --out",
                    dir.display()
                ).into());
            }
        }
    }
    for output in ["bode.csv", "bode.png"] {
        if out.join(output).is_dir() {
            return Err(format!(
                "'{}' is a folder, so the sweep's {output} could not be written; move it away",
                out.join(output).display()
            )
            .into());
        }
    }
    Ok(dirs)
}

/// The first recording (`.mg2` file) or `trial.toml` in `dir`, if any.
fn recording_in(dir: &Path) -> Result<Option<String>, String> {
    let listing =
        std::fs::read_dir(dir).map_err(|e| format!("cannot list '{}': {e}", dir.display()))?;
    let mut found: Vec<String> = listing
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".mg2") || n == "trial.toml")
        .collect();
    found.sort();
    Ok(found.into_iter().next())
}
