//! Helpers the integration-test binaries share (`mod common;` in each):
//! scratch folders that cannot collide between binaries or runs, and the
//! binary under test.
#![allow(dead_code)] // each binary uses some of them

pub mod fixtures;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The `magic` binary cargo built for these tests.
pub const MAGIC: &str = env!("CARGO_BIN_EXE_magic");

/// A command running the binary under test.
pub fn magic() -> Command {
    Command::new(MAGIC)
}

/// `TMP/magic-SUITE-NAME-PID`, removed if a failed run left it, not created.
pub fn scratch_path(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("magic-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// [`scratch_path`], created empty.
pub fn scratch_dir(suite: &str, name: &str) -> PathBuf {
    let dir = scratch_path(suite, name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every file's bytes under `dir`, by relative path.
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().to_path_buf();
                files.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// A scratch folder removed when dropped (a passing test leaves nothing).
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// [`scratch_dir`], removed on drop.
    pub fn new(suite: &str, name: &str) -> Scratch {
        Scratch(scratch_dir(suite, name))
    }

    pub fn join(&self, part: &str) -> PathBuf {
        self.0.join(part)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A data folder and an output folder for a library `Session`, in a
/// scratch folder removed on drop: the set-up of the suites that drive the
/// library (`finite_out`, `limits`, `sigproc_fits`, `sigproc_script`).
pub struct SessionDirs {
    _root: Scratch,
    pub data: PathBuf,
    pub out: PathBuf,
}

impl SessionDirs {
    /// Empty `data` and `out` folders.
    pub fn new(suite: &str, name: &str) -> SessionDirs {
        let root = Scratch::new(suite, name);
        let data = root.join("data");
        std::fs::create_dir_all(&data).unwrap();
        SessionDirs::around(root, data)
    }

    /// `data` a simulated trial ([`simulated_trial`]), `out` empty.
    pub fn with_trial(
        suite: &str,
        name: &str,
        sensor: magic::rig::SensorKind,
        table: magic::rig::TableKind,
        points: usize,
    ) -> SessionDirs {
        let root = Scratch::new(suite, name);
        let data = root.join("trial");
        simulated_trial(&data, sensor, table, points);
        SessionDirs::around(root, data)
    }

    fn around(root: Scratch, data: PathBuf) -> SessionDirs {
        let out = root.join("out");
        std::fs::create_dir_all(&out).unwrap();
        SessionDirs {
            _root: root,
            data,
            out,
        }
    }

    /// `magic run`'s options over these folders (the default limits).
    pub fn options(&self) -> magic::script::SessionOptions {
        magic::script::SessionOptions {
            data_dir: self.data.clone(),
            out_dir: self.out.clone(),
            ..magic::script::SessionOptions::default()
        }
    }

    /// A session with [`SessionDirs::options`].
    pub fn session(&self) -> magic::script::Session {
        magic::script::Session::new(self.options()).unwrap()
    }
}

/// A simulated trial of the built-in twin written to `dir` (seed 1, the
/// library default), for suites that need a real trial folder.
pub fn simulated_trial(
    dir: &Path,
    sensor: magic::rig::SensorKind,
    table: magic::rig::TableKind,
    points: usize,
) {
    let spec = magic::rig::TrialSpec {
        points,
        ..magic::rig::TrialSpec::new(sensor, table, 0.12, 0.17)
    };
    magic::rig::simulate(&spec, dir, false).unwrap();
}

/// A command's standard output and error, as text.
pub fn text(out: &std::process::Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `magic repl [FLAGS] --data DATA --out OUT` with its config folder
/// (`MAGIC_CONFIG_DIR`) at `config`, fed `input` through a pipe as a user's
/// shell would, run to its end.
pub fn repl_piped(
    flags: &[&str],
    data: &Path,
    out: &Path,
    config: &Path,
    input: &str,
) -> std::process::Output {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = magic()
        .arg("repl")
        .args(flags)
        .arg("--data")
        .arg(data)
        .arg("--out")
        .arg(out)
        .env("MAGIC_CONFIG_DIR", config)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}
