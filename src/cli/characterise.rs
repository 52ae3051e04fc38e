//! `magic characterise`: a sensor's calibration sheet from rig trials
//! (planned and simulated on the twin, or recorded), with uncertainties.

use super::error::CliResult;
use crate::characterise::{CharacteriseOptions, TableChoice};
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct CharacteriseArgs {
    /// The sensor file: what the channels are and their nominal values.
    #[arg(long, value_name = "FILE")]
    pub sensor_file: PathBuf,
    /// Output folder: calibration.csv, calibration.md, calibration.html,
    /// the figures, and (planned programme) the simulated trials under trials/.
    #[arg(long)]
    pub out: PathBuf,
    /// Recorded trial folders to characterise from (default: plan and
    /// simulate the programme on the twin).
    #[arg(long, value_name = "T", num_args = 1..)]
    pub trials: Vec<PathBuf>,
    /// Tables of the planned programme: vert, horiz or both.
    #[arg(long, default_value = "both")]
    pub table: String,
    /// Repetitions of the planned programme, each with its own seeds.
    #[arg(long, default_value_t = 1)]
    pub seeds: usize,
    /// The small programme (1200 s static, six 200 s sweeps a table).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    pub jobs: usize,
    /// First seed of the planned trials.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(..=i64::MAX as u64))]
    pub seed: u64,
    /// Megabytes the work may hold at once.
    #[arg(long, value_name = "MB", default_value_t = crate::budget::DEFAULT_MAX_MEMORY >> 20)]
    pub max_memory: u64,
}

pub fn characterise(args: CharacteriseArgs) -> CliResult {
    let text = crate::io::open::read_text(
        &args.sensor_file,
        crate::rig::sensor_file::MAX_SENSOR_FILE_BYTES,
    )
    .map_err(|e| e.to_string())?;
    let options = CharacteriseOptions {
        sensor_path: args.sensor_file.display().to_string(),
        sensor_text: text,
        out_dir: args.out.clone(),
        trials: args.trials.clone(),
        table: TableChoice::parse(&args.table).map_err(|e| e.to_string())?,
        seeds: args.seeds,
        quick: args.quick,
        jobs: args.jobs,
        seed: args.seed,
        programme: None,
        budget: crate::budget::Budget::unlimited()
            .with_max_bytes(args.max_memory.saturating_mul(1 << 20)),
    };
    let result = crate::characterise::run(&options).map_err(|e| e.to_string())?;
    crate::characterise::write(&result, &args.out).map_err(|e| e.to_string())?;
    for ch in &result.channels {
        println!("{} ({})", ch.name, ch.unit);
        for q in &ch.quantities {
            println!(
                "  {:<22} {:>28} {}",
                q.quantity,
                crate::characterise::sheet::pm(q.estimate, q.std_error),
                q.unit
            );
        }
        for n in &ch.notes {
            eprintln!("note: {}: {n}", ch.name);
        }
    }
    println!(
        "{} trials; wrote calibration.csv, calibration.md and calibration.html in {}",
        result.trials.len(),
        args.out.display()
    );
    Ok(())
}
