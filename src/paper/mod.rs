//! `magic paper`: the memo's figures from simulated trials. Each trial of
//! MAGIC-NOTES §5 is simulated on the rig's digital twin with a fixed seed,
//! fitted by armfit, and analysed by the real example script
//! (`examples/*.rhai`, embedded); the figures are drawn from the frames the
//! scripts leave, and `report.md` / `report.html` gather them with the
//! scripts' summary numbers and the Schaevitz gain/delay table.

pub mod checks;
pub mod figures;
pub mod incidental_fit;
mod report;

use crate::rig::{SensorKind, TableKind, TrialRecord, TrialSpec, TruthRow};
use crate::script::{Session, SessionOptions};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use report::{base64_encode, check_summary};

/// What to generate and where.
#[derive(Debug, Clone)]
pub struct PaperOptions {
    /// Output folder: figures, reports, and the simulated trials under `trials/`.
    pub out_dir: PathBuf,
    /// Worker threads (0 = the machine's parallelism).
    pub threads: usize,
    /// Also write each report figure as SVG (figNN.svg), for print.
    pub svg: bool,
    /// Draw a residual panel (measured − calculated) under each comparison.
    pub residuals: bool,
    /// Print scale of the PNGs (1 to 8): K times the pixels in each
    /// direction, the same picture (text, lines, marks and margins scaled),
    /// 96·K dpi recorded in the file.
    pub scale: f64,
    /// Run every memo-claim check over seeds 1..=seeds as well (0: none).
    pub seeds: u64,
}

/// `magic paper`'s default `--seeds`: ten seeds put every claim's verdict
/// count within one seed of its long-run share on the rows that are not
/// unanimous, at about ten times one trial set's cost.
pub const DEFAULT_SEEDS: u64 = 10;
/// The most `--seeds` takes: seeds run as many at a time as the pool has
/// threads (their trials held until read), about a second of work each in
/// release.
pub const MAX_SEEDS: u64 = 1000;

impl Default for PaperOptions {
    fn default() -> Self {
        PaperOptions {
            out_dir: PathBuf::from("out/paper"),
            threads: 0,
            svg: false,
            residuals: false,
            scale: 1.0,
            seeds: DEFAULT_SEEDS,
        }
    }
}

/// One trial of MAGIC-NOTES §5.
#[derive(Debug, Clone, Copy)]
pub struct TrialDef {
    /// Folder name under `trials/`, and the key figures use.
    pub key: &'static str,
    pub sensor: SensorKind,
    pub table: TableKind,
    pub arm_hz: f64,
    pub table_hz: f64,
    pub amplitude_deg: f64,
    pub seed: u64,
    /// The example script run on it.
    pub script: &'static str,
    /// The last stated digit of `arm_hz` and of `table_hz`, Hz (0.01 for
    /// "0.16 Hz", 0.001/2π for "0.740 rad/s"): the motors ran somewhere
    /// within half of it ([`TrialDef::realised`]).
    pub stated_step_hz: (f64, f64),
}

impl TrialDef {
    /// The trial as the rig ran it under `seed`: each motor's speed placed
    /// within half the last stated digit by `rig::draws::stated_speed_errors`
    /// (the memo set its DC motors by voltage and wrote the speed to two or
    /// three figures, so its "0.16 and 0.12 Hz" were never exactly 4:3).
    pub fn realised(&self, seed: u64) -> TrialDef {
        let (ua, ut) = crate::rig::draws::stated_speed_errors(seed);
        TrialDef {
            arm_hz: self.arm_hz + 0.5 * ua * self.stated_step_hz.0,
            table_hz: self.table_hz + 0.5 * ut * self.stated_step_hz.1,
            seed,
            ..*self
        }
    }
}

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

fn def(
    key: &'static str,
    sensor: SensorKind,
    table: TableKind,
    (arm_hz, table_hz): (f64, f64),
    amplitude_deg: f64,
    seed: u64,
    stated_step_hz: (f64, f64),
) -> TrialDef {
    TrialDef {
        key,
        sensor,
        table,
        arm_hz,
        table_hz,
        amplitude_deg,
        seed,
        script: sensor.name(),
        stated_step_hz,
    }
}

/// The last digit of a speed stated in Hz to two figures, and in rad/s to
/// three (gyro_h) or to two decimals (watson_h), as Hz.
const HZ2: f64 = 0.01;
const RAD3: f64 = 0.001 / TWO_PI;
const RAD2: f64 = 0.01 / TWO_PI;

/// The trials behind the figures, with fixed seeds, as run: each motor's
/// speed placed within its stated figure by the trial's seed
/// ([`TrialDef::realised`]).
pub fn trials() -> Vec<TrialDef> {
    stated_trials()
        .into_iter()
        .map(|d| d.realised(d.seed))
        .collect()
}

/// The same trials, every one under `seed` (what `--seeds N` runs for
/// seeds 1..=N).
pub fn trials_for_seed(seed: u64) -> Vec<TrialDef> {
    stated_trials()
        .into_iter()
        .map(|d| d.realised(seed))
        .collect()
}

/// The trials as the memo states them: the speeds it prints, the figures'
/// fixed seeds.
pub fn stated_trials() -> Vec<TrialDef> {
    use SensorKind::*;
    use TableKind::*;
    vec![
        def(
            "gyro_h",
            Gyro,
            Horiz,
            (0.740 / TWO_PI, 0.837 / TWO_PI),
            19.7,
            7,
            (RAD3, RAD3),
        ),
        def("gyro_v", Gyro, Vert, (0.12, 0.16), 20.0, 13, (HZ2, HZ2)),
        def(
            "watson_h",
            Watson,
            Horiz,
            (0.758 / TWO_PI, 1.06 / TWO_PI),
            20.0,
            19,
            (RAD3, RAD2),
        ),
        def("watson_v", Watson, Vert, (0.12, 0.12), 20.0, 21, (HZ2, HZ2)),
        def(
            "humino_012",
            Humino,
            Vert,
            (0.16, 0.12),
            20.0,
            22,
            (HZ2, HZ2),
        ),
        def(
            "humino_030",
            Humino,
            Vert,
            (0.16, 0.30),
            20.0,
            23,
            (HZ2, HZ2),
        ),
        def(
            "schinc_011",
            Schinc,
            Vert,
            (0.16, 0.11),
            20.0,
            24,
            (HZ2, HZ2),
        ),
        def(
            "schinc_021",
            Schinc,
            Vert,
            (0.16, 0.21),
            20.0,
            25,
            (HZ2, HZ2),
        ),
        def(
            "schinc_031",
            Schinc,
            Vert,
            (0.16, 0.31),
            20.0,
            26,
            (HZ2, HZ2),
        ),
        def(
            "schacc_h_031",
            Schacc,
            Horiz,
            (0.12, 0.31),
            20.0,
            27,
            (HZ2, HZ2),
        ),
        def(
            "schacc_h_020",
            Schacc,
            Horiz,
            (0.16, 0.20),
            20.0,
            28,
            (HZ2, HZ2),
        ),
        def(
            "schacc_v_032",
            Schacc,
            Vert,
            (0.096, 0.32),
            20.0,
            29,
            (0.001, HZ2),
        ),
        def(
            "schacc_v_020",
            Schacc,
            Vert,
            (0.16, 0.20),
            20.0,
            30,
            (HZ2, HZ2),
        ),
    ]
}

fn example_source(sensor: SensorKind) -> &'static str {
    match sensor {
        SensorKind::Gyro => include_str!("../../examples/gyro.rhai"),
        SensorKind::Watson => include_str!("../../examples/watson.rhai"),
        SensorKind::Humino => include_str!("../../examples/humino.rhai"),
        SensorKind::Schinc => include_str!("../../examples/schinc.rhai"),
        SensorKind::Schacc => include_str!("../../examples/schacc.rhai"),
    }
}

/// The frames a trial left after its script, over the script's final point
/// range: x in seconds and the values of each frame kept.
#[derive(Debug, Clone)]
pub struct TrialResult {
    pub def: TrialDef,
    pub dir: PathBuf,
    /// The example script's returned map, as (name, value) pairs.
    pub summary: Vec<(String, f64)>,
    pub x: Vec<f64>,
    pub frames: BTreeMap<i64, Vec<f64>>,
    pub omega0_rad_s: f64,
    pub filter_delay_s: f64,
    /// What the twin was simulated with (trial.toml).
    pub record: TrialRecord,
    /// The exact motion at each sample instant (truth.csv; sample k at k/3 s).
    pub truth: Vec<TruthRow>,
}

impl TrialResult {
    pub fn frame(&self, n: i64) -> &[f64] {
        self.frames.get(&n).map_or(&[], |v| v.as_slice())
    }

    /// A kept frame, or an error naming the trial.
    pub fn require(&self, n: i64) -> Result<&[f64], String> {
        match self.frames.get(&n) {
            Some(v) if v.len() == self.x.len() => Ok(v),
            _ => Err(format!(
                "trial {} has no frame {n} over its point range",
                self.def.key
            )),
        }
    }

    /// The truth.csv row of each kept point: point p (1-based), labelled
    /// (p − 1)/3 s by the macros' `setto` (the trial clock), is sample
    /// k = p − 1, taken at k/3 s, truth.csv's t.
    pub fn truth_rows(&self) -> Result<Vec<&TruthRow>, String> {
        self.x
            .iter()
            .map(|x| {
                let k = (x * crate::memo::SAMPLE_HZ).round();
                (k >= 0.0)
                    .then_some(k as usize)
                    .and_then(|k| self.truth.get(k))
                    .ok_or_else(|| format!("trial {}: no truth row for {x} s", self.def.key))
            })
            .collect()
    }
}

/// Frames kept from every trial (cheap: 2048 points each).
const KEPT_FRAMES: &[i64] = &[
    1, 2, 6, 7, 9, 17, 22, 25, 26, 27, 28, 29, 30, 32, 34, 35, 36, 38, 40, 46, 47, 51, 52, 53, 54,
    56,
];

/// Why the paper could not be made. Each names the trial, the figure or
/// the step that failed.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error("paper: --scale: {0}")]
    Scale(#[source] crate::plot::PlotError),
    #[error("paper: cannot create '{}': {source}", path.display())]
    CreateOut {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("paper: cannot start the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    #[error("paper: --threads {threads} is more than the {} worker threads magic starts (0 means one per core)", crate::batch::MAX_JOBS)]
    TooManyThreads { threads: usize },
    /// --out is a folder paper did not make, or the swap failed.
    #[error("paper: {0}")]
    Output(#[from] crate::io::staging::OutputFolderError),
    /// One of the memo's trials: simulating, writing, fitting or analysing it.
    #[error("paper: trial {key}, {step}: {message}")]
    Trial {
        key: &'static str,
        step: String,
        message: String,
    },
    #[error("paper: {0}")]
    Figures(String),
    #[error("paper: Figure {number}: {message}")]
    Figure { number: u32, message: String },
    /// Table 1's fit, the §6 checks, or writing report.md and report.html.
    #[error("paper: {0}")]
    Report(String),
}

/// The staging folders of `generate`, beside --out.
pub const STAGING_PREFIX: &str = ".magic-paper.";

/// Simulates, fits and analyses one trial.
pub fn run_trial(def: &TrialDef, trials_dir: &Path) -> Result<TrialResult, PaperError> {
    let failed = |step: &str, e: &dyn std::fmt::Display| PaperError::Trial {
        key: def.key,
        step: step.to_string(),
        message: e.to_string(),
    };
    let dir = trials_dir.join(def.key);
    let mut spec = TrialSpec::new(def.sensor, def.table, def.arm_hz, def.table_hz);
    spec.amplitude_deg = def.amplitude_deg;
    spec.seed = def.seed;
    let trial = crate::rig::simulate_in_memory(&spec).map_err(|e| failed("simulating", &e))?;
    trial
        .write(&dir, true)
        .map_err(|e| failed("writing its folder", &e))?;
    let fit = crate::armfit::armfit_folder(&dir).map_err(|e| failed("armfit", &e))?;
    let mut session = Session::new(SessionOptions {
        data_dir: dir.clone(),
        out_dir: dir.join("out"),
        ..Default::default()
    })
    .map_err(|e| failed("starting a session", &e.message))?;
    let plate = if def.table == TableKind::Horiz { 1 } else { 0 };
    session.set_var("plate", rhai::Dynamic::from_int(plate));
    let label = format!("examples/{}.rhai", def.script);
    let value = session
        .run_source(&label, example_source(def.sensor))
        .map_err(|e| {
            // One line: the diagnostic's message and place, not its excerpt.
            let place = e.location.as_ref().map(|l| format!(" (at {l})"));
            failed(
                &format!("running {label}"),
                &format!("{}{}", e.message, place.unwrap_or_default()),
            )
        })?;
    let mut summary = Vec::new();
    if let Some(map) = value.try_cast::<rhai::Map>() {
        for (k, v) in map {
            let x = v
                .as_float()
                .ok()
                .or_else(|| v.as_int().ok().map(|i| i as f64));
            if let Some(x) = x {
                summary.push((k.to_string(), x));
            }
        }
    }
    let ws = session.workspace();
    let range = ws.range();
    let mut x = Vec::new();
    let mut frames = BTreeMap::new();
    for &n in KEPT_FRAMES {
        if let Ok((fx, fy)) = crate::script::plotting::frame_xy(&ws, "paper", n) {
            if x.is_empty() {
                x = fx;
            }
            frames.insert(n, fy);
        }
    }
    if x.is_empty() {
        return Err(failed(
            "reading its frames",
            &format!("the script left no frames over {range}"),
        ));
    }
    Ok(TrialResult {
        def: *def,
        dir,
        summary,
        x,
        frames,
        omega0_rad_s: fit.omega0_rad_s,
        filter_delay_s: fit.filter_delay_s,
        record: trial.record,
        truth: trial.truth,
    })
}

/// What `generate` wrote.
#[derive(Debug, Clone)]
pub struct PaperReport {
    /// (figure number, path), in order.
    pub figures: Vec<(u32, PathBuf)>,
    pub report_md: PathBuf,
    pub report_html: PathBuf,
    /// Time to render and save each figure.
    pub figure_times: Vec<Duration>,
    /// Table 1 recovered from the simulated trials.
    pub incidental: Vec<incidental_fit::IncidentalRow>,
    /// MAGIC-NOTES §6, checked.
    pub checks: Vec<checks::CheckRow>,
    /// Every row of `checks` over seeds 1..=`PaperOptions::seeds`.
    pub spread: Vec<checks::SeedSpread>,
    pub total: Duration,
}

/// How far [`generate_with_progress`] has got: `done` of `total` steps
/// (trials, then figures, then the reports), and what it is doing now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    pub stage: &'static str,
    pub done: usize,
    pub total: usize,
}

/// Runs `job` over `items` on the pool, keeping the order of the results;
/// `tick` after each.
fn parallel<T: Sync, R: Send>(
    pool: &rayon::ThreadPool,
    items: &[T],
    job: impl Fn(&T) -> R + Sync,
    tick: impl Fn() + Sync,
) -> Vec<R> {
    use rayon::prelude::*;
    pool.install(|| {
        items
            .par_iter()
            .map(|item| {
                let r = job(item);
                tick();
                r
            })
            .collect()
    })
}

/// [`generate_with_progress`] without a progress display.
pub fn generate(options: &PaperOptions) -> Result<PaperReport, PaperError> {
    generate_with_progress(options, &|_| {})
}

/// Simulates every trial, draws Figures 5, 7-17 and 19-30, writes the
/// reports; `on_progress` hears of every step (from the worker threads).
pub fn generate_with_progress(
    options: &PaperOptions,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<PaperReport, PaperError> {
    let started = Instant::now();
    // Refused before anything is simulated or written.
    crate::plot::check_scale(options.scale, (1, 1)).map_err(PaperError::Scale)?;
    if options.threads > crate::batch::MAX_JOBS {
        return Err(PaperError::TooManyThreads {
            threads: options.threads,
        });
    }
    // The whole output is made in a staging folder beside --out and
    // swapped in at the end: a folder paper did not make is refused before
    // any work, and one it made keeps every file it did not write.
    let final_out = crate::io::staging::follow_link(&options.out_dir);
    let parent = crate::io::staging::parent_of(&final_out)?;
    crate::io::staging::remove_stale(&parent, STAGING_PREFIX);
    let state = crate::io::staging::inspect(&final_out, "paper", true)?;
    let staging = crate::io::staging::Staging::new(&parent, STAGING_PREFIX)?;
    let out = &staging.path().to_path_buf();
    let trials_dir = out.join("trials");
    let threads = if options.threads == 0 {
        std::thread::available_parallelism()
            .map_or(2, |n| n.get())
            .min(crate::batch::MAX_JOBS)
    } else {
        options.threads
    };
    let defs = trials();
    let n_figures = figures::FIGURES.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let seed_jobs = options.seeds as usize * defs.len();
    let total = defs.len() + n_figures + seed_jobs + 1;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let step = |stage: &'static str| {
        let done = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        on_progress(Progress { stage, done, total });
    };
    on_progress(Progress {
        stage: "simulating trials",
        done: 0,
        total,
    });

    let results = parallel(
        &pool,
        &defs,
        |d| run_trial(d, &trials_dir),
        || step("simulating trials"),
    );
    let mut trials = BTreeMap::new();
    for r in results {
        let r = r?;
        trials.insert(r.def.key, r);
    }

    let mut specs = figures::build_all(&trials).map_err(PaperError::Figures)?;
    if options.residuals {
        for spec in &mut specs {
            if let Some(with) = spec.with_residual_panel() {
                *spec = with;
            }
        }
    }
    let rendered = parallel(
        &pool,
        &specs,
        |spec| {
            let t = Instant::now();
            // figNN.png goes into the reports, which carry title and caption
            // as text; figNN_captioned.png stands alone with both drawn in.
            let path = out.join(format!("fig{:02}.png", spec.number));
            let captioned = out.join(format!("fig{:02}_captioned.png", spec.number));
            let write = |p: &Path, bytes: &[u8]| {
                crate::io::atomic::write(p, bytes).map_err(|e| e.to_string())
            };
            let r = spec
                .for_report()
                .render_png_scaled(options.scale)
                .map_err(|e| e.to_string())
                .and_then(|bytes| write(&path, &bytes).map(|_| bytes))
                .and_then(|bytes| {
                    let full = spec
                        .figure
                        .render_png_scaled(options.scale)
                        .map_err(|e| e.to_string())?;
                    write(&captioned, &full)?;
                    if options.svg {
                        let svg = spec.for_report().render_svg().map_err(|e| e.to_string())?;
                        write(
                            &out.join(format!("fig{:02}.svg", spec.number)),
                            svg.as_bytes(),
                        )?;
                    }
                    Ok(bytes)
                });
            (spec.number, path, r, t.elapsed())
        },
        || step("drawing figures"),
    );
    let mut figures_out = Vec::new();
    let mut figure_times = Vec::new();
    let mut images = Vec::new();
    for (number, path, r, t) in rendered {
        let bytes = r.map_err(|message| PaperError::Figure { number, message })?;
        figures_out.push((number, path));
        figure_times.push(t);
        images.push(bytes);
    }

    let incidental = incidental_fit::recover_table1(&trials).map_err(PaperError::Report)?;
    let checks = checks::memo_checks(&trials, &incidental).map_err(PaperError::Report)?;

    // The same checks over seeds 1..=N, each trial set in its own folder
    // under the staging folder, removed once read (the report keeps the
    // numbers; the figures' trials stay under trials/).
    // As many seeds at a time as the pool has threads, their trials on the
    // pool together: one seed's thirteen trials leave a core idle behind
    // its longest trial (the critical path), and only that many seeds'
    // frames are held at once.
    let seeds_dir = out.join("seeds");
    let mut per_seed = Vec::new();
    let seeds: Vec<u64> = (1..=options.seeds).collect();
    for chunk in seeds.chunks(threads.max(1)) {
        let jobs: Vec<(u64, TrialDef)> = chunk
            .iter()
            .flat_map(|&s| trials_for_seed(s).into_iter().map(move |d| (s, d)))
            .collect();
        let results = parallel(
            &pool,
            &jobs,
            |(s, d)| run_trial(d, &seeds_dir.join(format!("seed{s}"))),
            || step("checking claims over seeds"),
        );
        let mut sets: BTreeMap<u64, BTreeMap<_, _>> = BTreeMap::new();
        for ((s, _), r) in jobs.iter().zip(results) {
            let r = r?;
            sets.entry(*s).or_default().insert(r.def.key, r);
        }
        for (s, set) in sets {
            let inc = incidental_fit::recover_table1(&set)
                .map_err(|e| PaperError::Report(format!("seed {s}: {e}")))?;
            per_seed.push(
                checks::memo_checks(&set, &inc)
                    .map_err(|e| PaperError::Report(format!("seed {s}: {e}")))?,
            );
            let dir = seeds_dir.join(format!("seed{s}"));
            std::fs::remove_dir_all(&dir)
                .map_err(|e| PaperError::Report(format!("removing '{}': {e}", dir.display())))?;
        }
    }
    if seeds_dir.exists() {
        std::fs::remove_dir_all(&seeds_dir)
            .map_err(|e| PaperError::Report(format!("removing '{}': {e}", seeds_dir.display())))?;
    }
    let spread = checks::spread_over_seeds(&checks, &per_seed);
    let (md, html) = report::write(out, &specs, &images, &trials, &incidental, &checks, &spread)
        .map_err(PaperError::Report)?;
    staging.commit(&final_out, &state, "paper")?;
    // The paths as the caller named them, now that the folder is in place.
    let moved = |p: PathBuf| match p.strip_prefix(out) {
        Ok(rel) => options.out_dir.join(rel),
        Err(_) => p,
    };
    let figures_out = figures_out
        .into_iter()
        .map(|(n, p)| (n, moved(p)))
        .collect();
    step("writing reports");
    Ok(PaperReport {
        figures: figures_out,
        report_md: moved(md),
        report_html: moved(html),
        figure_times,
        incidental,
        checks,
        spread,
        total: started.elapsed(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bad print scale is refused with its value named, before anything
    /// is simulated or any folder made.
    #[test]
    fn a_bad_scale_is_refused_before_any_work() {
        let dir = tempfile::tempdir().unwrap();
        for bad in [0.0, 0.99, 8.01, f64::NAN, f64::INFINITY, -1.0] {
            let out = dir.path().join("paper");
            let err = generate(&PaperOptions {
                out_dir: out.clone(),
                scale: bad,
                ..PaperOptions::default()
            })
            .unwrap_err();
            assert!(matches!(err, PaperError::Scale(_)), "{err}");
            let err = err.to_string();
            assert!(
                err.contains("--scale") && err.contains("from 1 to 8"),
                "{err}"
            );
            assert!(!out.exists(), "scale {bad} made the output folder");
        }
    }
}
