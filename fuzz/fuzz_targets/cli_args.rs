//! The bytes as command-line arguments (split at NUL and newline), parsed
//! and checked as `run` and `batch` check them before running, and as a
//! `--dump-csv` path (`magic::fuzzing::parse_cli_bytes`, `dump_path_bytes`,
//! which panic if a check accepts a frame list or path it must refuse).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    magic::fuzzing::parse_cli_bytes(data);
    magic::fuzzing::dump_path_bytes(data);
});
