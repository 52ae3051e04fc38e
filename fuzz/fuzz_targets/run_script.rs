//! The bytes as a script, run with tight limits in a scratch sandbox
//! (`magic::fuzzing::run_script_bytes`, which panics if the data folder
//! changed or an error had no message).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = magic::fuzzing::run_script_bytes(data);
});
