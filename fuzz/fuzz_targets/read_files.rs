//! The bytes as an `.mg2`, an ASCII and a CSV file, read into a workspace
//! (`magic::fuzzing::read_any_bytes`, which panics if an invariant breaks).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = magic::fuzzing::read_any_bytes(data);
});
