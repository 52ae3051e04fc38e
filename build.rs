//! Links the release `magic` binary as a position-dependent (non-PIE)
//! executable on Linux (issue 28, docs/performance.md): a PIE of this size
//! makes the dynamic loader apply about 24 600 relative relocations at every
//! start, writing (and so copying) about 100 pages of the binary; the whole
//! start of `magic --version` took 3.1 ms of CPU against 1.2-1.5 ms without
//! them. The cost is that the executable's own code and data no longer load
//! at a random address (libraries, heap and stack still do): a hardening
//! measure, not a correctness one (docs/security.md). `MAGIC_PIE=1` at build
//! time keeps the PIE. Debug builds (the tests, CI) are linked as before.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=MAGIC_PIE");
    let linux = std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux");
    let release = std::env::var("PROFILE").as_deref() == Ok("release");
    let keep_pie = std::env::var_os("MAGIC_PIE").is_some_and(|v| !v.is_empty() && v != "0");
    if linux && release && !keep_pie {
        // gcc and clang, the linkers rustc drives on Linux, both take it;
        // the objects are position-independent either way.
        println!("cargo:rustc-link-arg-bin=magic=-no-pie");
    }
}
