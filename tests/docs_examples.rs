//! Every documented example runs (issue 22 item 7): each fenced `rhai` and
//! `sh` block of README.md and docs/*.md, and each file of examples/, on
//! the trial it names, with the binary under test.
//!
//! - A `rhai` block and an example file name their trial on a line
//!   `// trial: magic simulate ARGS`; each distinct trial is simulated once
//!   (and `magic armfit` run on it unless `--static`), then the script is
//!   run with `magic run FILE --data TRIAL` (`magic batch` for a batch
//!   step, as its header says).
//! - The `sh` blocks of one file run in order in one scratch folder (with
//!   `examples/`, `sensors/` and `macros/` beside them, as in the
//!   repository), by `sh -e`, `magic` on the PATH.
//! - A block that cannot run alone is fenced `sh,ignore (reason)` or
//!   `rhai,ignore (reason)`: visible in the docs, and counted here.
//! - Nothing may warn: a documented command that warns is wrong.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

struct Block {
    file: String,
    line: usize,
    lang: String,
    ignore: Option<String>,
    text: String,
}

/// The fenced blocks of a Markdown text.
fn blocks(file: &str, text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in text.lines().enumerate() {
        if let Some(b) = open.as_mut() {
            if line.trim_end() == "```" {
                out.push(open.take().unwrap());
            } else {
                b.text.push_str(line);
                b.text.push('\n');
            }
        } else if let Some(info) = line.strip_prefix("```") {
            let lang: String = info
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let ignore = info
                .strip_prefix(&format!("{lang},ignore"))
                .map(|r| r.trim().to_string());
            open = Some(Block {
                file: file.to_string(),
                line: i + 1,
                lang,
                ignore,
                text: String::new(),
            });
        }
    }
    assert!(open.is_none(), "{file}: a fence is not closed");
    out
}

/// The `// trial: magic simulate ARGS` line of a script: ARGS.
fn trial_args(text: &str) -> Option<String> {
    text.lines()
        .find_map(|l| l.trim().strip_prefix("// trial: magic simulate "))
        .map(|a| a.trim().to_string())
}

fn run(cmd: &mut Command, what: &str) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "{what} failed:\n{stderr}\n{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(
        !stderr.lines().any(|l| l.starts_with("warning")),
        "{what} warns:\n{stderr}"
    );
    stderr
}

/// Trials by their simulate arguments, each simulated once.
struct Trials {
    root: PathBuf,
    made: BTreeMap<String, PathBuf>,
}

impl Trials {
    fn get(&mut self, args: &str) -> PathBuf {
        if let Some(d) = self.made.get(args) {
            return d.clone();
        }
        let dir = self.root.join(format!("trial{}", self.made.len()));
        let mut cmd = common::magic();
        cmd.current_dir(ROOT).arg("simulate");
        cmd.args(args.split_whitespace());
        cmd.arg("--out").arg(&dir);
        run(&mut cmd, &format!("magic simulate {args}"));
        if !args.contains("--static") {
            run(
                common::magic().arg("armfit").arg(&dir),
                &format!("magic armfit ({args})"),
            );
        }
        self.made.insert(args.to_string(), dir.clone());
        dir
    }
}

/// Runs one script on the trial it names.
fn run_script(trials: &mut Trials, label: &str, path: &Path, text: &str) {
    let args = trial_args(text).unwrap_or_else(|| {
        panic!("{label}: names no trial (a line `// trial: magic simulate ARGS`), and is not fenced rhai,ignore")
    });
    let data = trials.get(&args);
    let out = trials
        .root
        .join(format!("out-{}", label.replace(['/', ':', '.'], "_")));
    let mut cmd = common::magic();
    cmd.current_dir(ROOT);
    if text.contains("magic batch --script") {
        cmd.args(["batch", "--script"])
            .arg(path)
            .arg(&data)
            .arg("--out")
            .arg(&out);
    } else {
        cmd.arg("run")
            .arg(path)
            .arg("--data")
            .arg(&data)
            .arg("--out")
            .arg(&out);
    }
    run(&mut cmd, label);
}

#[test]
fn every_documented_example_runs_on_the_trial_it_names() {
    let scratch = common::scratch_dir("docs-examples", "all");
    let mut trials = Trials {
        root: scratch.clone(),
        made: BTreeMap::new(),
    };
    let mut files = vec![PathBuf::from(ROOT).join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);

    let (mut ran_rhai, mut ran_sh, mut ignored) = (0, 0, Vec::new());
    for path in &files {
        let name = path.strip_prefix(ROOT).unwrap().display().to_string();
        let text = std::fs::read_to_string(path).unwrap();
        let work = scratch.join(format!("sh-{}", name.replace(['/', '.'], "_")));
        let mut work_made = false;
        for b in blocks(&name, &text) {
            if b.lang != "rhai" && b.lang != "sh" {
                continue;
            }
            let label = format!("{}:{}", b.file, b.line);
            if let Some(reason) = &b.ignore {
                assert!(
                    reason.starts_with('(') && reason.ends_with(')') && reason.len() > 4,
                    "{label}: an ignored block gives its reason in parentheses"
                );
                ignored.push(label);
                continue;
            }
            if b.lang == "rhai" {
                let file = scratch.join(format!("{}.rhai", label.replace(['/', ':', '.'], "_")));
                std::fs::write(&file, &b.text).unwrap();
                run_script(&mut trials, &label, &file, &b.text);
                ran_rhai += 1;
            } else {
                if !work_made {
                    std::fs::create_dir_all(&work).unwrap();
                    for d in ["examples", "sensors", "macros"] {
                        std::os::unix::fs::symlink(Path::new(ROOT).join(d), work.join(d)).unwrap();
                    }
                    work_made = true;
                }
                let bin = Path::new(common::MAGIC).parent().unwrap();
                let path_var = format!(
                    "{}:{}",
                    bin.display(),
                    std::env::var("PATH").unwrap_or_default()
                );
                run(
                    Command::new("sh")
                        .args(["-e", "-c", &b.text])
                        .current_dir(&work)
                        .env("PATH", path_var),
                    &format!("{label}:\n{}", b.text),
                );
                ran_sh += 1;
            }
        }
    }

    // Scripts only: examples/notebook.ipynb is run by the Python tests.
    let mut examples: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rhai" || e == "mac"))
        .collect();
    examples.sort();
    for path in &examples {
        let label = path.strip_prefix(ROOT).unwrap().display().to_string();
        let text = std::fs::read_to_string(path).unwrap();
        run_script(&mut trials, &label, path, &text);
    }
    eprintln!(
        "ran {ran_rhai} rhai and {ran_sh} sh blocks and {} example files on {} trials; {} blocks ignored: {}",
        examples.len(),
        trials.made.len(),
        ignored.len(),
        ignored.join(", ")
    );
    // What runs: the README's and the docs' scripts, and every example.
    assert_eq!(ran_rhai, 4, "rhai blocks run");
    assert_eq!(ran_sh, 5, "sh blocks run");
    assert_eq!(examples.len(), 10);
    // Each ignored block is a decision: a new one changes this count.
    assert_eq!(ignored.len(), 18, "{ignored:?}");
    let _ = std::fs::remove_dir_all(&scratch);
}
