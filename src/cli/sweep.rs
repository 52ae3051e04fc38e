//! `magic sweep`: a Bode sweep of one sensor on the twin, `bode.csv`,
//! `bode.png` and the table on standard output.

use super::error::CliResult;
use crate::rig::{SensorKind, TableKind};
use crate::sweep::{FileSensor, MemoSensor, SweepOptions, SweepSensor};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct SweepArgs {
    /// The sensor: humino, schinc (inclinometers) or gyro (its pitch pickoff).
    #[arg(
        long,
        required_unless_present = "sensor_file",
        conflicts_with = "sensor_file"
    )]
    pub sensor: Option<SensorKind>,
    /// A sensor description file (docs/sensor-file.md) in place of --sensor.
    #[arg(long, value_name = "FILE")]
    pub sensor_file: Option<PathBuf>,
    /// With --sensor-file: the channel to measure, of any kind, recorded by
    /// the rig or by the sensor's logger (default: the first one the table
    /// drives).
    #[arg(long, requires = "sensor_file")]
    pub channel: Option<String>,
    /// The table: vert (pitching) or, for a sensor file's channel, horiz (yawing).
    #[arg(long, default_value = "vert")]
    pub table: TableKind,
    /// Table frequencies, Hz, separated by commas (each in 0..=1.4); default
    /// ten log-spaced from 0.02 to 1.4.
    #[arg(long, value_name = "F1,F2,…", allow_hyphen_values = true)]
    pub table_hz: Option<String>,
    /// Output folder: one trial per frequency under OUT/f<freq>/, bode.csv, bode.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Mean arm rotation frequency, Hz (0: the arm still, so the table alone
    /// moves the sensor and φ is its whole input).
    #[arg(long, default_value_t = 0.0)]
    pub arm_hz: f64,
    /// Table oscillation amplitude, degrees.
    #[arg(long, default_value_t = 20.0)]
    pub amplitude_deg: f64,
    /// Random seed of every trial (each folder equals `magic simulate` with it).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(..=i64::MAX as u64))]
    pub seed: u64,
    /// Samples per channel of each trial, at 3 Hz.
    #[arg(long, default_value_t = 2048)]
    pub points: usize,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// Replace the trials an earlier sweep left in OUT.
    #[arg(long)]
    pub overwrite: bool,
    /// Megabytes the trials held at once may take (about 256 bytes a point each).
    #[arg(long, value_name = "MB", default_value_t = crate::budget::DEFAULT_MAX_MEMORY >> 20)]
    pub max_memory: u64,
}

pub fn sweep(args: SweepArgs) -> CliResult {
    // A sensor file is one more implementation of `SweepSensor`.
    match (&args.sensor, &args.sensor_file) {
        (Some(kind), _) => run_sweep(&MemoSensor::new(*kind, args.table)?, &args),
        (None, Some(path)) => {
            let text =
                crate::io::open::read_text(path, crate::rig::sensor_file::MAX_SENSOR_FILE_BYTES)
                    .map_err(|e| e.to_string())?;
            let sensor = FileSensor::new(
                &text,
                path.display().to_string(),
                args.table,
                args.channel.as_deref(),
            )?;
            run_sweep(&sensor, &args)
        }
        (None, None) => Err("give --sensor NAME or --sensor-file FILE".into()),
    }
}

fn run_sweep(sensor: &dyn SweepSensor, args: &SweepArgs) -> CliResult {
    let frequencies_hz = match &args.table_hz {
        Some(text) => crate::sweep::parse_frequencies(text)?,
        None => crate::sweep::default_frequencies(),
    };
    let options = SweepOptions {
        frequencies_hz,
        arm_hz: args.arm_hz,
        amplitude_deg: args.amplitude_deg,
        points: args.points,
        seed: args.seed,
        out_dir: args.out.clone(),
        jobs: args.jobs,
        overwrite: args.overwrite,
        budget: crate::budget::Budget::unlimited()
            .with_max_bytes(args.max_memory.saturating_mul(1 << 20)),
    };
    // Refusals first, so a bad command prints only its error.
    crate::sweep::check(sensor, &options)?;
    if args.arm_hz > 0.0 {
        eprintln!(
            "warning: --arm-hz {}: with the arm turning, the sensor also feels the arm's accelerations (an inclinometer reads φ + atan(ÿ/(g + z̈)), Eq. 13), so the gain against the table angle is not its dynamics alone",
            args.arm_hz
        );
    }
    let report = |o: &crate::sweep::PointOutcome| {
        if let Err(e) = &o.result {
            eprintln!("{} Hz ({}) failed:\n{e}", o.freq_hz, o.dir.display());
        }
    };
    let sweep = crate::sweep::run(sensor, &options, &report)?;
    print!("{}", crate::sweep::table_text(&sweep));
    println!(
        "{} trials in {}; wrote bode.csv and bode.png there",
        sweep.points.len(),
        args.out.display()
    );
    Ok(())
}
