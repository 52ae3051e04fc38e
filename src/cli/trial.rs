//! `magic simulate` and `magic armfit`: make a trial folder, fit its arm speed.

use crate::rig::{self, SensorKind, TableKind, TrialSpec};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct SimulateArgs {
    /// The sensor: gyro, watson, humino, schinc or schacc.
    #[arg(long)]
    pub sensor: SensorKind,
    /// The table: horiz (yawing) or vert (pitching).
    #[arg(long)]
    pub table: TableKind,
    /// Mean arm rotation frequency, Hz (the rig: 0.06 to 0.15).
    #[arg(long)]
    pub arm_hz: f64,
    /// Table drive frequency, Hz.
    #[arg(long)]
    pub table_hz: f64,
    /// Table oscillation amplitude, degrees.
    #[arg(long, default_value_t = 20.0)]
    pub amplitude: f64,
    /// Samples per channel at 3 Hz.
    #[arg(long, default_value_t = 2048)]
    pub points: usize,
    /// Random seed: the same seed gives byte-identical files (0 to 2^63 − 1,
    /// which trial.toml can record).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(..=i64::MAX as u64))]
    pub seed: u64,
    /// Noise scale: 1 is what the memo's sensors show, 0 none.
    #[arg(long, default_value_t = 1.0)]
    pub noise: f64,
    /// The trial folder to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing trial in the folder (its recordings are deleted).
    #[arg(long)]
    pub overwrite: bool,
}

pub fn simulate(args: SimulateArgs) -> Result<(), String> {
    let spec = TrialSpec {
        amplitude_deg: args.amplitude,
        points: args.points,
        seed: args.seed,
        noise_scale: args.noise,
        ..TrialSpec::new(args.sensor, args.table, args.arm_hz, args.table_hz)
    };
    if let Some(w) = arm_speed_warning(args.arm_hz) {
        eprintln!("{w}");
    }
    let summary =
        rig::simulate(&spec, &args.out, args.overwrite).map_err(|e| format!("error: {e}"))?;
    println!(
        "wrote {} ({} points): {}",
        summary.dir.display(),
        summary.points,
        summary.files.join(", ")
    );
    if !summary.flyback_indices.is_empty() {
        println!(
            "planted {} arm-angle samples caught in the fly-back",
            summary.flyback_indices.len()
        );
    }
    Ok(())
}

/// A warning for an arm speed the real rig never ran at (it turned at 0.06
/// to 0.15 Hz); past 3/17 Hz the 3 Hz sampling gives fewer than the 17
/// samples a turn that armfit's 8 harmonics need.
fn arm_speed_warning(arm_hz: f64) -> Option<String> {
    let armfit_limit = 3.0 / 17.0;
    if arm_hz > armfit_limit {
        Some(format!(
            "warning: --arm-hz {arm_hz} is past {armfit_limit:.3} Hz: fewer than 17 samples a turn at 3 Hz, so `magic armfit` will refuse this trial (the rig turned at 0.06 to 0.15 Hz)"
        ))
    } else if !(0.06..=0.15).contains(&arm_hz) {
        Some(format!(
            "warning: --arm-hz {arm_hz} is outside the 0.06 to 0.15 Hz the rig turned at; the trial is simulated as asked"
        ))
    } else {
        None
    }
}

#[derive(Args)]
pub struct ArmfitArgs {
    /// A trial folder holding roti.mg2 and limfr; armfit writes acoeff,
    /// bcoeff, freq and align there.
    pub dir: PathBuf,
    /// Megabytes the fit may allocate (about 42 bytes per sample).
    #[arg(long, value_name = "MB", default_value_t = crate::budget::DEFAULT_MAX_MEMORY >> 20)]
    pub max_memory: u64,
}

pub fn armfit(args: ArmfitArgs) -> Result<(), String> {
    let budget =
        crate::budget::Budget::unlimited().with_max_bytes(args.max_memory.saturating_mul(1 << 20));
    let report = crate::armfit::armfit_folder_within(&args.dir, &budget)
        .map_err(|e| format!("error: {e}"))?;
    println!("{report}");
    println!(
        "wrote acoeff, bcoeff, freq and align in {}",
        args.dir.display()
    );
    Ok(())
}
