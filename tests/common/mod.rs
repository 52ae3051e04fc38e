//! Helpers the integration-test binaries share (`mod common;` in each):
//! scratch folders that cannot collide between binaries or runs, and the
//! binary under test.
#![allow(dead_code)] // each binary uses some of them

use std::path::PathBuf;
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
