//! `magic simulate` and `magic armfit`: make a trial folder, fit its arm speed.

use super::error::CliResult;
use crate::rig::{self, SensorDef, SensorTrialSpec, TableKind};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct SimulateArgs {
    /// A shipped sensor (see `magic sensors`): gyro, watson, humino, schinc,
    /// schacc or mems_imu; shorthand for its file in sensors/.
    #[arg(
        long,
        required_unless_present = "sensor_file",
        conflicts_with = "sensor_file"
    )]
    pub sensor: Option<String>,
    /// A sensor description file (TOML, docs/sensor-file.md).
    #[arg(long, value_name = "FILE")]
    pub sensor_file: Option<PathBuf>,
    /// The table: horiz (yawing) or vert (pitching).
    #[arg(long)]
    pub table: TableKind,
    /// Mean arm rotation frequency, Hz (the rig: 0.06 to 0.15).
    #[arg(
        long,
        required_unless_present = "static_rig",
        conflicts_with = "static_rig"
    )]
    pub arm_hz: Option<f64>,
    /// Table drive frequency, Hz.
    #[arg(
        long,
        required_unless_present = "static_rig",
        conflicts_with = "static_rig"
    )]
    pub table_hz: Option<f64>,
    /// The rig at rest: arm and table still (for noise and bias); give
    /// --duration-s.
    #[arg(long = "static", requires = "duration_s")]
    pub static_rig: bool,
    /// Length of a --static trial, s (points = 3 × this).
    #[arg(long, requires = "static_rig", conflicts_with = "points")]
    pub duration_s: Option<f64>,
    /// Table oscillation amplitude, degrees.
    #[arg(long, default_value_t = 20.0)]
    pub amplitude: f64,
    /// Samples per channel at 3 Hz.
    #[arg(long, default_value_t = 2048)]
    pub points: usize,
    /// Random seed: the same seed gives byte-identical files (0 to 2^63 − 1,
    /// which trial.toml can record). Without it the seed is drawn from the
    /// set-up (sensor, table, frequencies, amplitude): the same set-up gives
    /// the same trial, another set-up its own arm speed law and noise.
    #[arg(long, value_parser = clap::value_parser!(u64).range(..=i64::MAX as u64))]
    pub seed: Option<u64>,
    /// Noise scale: 1 is what the memo's sensors show (and the sensor file's
    /// own noise), 0 none.
    #[arg(long, default_value_t = 1.0)]
    pub noise: f64,
    /// The trial folder to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing trial in the folder (its recordings are deleted).
    #[arg(long)]
    pub overwrite: bool,
    /// Megabytes the trial may hold in memory (a logger's CSV is about 80
    /// bytes a sample: a one-hour 100 Hz IMU trial needs about 30 MB).
    #[arg(long, value_name = "MB", default_value_t = crate::budget::DEFAULT_MAX_MEMORY >> 20)]
    pub max_memory: u64,
}

/// The longest --static trial, s (a day: 259 200 rig samples).
const MAX_STATIC_S: f64 = 86_400.0;

pub fn simulate(args: SimulateArgs) -> CliResult {
    let (sensor, sensor_file) = match (&args.sensor, &args.sensor_file) {
        (_, Some(path)) => (SensorDef::read(path)?, Some(path.display().to_string())),
        (Some(name), None) => (SensorDef::shipped(name)?, None),
        (None, None) => return Err("give --sensor NAME or --sensor-file FILE".into()),
    };
    let spec = if args.static_rig {
        let duration = args.duration_s.unwrap_or(0.0);
        if !(duration.is_finite() && (16.0 / 3.0..=MAX_STATIC_S).contains(&duration)) {
            return Err(format!(
                "--duration-s {duration} must lie in 5.34..={MAX_STATIC_S} s (at least 16 samples at 3 Hz)"
            ).into());
        }
        SensorTrialSpec {
            sensor_file,
            amplitude_deg: args.amplitude,
            noise_scale: args.noise,
            ..SensorTrialSpec::at_rest(sensor, args.table, duration)
        }
    } else {
        let arm_hz = args.arm_hz.unwrap_or(0.0);
        if let Some(w) = arm_speed_warning(arm_hz) {
            eprintln!("{w}");
        }
        SensorTrialSpec {
            sensor_file,
            amplitude_deg: args.amplitude,
            points: args.points,
            noise_scale: args.noise,
            ..SensorTrialSpec::new(sensor, args.table, arm_hz, args.table_hz.unwrap_or(0.0))
        }
    };
    let spec = SensorTrialSpec {
        seed: args.seed.unwrap_or_else(|| spec.setup_seed()),
        ..spec
    };
    let budget =
        crate::budget::Budget::unlimited().with_max_bytes(args.max_memory.saturating_mul(1 << 20));
    let summary = rig::engine::run_within(&spec, &budget)
        .and_then(|trial| trial.write(&args.out, args.overwrite))?;
    println!(
        "wrote {} ({} points, seed {}{}): {}",
        summary.dir.display(),
        summary.points,
        spec.seed,
        if args.seed.is_some() {
            ""
        } else {
            ", from the set-up; --seed N for another run"
        },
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

/// `magic sensors`: the shipped sensor files.
pub fn sensors() -> CliResult {
    println!("{:<9} {:<24} description", "sensor", "channels");
    for (name, _) in rig::sensor_file::SHIPPED {
        let def = SensorDef::shipped(name)?;
        let channels = def
            .channels
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(",");
        println!("{:<9} {:<24} {}", def.name, channels, def.description);
    }
    println!(
        "(files in sensors/; give one with --sensor NAME, or your own with --sensor-file FILE)"
    );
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

pub fn armfit(args: ArmfitArgs) -> CliResult {
    let budget =
        crate::budget::Budget::unlimited().with_max_bytes(args.max_memory.saturating_mul(1 << 20));
    let report = crate::armfit::armfit_folder_within(&args.dir, &budget)?;
    println!("{report}");
    println!(
        "wrote acoeff, bcoeff, freq and align in {}",
        args.dir.display()
    );
    Ok(())
}
