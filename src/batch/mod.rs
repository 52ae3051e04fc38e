//! One script over many trial folders, in parallel (`magic batch`).
//!
//! Rules kept here:
//! - each worker thread builds one `Session` and compiles the script once,
//!   then retargets the session at every trial it takes: frames and
//!   variables are forgotten between trials, the engine and macros are not;
//! - a trial writes only under `out/<trial name>/`, and the output folder may
//!   not lie inside a trial folder;
//! - a failing trial (bad file, script error, even a panic) is recorded with
//!   its error and the batch goes on;
//! - `Shard { index, count }` takes every `count`-th folder of the sorted
//!   list, so a cluster's job array needs no code of ours in between;
//!   `merge` joins the shards' summaries, `retry` reruns a summary's failed
//!   trials (docs/cluster.md).

pub mod merge;
pub mod retry;
pub mod summary;

pub use summary::{one_line, spreadsheet_safe, summary_name, write_summary};

use crate::script::{ScriptValue, Session, SessionOptions};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// `--shard I/N`: this job's share, folders I, I+N, I+2N … (0 ≤ I < N) of
/// the sorted folder list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("--shard expects I/N with 0 <= I < N, as 0/4; found '{text}'");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Why a batch could not start, or its summary could not be written. A
/// trial's own failure is not one of these: it is recorded in its
/// `TrialOutcome` and the batch goes on.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("--jobs {jobs} is more than the {MAX_JOBS} worker threads a batch may start (0 means one per core)")]
    TooManyJobs { jobs: usize },
    #[error("'{}' exists and is not a regular file, so the batch's summary could not be written there; move it away first", .0.display())]
    SummaryNotAFile(PathBuf),
    /// The script does not load or compile (a rendered diagnostic).
    #[error(transparent)]
    Script(#[from] crate::script::ScriptError),
    #[error("the output folder '{}' lies inside the trial folder '{}'; outputs never go into a data folder", out.display(), trial.display())]
    OutInsideTrial { out: PathBuf, trial: PathBuf },
    #[error("the trial folder '{}' lies inside the output folder '{}', where a trial's outputs could land on its recordings; give --out a folder of its own", trial.display(), out.display())]
    TrialInsideOut { trial: PathBuf, out: PathBuf },
    #[error("the trial folder '{}' is named like the batch summary '{summary}': its outputs and the summary would collide; rename the folder", trial.display())]
    NamedLikeSummary { trial: PathBuf, summary: String },
    #[error("trial folders '{}' and '{}' share the name '{name}', and their outputs would mix under '{}'", first.display(), second.display(), out.display())]
    SameName {
        first: PathBuf,
        second: PathBuf,
        name: String,
        out: PathBuf,
    },
    #[error("cannot create the output folder '{}': {source}", path.display())]
    CreateOut {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot open the lock '{}': {source}", path.display())]
    OpenLock {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("another batch is writing into '{}' (it holds '{}'); wait for it or give --out another folder", out.display(), lock.display())]
    Locked { out: PathBuf, lock: PathBuf },
    #[error("cannot start the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    #[error("summary: {0}")]
    Summary(#[from] csv::Error),
    #[error("cannot write '{}': {source}", path.display())]
    WriteSummary {
        path: PathBuf,
        source: crate::io::IoError,
    },
    #[error("{source}")]
    ReadSummary {
        path: PathBuf,
        source: crate::io::IoError,
    },
    #[error("'{}', line {line}: {message}", path.display())]
    BadSummary {
        path: PathBuf,
        line: u64,
        message: String,
    },
    #[error("trial '{trial}' appears twice: in {first} and in {second}; a trial belongs to one shard (were two splits run into one folder?)")]
    TrialTwice {
        trial: String,
        first: String,
        second: String,
    },
    #[error("there is no output folder '{}' to merge", .0.display())]
    NoOutFolder(PathBuf),
    #[error("cannot list '{}': {source}", path.display())]
    ListOut {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("no shard summaries (summary-shard-I-of-N.csv) in '{}': nothing to merge", .0.display())]
    NoShards(PathBuf),
    #[error("'{}' holds shard summaries of more than one split ({counts}); one folder holds one split: remove the stale ones and merge again", out.display())]
    MixedSplits { out: PathBuf, counts: String },
    #[error("'{}' lacks {how_many} of its {count} shard summaries: shard {missing} ({files}); run them (magic batch --shard {first}/{count} …) and merge again; nothing was written", out.display())]
    MissingShards {
        out: PathBuf,
        count: usize,
        missing: String,
        files: String,
        first: usize,
        how_many: usize,
    },
    #[error("'{}' names trial '{trial}', which is not among the trial folders given; give the batch's whole trial list", summary.display())]
    RetryUnknownTrial { summary: PathBuf, trial: String },
    #[error("the trial folder '{}' is not in '{}': a retry reruns the failed trials of that batch only; run a new batch for new folders", trial.display(), summary.display())]
    RetryNotInSummary { summary: PathBuf, trial: PathBuf },
}

/// What to run, on what, and where the outputs go.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    pub script: PathBuf,
    pub trials: Vec<PathBuf>,
    pub out_dir: PathBuf,
    /// Worker threads; 0 means one per core.
    pub jobs: usize,
    pub shard: Option<Shard>,
    /// Variables set before the script, in every trial (`--set`).
    pub vars: Vec<(String, ScriptValue)>,
    /// Macro folders, path policy and limits; its data and output folders
    /// are replaced per trial.
    pub session: SessionOptions,
}

/// How one trial went.
#[derive(Debug, Clone)]
pub struct TrialOutcome {
    /// The folder's name: its outputs are under `out/<trial>/`.
    pub trial: String,
    pub dir: PathBuf,
    /// `None` when the script ran to the end.
    pub error: Option<String>,
    pub seconds: f64,
    /// The scalar entries of the map the script returned, as text.
    pub results: Vec<(String, String)>,
}

impl TrialOutcome {
    pub fn ok(&self) -> bool {
        self.error.is_none()
    }
}

/// The trial folders this job takes: sorted, then its shard.
pub fn select_trials(trials: &[PathBuf], shard: Option<Shard>) -> Vec<PathBuf> {
    let mut sorted = trials.to_vec();
    sorted.sort();
    sorted.dedup();
    match shard {
        None => sorted,
        Some(s) => sorted.into_iter().skip(s.index).step_by(s.count).collect(),
    }
}

/// The name a trial's outputs go under: its folder's last component.
pub(crate) fn trial_name(dir: &Path) -> String {
    let canonical = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    canonical
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// Checks what can be checked once, before any worker starts: the variables
/// parse, the script compiles, trial names are distinct, and the output
/// folder is not inside a trial folder.
/// Returns the trial names and the macros the session loaded.
fn preflight(
    options: &BatchOptions,
    trials: &[PathBuf],
) -> Result<(Vec<String>, Vec<crate::script::MacroDef>), BatchError> {
    if options.jobs > MAX_JOBS {
        return Err(BatchError::TooManyJobs { jobs: options.jobs });
    }
    let summary = summary_name(options.shard);
    let summary_path = options.out_dir.join(&summary);
    if let Ok(meta) = std::fs::symlink_metadata(&summary_path) {
        if !meta.is_file() {
            return Err(BatchError::SummaryNotAFile(summary_path));
        }
    }
    let mut session = Session::new(options.session.clone())?;
    // `.mac` scripts are MAGIC's line syntax (crate::classic).
    crate::classic::compile_file(&mut session, &options.script, None)?;

    let out = crate::script::paths::resolve_lenient(&options.out_dir);
    let mut names: Vec<String> = Vec::with_capacity(trials.len());
    let mut seen = std::collections::HashMap::new();
    for dir in trials {
        if let Ok(real) = std::fs::canonicalize(dir) {
            if out.starts_with(&real) {
                return Err(BatchError::OutInsideTrial {
                    out: options.out_dir.clone(),
                    trial: dir.clone(),
                });
            }
            if real.starts_with(&out) {
                return Err(BatchError::TrialInsideOut {
                    trial: dir.clone(),
                    out: options.out_dir.clone(),
                });
            }
        }
        let name = trial_name(dir);
        if name == summary {
            return Err(BatchError::NamedLikeSummary {
                trial: dir.clone(),
                summary,
            });
        }
        if let Some(other) = seen.insert(name.clone(), dir.clone()) {
            return Err(BatchError::SameName {
                first: other,
                second: dir.clone(),
                out: options.out_dir.join(&name),
                name,
            });
        }
        names.push(name);
    }
    std::fs::create_dir_all(&options.out_dir).map_err(|source| BatchError::CreateOut {
        path: options.out_dir.clone(),
        source,
    })?;
    Ok((names, session.macros().to_vec()))
}

/// The checks `run` makes before any worker starts, for a caller that
/// must know them passed before it takes the output folder's lock;
/// returns the macros the batch will see.
pub fn check(options: &BatchOptions) -> Result<Vec<crate::script::MacroDef>, BatchError> {
    preflight(options, &select_trials(&options.trials, options.shard)).map(|(_, m)| m)
}

/// Most worker threads a batch starts: each has a 16 MiB stack, and more
/// threads than this gain nothing on any machine that runs magic.
pub const MAX_JOBS: usize = 64;

/// Holds the output folder for one batch: advisory locks (released when
/// dropped or when the process ends, even killed), so two batches never
/// write the same files at once.
pub struct OutLock {
    _files: Vec<std::fs::File>,
}

/// Takes the whole output folder (`OUT/.magic-batch.lock`, exclusive), or
/// says another batch or sweep holds it.
pub fn lock_out_dir(out_dir: &Path) -> Result<OutLock, BatchError> {
    lock_out_dir_for(out_dir, None)
}

/// The output folder's locks for one batch or one shard. A batch without
/// shards holds `.magic-batch.lock` alone. Shard I/N shares it with the
/// other shards of N, holds `.magic-batch-shard-I-of-N.lock` alone (the
/// same shard twice is refused), and shares `.magic-batch-of-N.lock`,
/// which refuses a shard of another N (their trials would overlap).
pub fn lock_out_dir_for(out_dir: &Path, shard: Option<Shard>) -> Result<OutLock, BatchError> {
    std::fs::create_dir_all(out_dir).map_err(|source| BatchError::CreateOut {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let Some(s) = shard else {
        return Ok(OutLock {
            _files: vec![take_lock(out_dir, ".magic-batch.lock", true)?],
        });
    };
    // Shards starting at once probe each other's split locks below; a probe
    // holds its lock exclusively for a moment, so two probes must not meet
    // (each would take the other's probe for a running shard). This lock,
    // waited for, puts the shards' lock-taking one after another.
    let _probing = take_lock_waiting(out_dir, ".magic-batch-probe.lock")?;
    let mut files = vec![take_lock(out_dir, ".magic-batch.lock", false)?];
    let own_count = format!(".magic-batch-of-{}.lock", s.count);
    files.push(take_lock(out_dir, &own_count, false)?);
    // A shard of another split: its lock is held (shared) while it runs.
    for entry in std::fs::read_dir(out_dir).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(".magic-batch-of-") && name.ends_with(".lock") && name != own_count {
            drop(take_lock(out_dir, &name, true)?);
        }
    }
    files.push(take_lock(
        out_dir,
        &format!(".magic-batch-shard-{}-of-{}.lock", s.index, s.count),
        true,
    )?);
    Ok(OutLock { _files: files })
}

/// Opens `OUT/NAME` and locks it without waiting (exclusive or shared).
fn take_lock(out_dir: &Path, name: &str, exclusive: bool) -> Result<std::fs::File, BatchError> {
    lock_file(out_dir, name, exclusive, false)
}

/// Opens `OUT/NAME` and waits for an exclusive lock: only for the probe
/// lock, which is held for the few system calls of taking the others.
fn take_lock_waiting(out_dir: &Path, name: &str) -> Result<std::fs::File, BatchError> {
    lock_file(out_dir, name, true, true)
}

fn lock_file(
    out_dir: &Path,
    name: &str,
    exclusive: bool,
    wait: bool,
) -> Result<std::fs::File, BatchError> {
    let path = out_dir.join(name);
    // The batch's own lock file in the output folder the user named, never
    // a script's input or output; it holds no data.
    // sandbox-ok: the batch's lock file, not a script's data (see above)
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|source| BatchError::OpenLock {
            path: path.clone(),
            source,
        })?;
    #[cfg(unix)]
    {
        use std::os::unix::io::AsRawFd;
        let mode = if exclusive {
            libc::LOCK_EX
        } else {
            libc::LOCK_SH
        };
        let mode = if wait { mode } else { mode | libc::LOCK_NB };
        // SAFETY: flock on a descriptor this function owns; no memory is shared.
        if unsafe { libc::flock(file.as_raw_fd(), mode) } != 0 {
            return Err(BatchError::Locked {
                out: out_dir.to_path_buf(),
                lock: path,
            });
        }
    }
    #[cfg(not(unix))]
    let _ = (exclusive, wait);
    Ok(file)
}

/// Removes temporary files a killed run left (`.NAME.XXXXXX.tmp`, the
/// atomic writer's) from the output folder and each trial's folder in it.
/// Only for a run that holds the whole folder (a batch without shards, a
/// sweep): shards clean their own with [`remove_stale_temporaries_of`].
pub fn remove_stale_temporaries(out_dir: &Path) {
    let is_tmp = |name: &str| name.starts_with('.') && name.ends_with(".tmp");
    let Ok(entries) = std::fs::read_dir(out_dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_file() && is_tmp(&name) {
            let _ = std::fs::remove_file(entry.path());
        } else if kind.is_dir() {
            for inner in std::fs::read_dir(entry.path())
                .into_iter()
                .flatten()
                .flatten()
            {
                let inner_name = inner.file_name().to_string_lossy().into_owned();
                if inner.file_type().is_ok_and(|k| k.is_file()) && is_tmp(&inner_name) {
                    let _ = std::fs::remove_file(inner.path());
                }
            }
        }
    }
}

/// What a shard of a batch may clean while other shards run: its own
/// summary's temporaries in the output folder and those in the output
/// folders of its own trials.
pub fn remove_stale_temporaries_of(options: &BatchOptions) {
    let is_tmp = |name: &str| name.starts_with('.') && name.ends_with(".tmp");
    let summary = format!(".{}.", summary_name(options.shard));
    let clean = |dir: &Path, only: Option<&str>| {
        for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if is_tmp(&name)
                && only.is_none_or(|p| name.starts_with(p))
                && entry.file_type().is_ok_and(|k| k.is_file())
            {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    };
    clean(&options.out_dir, Some(&summary));
    for trial in select_trials(&options.trials, options.shard) {
        clean(&options.out_dir.join(trial_name(&trial)), None);
    }
}

/// Runs the script on every selected trial. `on_done` is called from the
/// workers as each trial ends (for a progress bar). Returns the outcomes in
/// the sorted trial order, or an error if nothing could start.
pub fn run(
    options: &BatchOptions,
    on_done: &(dyn Fn(&TrialOutcome) + Sync),
) -> Result<Vec<TrialOutcome>, BatchError> {
    let trials = select_trials(&options.trials, options.shard);
    let (names, _) = preflight(options, &trials)?;
    // Workers get the main thread's 8 MiB of stack and more: the call-depth
    // cap (--max-call-depth, at most 256) was sized on the main thread, and
    // rayon's default stack is smaller.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .stack_size(16 << 20)
        .build()?;
    let workers = pool.current_num_threads().min(trials.len()).max(1);

    let next = AtomicUsize::new(0);
    let outcomes: Mutex<Vec<Option<TrialOutcome>>> = Mutex::new(vec![None; trials.len()]);
    pool.broadcast(|ctx| {
        if ctx.index() >= workers {
            return;
        }
        let mut worker = Worker::new(options);
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= trials.len() {
                break;
            }
            let outcome = worker.run_trial(options, &names[i], &trials[i]);
            on_done(&outcome);
            outcomes.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(outcome);
        }
    });
    let outcomes = outcomes.into_inner().unwrap_or_else(|p| p.into_inner());
    Ok(outcomes.into_iter().flatten().collect())
}

/// One worker's engine, compiled script and `--set` variables.
struct Worker {
    state: Result<(Session, rhai::AST), String>,
}

impl Worker {
    fn new(options: &BatchOptions) -> Worker {
        let state = Session::new(options.session.clone())
            .map_err(|e| e.to_string())
            .and_then(|mut session| {
                let ast = crate::classic::compile_file(&mut session, &options.script, None)
                    .map_err(|e| e.to_string())?;
                Ok((session, ast))
            });
        Worker { state }
    }

    fn run_trial(&mut self, options: &BatchOptions, name: &str, dir: &Path) -> TrialOutcome {
        let started = Instant::now();
        let mut panicked = false;
        let result = match &mut self.state {
            Err(e) => Err(e.clone()),
            Ok((session, ast)) => {
                // A panic is a bug in magic, but one trial's bug must not
                // end the batch: record it and rebuild this worker's engine.
                let vars = &options.vars;
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_in(session, ast, vars, &options.out_dir.join(name), name, dir)
                }))
                .unwrap_or_else(|_| {
                    panicked = true;
                    Err("internal error (a bug in magic): the run panicked".to_string())
                })
            }
        };
        if panicked {
            *self = Worker::new(options);
        }
        let seconds = started.elapsed().as_secs_f64();
        match result {
            Ok(results) => TrialOutcome {
                trial: name.to_string(),
                dir: dir.to_path_buf(),
                error: None,
                seconds,
                results,
            },
            Err(error) => TrialOutcome {
                trial: name.to_string(),
                dir: dir.to_path_buf(),
                error: Some(error),
                seconds,
                results: Vec::new(),
            },
        }
    }
}

fn run_in(
    session: &mut Session,
    ast: &rhai::AST,
    vars: &[(String, ScriptValue)],
    out_dir: &Path,
    name: &str,
    dir: &Path,
) -> Result<Vec<(String, String)>, String> {
    if !dir.is_dir() {
        let what = if dir.exists() {
            "is not a folder"
        } else {
            "does not exist"
        };
        // Recorded as a script's failure is: a headed diagnostic.
        return Err(crate::script::ScriptError::plain(format!(
            "the trial folder '{}' {what}",
            dir.display()
        ))
        .to_string());
    }
    session.retarget(dir.to_path_buf(), out_dir.to_path_buf());
    for (var, value) in vars {
        session.set_var(var, value.to_dynamic());
    }
    // `trial` (the folder's name and trial.toml) was set by `retarget`;
    // prints say which trial they come from (workers run side by side).
    session.set_print_prefix(&format!("[{name}] "));
    let value = session.run_ast(ast).map_err(|e| e.to_string())?;
    Ok(scalar_results(&value))
}

/// The entries of a returned map that fit in one CSV cell: numbers,
/// booleans and strings. Anything else (arrays, maps, unit) is left out.
fn scalar_results(value: &rhai::Dynamic) -> Vec<(String, String)> {
    let Some(map) = value.read_lock::<rhai::Map>() else {
        return Vec::new();
    };
    map.iter()
        .filter_map(|(k, v)| {
            let text = if let Ok(x) = v.as_float() {
                x.to_string()
            } else if let Ok(i) = v.as_int() {
                i.to_string()
            } else if let Ok(b) = v.as_bool() {
                b.to_string()
            } else if v.is_string() {
                v.to_string()
            } else {
                return None;
            };
            Some((k.to_string(), text))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parses_and_refuses_out_of_range() {
        assert_eq!("1/4".parse::<Shard>(), Ok(Shard { index: 1, count: 4 }));
        assert!("4/4".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
        assert!("x/2".parse::<Shard>().is_err());
        assert!("3".parse::<Shard>().is_err());
    }

    #[test]
    fn shards_partition_the_sorted_list() {
        let trials: Vec<PathBuf> = (0..10)
            .rev()
            .map(|i| PathBuf::from(format!("t{i}")))
            .collect();
        let mut all = Vec::new();
        for index in 0..3 {
            let part = select_trials(&trials, Some(Shard { index, count: 3 }));
            assert_eq!(part.len(), if index == 0 { 4 } else { 3 });
            all.extend(part);
        }
        all.sort();
        assert_eq!(all, select_trials(&trials, None));
        assert_eq!(
            select_trials(&trials, Some(Shard { index: 1, count: 3 })),
            vec![
                PathBuf::from("t1"),
                PathBuf::from("t4"),
                PathBuf::from("t7")
            ]
        );
    }
}
