//! `magic paper`: the memo's figures and a report from simulated trials.

use super::error::CliResult;
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct PaperArgs {
    /// Output folder for fig05.png … fig30.png, report.md, report.html and the trials.
    #[arg(long, default_value = "out/paper")]
    out: PathBuf,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also write each figure as SVG (figNN.svg) beside its PNG, for print.
    #[arg(long)]
    svg: bool,
    /// Draw a residual panel (measured − calculated, rms and max) under each comparison.
    #[arg(long)]
    residuals: bool,
    /// Print scale of the PNGs, a number from 1 to 8: K times the pixels in
    /// each direction with text, lines, marks and margins scaled alike (the
    /// same picture at K times the resolution), 96·K dpi recorded in the file.
    #[arg(long, default_value_t = 1.0, value_name = "K", conflicts_with = "dpi")]
    scale: f64,
    /// The print scale as a resolution: --dpi 300 is --scale 3.125 (the
    /// figures are laid out at 96 dpi), 96 to 768.
    #[arg(long, value_name = "DPI")]
    dpi: Option<f64>,
    /// Also run every memo-claim check over seeds 1..=N (every trial again
    /// under each seed) and report each row's min / median / max and how
    /// many seeds pass; 0 skips it.
    #[arg(long, value_name = "N", default_value_t = crate::paper::DEFAULT_SEEDS,
          value_parser = clap::value_parser!(u64).range(0..=crate::paper::MAX_SEEDS))]
    seeds: u64,
}

pub fn paper(args: PaperArgs) -> CliResult {
    let base = crate::plot::BASE_DPI;
    let (min, max) = crate::plot::SCALE_LIMITS;
    if let Some(dpi) = args.dpi {
        if !(dpi.is_finite() && (min * base..=max * base).contains(&dpi)) {
            return Err(format!(
                "--dpi {dpi}: give {} to {} (the figures are laid out at {base} dpi; --scale 1 to 8)",
                min * base,
                max * base
            )
            .into());
        }
    }
    let options = crate::paper::PaperOptions {
        out_dir: args.out,
        threads: args.threads,
        svg: args.svg,
        residuals: args.residuals,
        scale: args.dpi.map_or(args.scale, |dpi| dpi / base),
        seeds: args.seeds,
    };
    let report = if args.quiet {
        crate::paper::generate(&options)?
    } else {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.set_prefix("magic paper");
        let report = crate::paper::generate_with_progress(&options, &|p| {
            bar.set_length(p.total as u64);
            bar.set_position(p.done as u64);
            bar.set_message(p.stage);
        });
        bar.finish_and_clear();
        report?
    };
    let slowest = report
        .figure_times
        .iter()
        .max()
        .copied()
        .unwrap_or_default();
    let mean = report
        .figure_times
        .iter()
        .map(|d| d.as_secs_f64())
        .sum::<f64>()
        / report.figure_times.len().max(1) as f64;
    println!(
        "wrote {} figures, {} and {} in {:.2} s (one figure: {:.0} ms on average, {:.0} ms at most)",
        report.figures.len(),
        report.report_md.display(),
        report.report_html.display(),
        report.total.as_secs_f64(),
        mean * 1000.0,
        slowest.as_secs_f64() * 1000.0
    );
    Ok(())
}
