//! The one rule for native work (issue 20, items 4 and 5), over the command
//! table: every signal-processing command estimates what it allocates
//! against `--max-memory` before allocating it, and checks `--timeout` in
//! every loop that can run long. Each command of the table's "Signal
//! processing" group (and the `.npy` pair) is run at a size just past the
//! limit and must stop with the budget's own error naming it, leaving its
//! destination as it was; a command added to the group without a case here
//! fails `every_signal_command_has_a_limit_case`.
//!
//! Also here: the real-time figures through the binary (`--timeout 1` on a
//! 131 072-tap `lfilter` stops near 1 s), one over-budget trial in a batch
//! failing only that trial, and the finiteness of every number a signal
//! command returns (item 14).

mod common;

use common::SessionDirs as Dirs;

use magic::frames::XAxis;
use magic::script::catalog::{Group, COMMANDS};
use magic::script::{Limits, Session, SessionOptions};
use std::time::{Duration, Instant};

/// The memory ceiling of the memory cases: 1 MiB.
const CEILING: u64 = 1 << 20;
/// Just past it: one f64 more than the ceiling holds.
const PAST: usize = (CEILING / 8) as usize + 1;
/// Points of the frames of the deadline cases: every ticked loop over them
/// does more than `budget::CHECK_EVERY` steps, so it must look at the clock.
const LONG: usize = 1 << 21;

/// How a case must end.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// The budget's memory error (`--max-memory`), naming the command.
    Memory,
    /// Success: the command needs no memory that grows with its input.
    Fits,
}

/// One command's case: the script lines (frames 1 and 2 hold the input,
/// frame 9 is the destination, which must be left as it was on failure).
/// `memory` must end in the budget's memory error (or fit, as said);
/// `timeout` always in its deadline error, naming the command.
struct Case {
    command: &'static str,
    memory: &'static str,
    timeout: &'static str,
    memory_expect: Expect,
}

const CASES: &[Case] = &[
    Case {
        command: "butter",
        memory: "butter(1, 9, 4, 5.0, \"low\")",
        timeout: "butter(1, 9, 2, 5.0, \"low\")",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "filtfilt",
        memory: "filtfilt(1, 9, 4, 5.0, \"low\")",
        timeout: "filtfilt(1, 9, 2, 5.0, \"low\")",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "lfilter",
        memory: "lfilter(1, 9, [0.5, 0.5], [1.0])",
        timeout: "lfilter(1, 9, [0.5, 0.5], [1.0])",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "sosfilt",
        memory: "sosfilt(1, 9, iirfilter(4, 5.0, \"low\", 100.0))",
        timeout: "sosfilt(1, 9, iirfilter(2, 5.0, \"low\", 100.0))",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "sosfiltfilt",
        memory: "sosfiltfilt(1, 9, iirfilter(4, 5.0, \"low\", 100.0), #{padtype: \"even\"})",
        timeout: "sosfiltfilt(1, 9, iirfilter(2, 5.0, \"low\", 100.0))",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "cheby1",
        memory: "cheby1(1, 9, 4, 0.5, 5.0, \"low\")",
        timeout: "cheby1(1, 9, 2, 0.5, 5.0, \"low\")",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "cheby2",
        memory: "cheby2(1, 9, 4, 40.0, 5.0, \"high\")",
        timeout: "cheby2(1, 9, 2, 40.0, 5.0, \"high\")",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "ellip",
        memory: "ellip(1, 9, 4, 0.5, 40.0, [5.0, 20.0], \"stop\")",
        timeout: "ellip(1, 9, 2, 0.5, 40.0, 5.0, \"low\")",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "bessel",
        memory: "bessel(1, 9, 4, [5.0, 20.0], \"band\")",
        timeout: "bessel(1, 9, 2, 5.0, \"low\")",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "iirnotch",
        memory: "iirnotch(1, 9, 10.0, 30.0)",
        timeout: "iirnotch(1, 9, 10.0, 30.0)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "iirpeak",
        memory: "iirpeak(1, 9, 10.0, 30.0)",
        timeout: "iirpeak(1, 9, 10.0, 30.0)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "freqz",
        memory: "freqz(iirfilter(4, 5.0, \"low\", 100.0), 9, 10, #{worN: frlen(1)})",
        timeout: "freqz(firwin(31, 5.0, 100.0), 9, 10, #{worN: frlen(1), fs: 100.0})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "resample_fft",
        memory: "resample_fft(1, 9, frlen(1))",
        timeout: "resample_fft(1, 9, frlen(1))",
        memory_expect: Expect::Memory,
    },
    // filtfilt's b/a form and Gustafsson's edges, lfilter from a state, and
    // decimate's FIR and causal forms, under their commands' names.
    Case {
        command: "filtfilt",
        memory: "filtfilt(1, 9, [0.2, 0.3], [1.0, -0.5], #{method: \"gust\"})",
        timeout: "filtfilt(1, 9, [0.2, 0.3], [1.0, -0.5], #{padtype: \"even\", padlen: 10})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "lfilter",
        memory: "lfilter(1, 9, [0.5, 0.5], [1.0], #{zi: [0.25]})",
        timeout: "lfilter(1, 9, [0.5, 0.5], [1.0], #{zi: [0.25]})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "decimate",
        memory: "decimate(1, 9, 1, #{ftype: \"fir\"})",
        timeout: "decimate(1, 9, 2, #{ftype: \"fir\", zero_phase: false})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "movmean",
        memory: "movmean(1, 9, 5)",
        timeout: "movmean(1, 9, 5)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "movmedian",
        memory: "movmedian(1, 9, 5)",
        timeout: "movmedian(1, 9, 5)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "welch",
        memory: "welch(1, 9, idiv(frlen(1), 2))",
        timeout: "welch(1, 9, 256)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "tfestimate",
        memory: "tfestimate(1, 2, 9, 10, idiv(frlen(1), 2))",
        timeout: "tfestimate(1, 2, 9, 10, 256)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "coherence",
        memory: "coherence(1, 2, 9, idiv(frlen(1), 2))",
        timeout: "coherence(1, 2, 9, 256)",
        memory_expect: Expect::Memory,
    },
    // spectra (issue 23): the new commands and the options' own paths.
    Case {
        command: "welch",
        memory: "welch(1, 9, #{nperseg: 256, average: \"median\", window: [\"kaiser\", 8.6]})",
        timeout: "welch(1, 9, #{nperseg: 256, average: \"median\", nfft: 512})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "periodogram",
        memory: "periodogram(1, 9)",
        timeout: "periodogram(1, 9, #{window: \"hann\", detrend: \"linear\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "csd",
        memory: "csd(1, 2, 9, 10, #{nperseg: idiv(frlen(1), 2)})",
        timeout: "csd(1, 2, 9, 10, #{nperseg: 256, average: \"median\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "coherence",
        memory: "coherence(1, 2, 9, #{nperseg: 256, average: \"median\"})",
        timeout: "coherence(1, 2, 9, #{nperseg: 256, window: \"hamming\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "xcorr",
        memory: "xcorr(1, 2, 9, #{normalize: \"coeff\", mode: \"same\"})",
        timeout: "xcorr(1, 2, 9, #{normalize: \"unbiased\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "finddelay",
        memory: "finddelay(1, 2, #{integer: true, demean: false})",
        timeout: "finddelay(1, 2, #{integer: true, demean: false, maxlag: 100})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "detrend",
        memory: "detrend(1, 9, #{bp: [10, 200]})",
        timeout: "detrend(1, 9, #{bp: [10, 200]})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "movmedian",
        memory: "movmedian(1, 9, [3, 1], #{endpoints: \"discard\"})",
        timeout: "movmedian(1, 9, [3, 1], #{endpoints: 0.0})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "interp",
        memory: "interp(1, 2, 9, #{kind: \"cubic\", bc_type: \"natural\"})",
        timeout: "interp(1, 2, 9, #{kind: \"quadratic\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "interp_xy",
        memory: "interp_xy(3, 1, 3, 9, #{kind: \"cubic\", bc_type: \"clamped\"})",
        timeout: "interp_xy(3, 1, 3, 9, #{kind: \"nearest\", extrapolate: true})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "resample",
        memory: "resample(1, 9, 200.0)",
        timeout: "resample(1, 9, 200.0)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "decimate",
        memory: "decimate(1, 9, 1)",
        timeout: "decimate(1, 9, 2)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "interp",
        memory: "interp(1, 2, 9)",
        timeout: "interp(1, 2, 9)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "interp_xy",
        memory: "interp_xy(3, 1, 3, 9)",
        timeout: "interp_xy(3, 1, 3, 9)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "finddelay",
        memory: "finddelay(1, 2)",
        timeout: "finddelay(1, 2)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "xcorr",
        memory: "xcorr(1, 2, 9)",
        timeout: "xcorr(1, 2, 9)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "sinefit",
        memory: "sinefit(1, 0.0)",
        timeout: "sinefit(1, 1.0)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "polyfit",
        memory: "polyfit(1, 2)",
        timeout: "polyfit(1, 2)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "detrend",
        memory: "detrend(1, 9)",
        timeout: "detrend(1, 9)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "allan",
        memory: "allan(1, 9, 10)",
        timeout: "allan(1, 9, 10)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "adev",
        memory: "adev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "adev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "oadev",
        memory: "oadev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "oadev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "mdev",
        memory: "mdev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "mdev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "tdev",
        memory: "tdev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "tdev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "hdev",
        memory: "hdev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "hdev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "ohdev",
        memory: "ohdev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "ohdev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "totdev",
        memory: "totdev(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "totdev(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "mtie",
        memory: "mtie(1, 9, 10, #{data_type: \"freq\"})",
        timeout: "mtie(1, 9, 10, #{data_type: \"freq\"})",
        memory_expect: Expect::Memory,
    },
    // The model closure's calls tick the meter (and Rhai's own clock).
    Case {
        command: "curvefit",
        memory: "curvefit(|x, p| p[0] * x, 1, [1.0])",
        timeout: "curvefit(|x, p| p[0] * x, 1, [1.0])",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "noise",
        memory: "noise(9, frlen(1), 1.0, 7)",
        timeout: "noise(9, frlen(1), 1.0, 7)",
        memory_expect: Expect::Memory,
    },
    Case {
        command: "ramp",
        memory: "ramp(9, frlen(1))",
        timeout: "ramp(9, frlen(1))",
        memory_expect: Expect::Memory,
    },
    // Streams through a 64 KiB buffer: no copy of the frame, so it fits
    // any ceiling; its deadline is checked between the pieces.
    Case {
        command: "writenpy",
        memory: "writenpy(1, \"f.npy\")",
        timeout: "writenpy(1, \"f.npy\")",
        memory_expect: Expect::Fits,
    },
    Case {
        command: "readnpy",
        memory: "readnpy(9, \"big.npy\")",
        timeout: "readnpy(9, \"big.npy\")",
        memory_expect: Expect::Memory,
    },
];

/// Commands of the group that allocate nothing growing with their input,
/// and why.
const EXEMPT: &[(&str, &str)] = &[
    (
        "frame",
        "its input is a script array, already bounded by --max-array before the command runs",
    ),
    ("frlen", "returns a count, allocates nothing"),
    (
        "iirfilter",
        "a design of at most 100 poles: its size is bounded by the order, not by any frame",
    ),
    (
        "firwin",
        "at most 2^20 taps (8 MB), a fixed bound, returned as a script array under --max-array",
    ),
];

/// Commands whose inner loop has no meter, so that their deadline case may
/// finish before the clock is read: none now (`resample` and `decimate`
/// meter their filter loops in `dsp::resample`).
const NO_INNER_METER: &[&str] = &[];

fn dirs(name: &str) -> Dirs {
    Dirs::new("limits", name)
}

/// A session over `d` with the given ceiling and timeout, frames 1 and 2
/// holding `n` points of a 100 Hz signal, frame 9 a marker to be kept, and
/// `big.npy` in the data folder holding `n` values.
fn session(d: &Dirs, n: usize, max_memory: u64, timeout: Duration) -> Session {
    let s = Session::new(SessionOptions {
        limits: Limits {
            max_memory,
            timeout,
            ..Limits::default()
        },
        ..d.options()
    })
    .unwrap();
    {
        let mut ws = s.workspace_mut();
        let axis = XAxis::uniform(0.0, 0.01, "s");
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37 - 0.5).sin()).collect();
        ws.put("test", 1, a.clone(), axis).unwrap();
        ws.put("test", 2, b, axis).unwrap();
        // Increasing values: knots and targets for `interp_xy`.
        let ramp: Vec<f64> = (0..n).map(|i| i as f64).collect();
        ws.put("test", 3, ramp, axis).unwrap();
        ws.put("test", 9, vec![42.0], axis).unwrap();
        let npy = d.data.join("big.npy");
        if !npy.exists() || std::fs::metadata(&npy).unwrap().len() != 128 + 8 * n as u64 {
            magic::io::npy::write(&npy, &a).unwrap();
        }
    }
    s
}

fn signal_commands() -> Vec<&'static str> {
    let mut names: Vec<&str> = COMMANDS
        .iter()
        .filter(|c| c.group == Group::Signal)
        .map(|c| c.name)
        .collect();
    names.extend(["writenpy", "readnpy"]);
    names
}

#[test]
fn every_signal_command_has_a_limit_case() {
    for name in signal_commands() {
        let cased = CASES.iter().any(|c| c.command == name);
        let exempt = EXEMPT.iter().any(|(c, _)| *c == name);
        assert!(
            cased != exempt,
            "signal command `{name}` needs exactly one of: a case in tests/limits.rs CASES \
             (its allocation checked against --max-memory, its loops against --timeout), or an \
             entry in EXEMPT saying why it allocates nothing"
        );
    }
    for c in CASES {
        assert!(
            signal_commands().contains(&c.command),
            "{} is not a signal command",
            c.command
        );
    }
}

/// The error message of `line`, or None if it succeeded.
fn run(s: &mut Session, line: &str) -> Option<String> {
    s.run_source("limit.rhai", &format!("{line};"))
        .err()
        .map(|e| e.message)
}

#[test]
fn every_signal_command_refuses_past_the_memory_ceiling_before_allocating() {
    let d = dirs("memory");
    let mut failures = Vec::new();
    for case in CASES {
        let mut s = session(&d, PAST, CEILING, Duration::from_secs(60));
        let result = run(&mut s, case.memory);
        let ok = match (case.memory_expect, &result) {
            (Expect::Memory, Some(m)) => {
                m.starts_with(&format!("{}: ", case.command))
                    && m.contains("more than the memory limit of 1 MB (--max-memory)")
            }
            (Expect::Fits, None) => true,
            _ => false,
        };
        if !ok {
            failures.push(format!("{}: {result:?}", case.memory));
        }
        // A refused command leaves its destination as it was.
        assert_eq!(
            s.workspace().frame(9).unwrap().values,
            [42.0],
            "{}",
            case.memory
        );
    }
    assert!(failures.is_empty(), "{failures:#?}");
    // The same commands well below the ceiling succeed: the refusal is the
    // size, not the command.
    let mut failures = Vec::new();
    for case in CASES {
        let mut s = session(&d, PAST / 32, CEILING, Duration::from_secs(60));
        if let Some(m) = run(&mut s, case.memory) {
            failures.push(format!("{}: {m}", case.memory));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn every_signal_command_stops_at_the_deadline() {
    let d = dirs("deadline");
    let mut failures = Vec::new();
    for case in CASES {
        // The deadline passes 1 ms into the run: every loop over LONG
        // points looks at the clock at least once after it.
        let mut s = session(&d, LONG, 512 << 20, Duration::from_millis(1));
        let started = Instant::now();
        let result = run(&mut s, case.timeout);
        let took = started.elapsed();
        let timed_out = result.as_deref().is_some_and(|m| {
            m.starts_with(&format!("{}: ", case.command))
                && m.contains("ran longer than the time limit of 0.001 s (--timeout)")
        });
        let gap = NO_INNER_METER.contains(&case.command) && result.is_none();
        if !(timed_out || gap) {
            failures.push(format!("{}: {result:?}", case.timeout));
        }
        // Stopped within a few ticks of the meter, not at the loop's end.
        if timed_out && took > Duration::from_secs(3) {
            failures.push(format!("{}: stopped only after {took:?}", case.timeout));
        }
        if timed_out {
            assert_eq!(s.workspace().frame(9).unwrap().values, [42.0]);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_long_filter_stops_near_one_second_through_the_binary() {
    // Issue 20 item 5: 131 072 taps over 200 000 points is 2.6e10 steps
    // (tens of seconds); with --timeout 1 it must stop near 1 s.
    let d = dirs("binary");
    let script = d.out.join("lfilter.rhai");
    std::fs::write(
        &script,
        "ramp(1, 200000); setscale(1, 0.0, 0.01, \"s\");\n\
         let b = [0.00001]; for i in 0..17 { b += b; }\n\
         lfilter(1, 2, b, [1.0]);\n",
    )
    .unwrap();
    let started = Instant::now();
    let out = common::magic()
        .args(["run", "--timeout", "1", "--data"])
        .arg(&d.data)
        .arg("--out")
        .arg(&d.out)
        .arg(&script)
        .output()
        .unwrap();
    let took = started.elapsed();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("lfilter: it ran longer than the time limit of 1 s (--timeout)"),
        "{stderr}"
    );
    assert!(
        took >= Duration::from_secs(1) && took < Duration::from_millis(2500),
        "stopped after {took:?}"
    );
}

#[test]
fn resampling_to_80_gb_is_refused_before_allocating() {
    // Issue 20 item 4: 1 M points at 1 Hz to 10 kHz is 1e10 points (80 GB).
    let d = dirs("resample");
    let mut s = session(&d, 10, 512 << 20, Duration::from_secs(60));
    let m = run(
        &mut s,
        "ramp(1, 1000000); setscale(1, 0.0, 1.0, \"s\"); resample(1, 2, 10000.0)",
    )
    .unwrap();
    assert!(
        m.starts_with("resample: the resampled signal would need about 76")
            && m.ends_with("more than the memory limit of 512 MB (--max-memory)"),
        "{m}"
    );
    assert!(s.workspace().frame(2).is_some_and(|f| f.values.len() == 10));
}

#[test]
fn one_trial_past_the_budget_fails_alone_and_the_summary_is_written() {
    let root = common::Scratch::new("limits", "batch");
    let mut trials = Vec::new();
    for name in ["small", "huge"] {
        let t = root.join(name);
        std::fs::create_dir_all(&t).unwrap();
        trials.push(t);
    }
    let script = root.join("s.rhai");
    std::fs::write(
        &script,
        "ramp(1, 1000000); setscale(1, 0.0, 1.0, \"s\");\n\
         let rate = if trial.name == \"huge\" { 10000.0 } else { 2.0 };\n\
         resample(1, 2, rate);\n\
         #{ points: frlen(2) }\n",
    )
    .unwrap();
    let out = root.join("out");
    let result = common::magic()
        .arg("batch")
        .arg("--script")
        .arg(&script)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--jobs", "2"])
        .args(&trials)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success(), "{stderr}");
    assert!(stderr.contains("1 ok, 1 failed"), "{stderr}");
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(summary.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2, "{summary}");
    for row in &rows {
        match &row[col("trial")] {
            "small" => {
                assert_eq!(&row[col("status")], "ok");
                assert_eq!(&row[col("points")], "2000000");
            }
            "huge" => {
                assert_ne!(&row[col("status")], "ok");
                assert!(row[col("error")].contains("--max-memory"), "{summary}");
            }
            other => panic!("unexpected trial {other}"),
        }
    }
}

/// `sinefit(F, 0)` estimates the frequency first. Its one FFT was of the
/// signal zero-padded 8 times (32 M points for 4 M, several seconds that no
/// deadline could interrupt); now it is of the signal's own length and the
/// fine grid is searched in metered passes, so the deadline holds.
#[test]
fn sinefit_estimating_its_frequency_stops_at_the_deadline() {
    let d = dirs("sinefit-deadline");
    let mut s = session(&d, 1 << 22, 1 << 30, Duration::from_millis(1));
    let started = Instant::now();
    let result = run(&mut s, "sinefit(1, 0.0)");
    let took = started.elapsed();
    let m = result.expect("4 M points cannot be fitted in 1 ms");
    assert!(
        m.starts_with("sinefit: ") && m.contains("time limit of 0.001 s (--timeout)"),
        "{m}"
    );
    assert!(took < Duration::from_secs(3), "stopped only after {took:?}");
}
