//! A stable, bounded stand-in for the cargo-fuzz targets in `fuzz/` (which
//! need nightly): a few thousand deterministic mutations of real trial files
//! and scripts fed to the same entry points, `magic::fuzzing::read_any_bytes`
//! and `magic::fuzzing::run_script_bytes`. No input may panic (those entry
//! points also panic when an invariant breaks: a failed read that changed its
//! frame, a script that changed the data folder), and every failure must be
//! an error with a message.

use magic::fuzzing::{read_any_bytes, run_script_bytes};
use magic::rig::{SensorKind, TableKind, TrialSpec};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// SplitMix64: a tiny seeded generator, so every run sees the same inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One libFuzzer-style mutation: flip, overwrite, insert, delete, duplicate,
/// splice from another seed, or insert a token of the input's language.
fn mutate(rng: &mut Rng, input: &[u8], corpus: &[Vec<u8>], tokens: &[&[u8]]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = out.len();
        let at = rng.below(len + 1);
        match rng.below(7) {
            0 if len > 0 => out[at.min(len - 1)] ^= 1 << rng.below(8),
            1 if len > 0 => out[at.min(len - 1)] = rng.next() as u8,
            2 => {
                let byte = [0u8, 0xff, 0x7f, 0x80, b'\n', b',', b'"', b'.'][rng.below(8)];
                out.insert(at, byte);
            }
            3 if len > 0 => {
                let end = (at + 1 + rng.below(16)).min(len);
                out.drain(at.min(end)..end);
            }
            4 if len > 0 => {
                let start = rng.below(len);
                let end = (start + 1 + rng.below(32)).min(len);
                let piece = out[start..end].to_vec();
                out.splice(at..at, piece);
            }
            5 => {
                let other = &corpus[rng.below(corpus.len())];
                if !other.is_empty() {
                    let start = rng.below(other.len());
                    let end = (start + 1 + rng.below(64)).min(other.len());
                    out.splice(at..at, other[start..end].iter().copied());
                }
            }
            _ => {
                let token = tokens[rng.below(tokens.len())];
                out.splice(at..at, token.iter().copied());
            }
        }
    }
    out.truncate(1 << 16);
    out
}

/// A script-aware mutation: whole lines deleted, duplicated, or borrowed from
/// another seed, and numbers swapped for edge values, so that most inputs
/// still parse and reach the commands (byte mutations mostly reach the parser).
fn mutate_lines(rng: &mut Rng, input: &[u8], corpus: &[Vec<u8>]) -> Vec<u8> {
    let text = String::from_utf8_lossy(input);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + rng.below(3) {
        let at = rng.below(lines.len() + 1);
        match rng.below(4) {
            0 if !lines.is_empty() => {
                lines.remove(at.min(lines.len() - 1));
            }
            1 if !lines.is_empty() => {
                let line = lines[at.min(lines.len() - 1)].clone();
                lines.insert(at, line);
            }
            2 => {
                let other = String::from_utf8_lossy(&corpus[rng.below(corpus.len())]).into_owned();
                let others: Vec<&str> = other.lines().collect();
                if !others.is_empty() {
                    lines.insert(at, others[rng.below(others.len())].to_string());
                }
            }
            _ if !lines.is_empty() => {
                let i = at.min(lines.len() - 1);
                let edge = [
                    "0", "-1", "1", "3", "64", "65", "256", "257", "2048", "1e308", "0.5",
                ];
                let edge = edge[rng.below(edge.len())];
                let line = &lines[i];
                if let Some(start) = line.find(|c: char| c.is_ascii_digit()) {
                    let end = line[start..]
                        .find(|c: char| !c.is_ascii_digit())
                        .map_or(line.len(), |e| start + e);
                    lines[i] = format!("{}{edge}{}", &line[..start], &line[end..]);
                }
            }
            _ => {}
        }
    }
    lines.join("\n").into_bytes()
}

fn trial_files() -> Vec<Vec<u8>> {
    let mut spec = TrialSpec::new(SensorKind::Gyro, TableKind::Vert, 0.1, 0.2);
    spec.points = 48;
    let trial = magic::rig::simulate_in_memory(&spec).expect("a short gyro trial");
    let mut files: Vec<Vec<u8>> = ["roti.mg2", "phi.mg2", "pit.mg2", "vacc.mg2"]
        .iter()
        .map(|name| {
            trial
                .channel(name)
                .expect("a gyro channel")
                .iter()
                .flat_map(|c| c.to_le_bytes())
                .collect()
        })
        .collect();
    files.push(trial.truth_csv().into_bytes());
    files.push(b"4092\n".to_vec());
    files.push(b"0.5 0.25, 0.125\n-1e-3\n7\n".to_vec());
    files.push(b"t,yaw\n0,1.5\n0.33,2.25\n0.67,-3\n".to_vec());
    files.push(Vec::new());
    files
}

/// Runs `count` mutated inputs through `entry`; returns (ok, err) counts.
fn campaign(
    name: &str,
    seed: u64,
    count: usize,
    corpus: &[Vec<u8>],
    tokens: &[&[u8]],
    by_lines: bool,
    mut entry: impl FnMut(&[u8]) -> (usize, usize),
) -> (usize, usize) {
    let mut rng = Rng(seed);
    let (mut ok, mut err) = (0, 0);
    // The seeds themselves first, then mutations of seeds and of recent finds.
    let mut pool: Vec<Vec<u8>> = corpus.to_vec();
    for i in 0..count {
        let input = if i < corpus.len() {
            corpus[i].clone()
        } else {
            let parent = pool[rng.below(pool.len())].clone();
            if by_lines && rng.below(5) > 0 {
                mutate_lines(&mut rng, &parent, corpus)
            } else {
                mutate(&mut rng, &parent, corpus, tokens)
            }
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| entry(&input)));
        match outcome {
            Ok((o, e)) => {
                ok += o;
                err += e;
            }
            Err(_) => panic!(
                "{name}: input {i} panicked (seed {seed}): {:?}",
                String::from_utf8_lossy(&input)
            ),
        }
        if pool.len() < 256 && rng.below(8) == 0 {
            pool.push(input);
        }
    }
    (ok, err)
}

#[test]
fn the_file_readers_survive_mutated_trial_files() {
    let started = Instant::now();
    // Three leading bytes choose the range and CSV column (see read_any_bytes).
    let corpus: Vec<Vec<u8>> = trial_files()
        .into_iter()
        .enumerate()
        .map(|(i, f)| [vec![i as u8 * 3, 0, i as u8], f].concat())
        .collect();
    let tokens: &[&[u8]] = &[
        b"NaN",
        b"inf",
        b"-inf",
        b"1e999",
        b"1e-400",
        b"\"",
        b"\r\n",
        b",,",
        b"\xff\xfe",
        b"0x10",
        b" ",
        b"+",
        b"-",
        b"e",
        b"\t",
    ];
    let (ok, err) = campaign(
        "read_any_bytes",
        0x5eed_0001,
        5000,
        &corpus,
        tokens,
        false,
        |input| {
            let outcomes = read_any_bytes(input);
            assert_eq!(outcomes.len(), 3);
            let mut counts = (0, 0);
            for o in outcomes {
                match o.result {
                    Ok(_) => counts.0 += 1,
                    Err(message) => {
                        assert!(!message.trim().is_empty(), "{}: an empty error", o.reader);
                        counts.1 += 1;
                    }
                }
            }
            counts
        },
    );
    // Both paths must have been exercised, or the campaign proved little.
    assert!(
        ok > 1000 && err > 3000,
        "{ok} reads succeeded, {err} failed"
    );
    eprintln!("readers: {ok} ok, {err} errors in {:?}", started.elapsed());
}

#[test]
fn the_script_runner_survives_mutated_scripts() {
    // The binary's main thread has 8 MiB of stack; Rhai's parser and the
    // macro calls recurse, so give the campaign the same.
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(script_campaign)
        .unwrap()
        .join()
        .unwrap();
}

fn script_campaign() {
    let started = Instant::now();
    let corpus: Vec<Vec<u8>> = [
        include_str!("../examples/watson.rhai"),
        "point(1, 64);\nreadi2(1, \"roti.mg2\");\nread(2, \"limfr\");\nlet limit = frar(2)[0];\n\
         multc(1, -360.0 / limit, 1);\naddc(1, 360, 1);\nderivx(1, 3);\nintegx(3, 4);\n\
         let s = examine(4);\ns.mean\n",
        "point(1, 64);\nreadi2(5, \"phi.mg2\");\nremovemean(5, 6);\nsinfr(6, 7, 1);\ncosfr(6, 8, 1);\n\
         shift(7, 1.5, 9);\nmult(7, 8, 10);\ndiv(10, 8, 11);\nwritecsv(\"f.csv\", [7, 8]);\n",
        "fn f(n) { if n > 0 { f(n - 1) } else { 0 } }\nlet x = [1, 2, 3];\nfor v in x { f(v); }\n\
         point(2, 5);\nsetto(0.0, 1.0);\n",
        "expt(1, 0);\nreadrig();\nwatson();\n",
        "let a = armfit();\na.omega0\n",
        "point(1, 64); readi2(1, \"rate.mg2\"); writei2(1, \"r.mg2\"); unwrapfr(1, 2, 360); flyback(1, 3);",
        // What cargo-fuzz found: a macro after a dot panicked Rhai's parser.
        include_str!("../fuzz/seeds/run_script/crash-dotted-macro-minimised"),
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    let tokens: &[&[u8]] = &[
        b"(",
        b")",
        b"{",
        b"}",
        b";",
        b",",
        b"0",
        b"-1",
        b"257",
        b"1e308",
        b"1.5",
        b"\"../\"",
        b"\"/etc/passwd\"",
        b"point(",
        b"readi2(",
        b"loop {}",
        b"fn g(){g()}",
        b"g();",
        b"watson(",
        b"accs(",
        b"let ",
        b"=",
        b"+",
        b"/ 0",
        b"//",
        b"\n",
        b"\"",
        b"[",
        b"]",
    ];
    let (ok, err) = campaign(
        "run_script_bytes",
        0x5eed_0002,
        4000,
        &corpus,
        tokens,
        true,
        |input| match run_script_bytes(input) {
            // Counted as (ran, failed to parse).
            Ok(()) => (1, 0),
            Err(message) => {
                assert!(
                    message.starts_with("error: ") && message.len() > 7,
                    "{message:?}"
                );
                if message.starts_with("error: syntax error") {
                    (0, 1)
                } else {
                    (1, 0)
                }
            }
        },
    );
    // Most inputs must get past the parser to the commands, or the campaign
    // only tested Rhai's parser.
    let (ran, unparsed) = (ok, err);
    assert!(
        ran > 1600 && unparsed > 200,
        "{ran} scripts ran, {unparsed} did not parse"
    );
    eprintln!(
        "scripts: {ran} ran (to the end or to a runtime error), {unparsed} syntax errors in {:?}",
        started.elapsed()
    );
}

#[test]
fn the_command_line_checks_survive_mutated_arguments() {
    let corpus: Vec<Vec<u8>> = [
        "run\0s.rhai\0--dump\x001-40\0--dump-csv\0f.csv",
        "run\0s.rhai\0--dump\x001,2,51\0--dump-csv\0-",
        "run\0s.rhai\0--dump\x001-99999999999\0--dump-csv\0f.csv",
        "run\0s.rhai\0--dump\x00256-257\0--dump-csv\0f.csv\0--timeout\x001e20",
        "batch\0--script\0s.rhai\0t1\0--jobs\x001000\0--max-memory\x000",
        "run\0s.rhai\0--max-frame-values\x000\0--max-string\x000",
        "../data/roti.mg2",
        "link-to-data/x.csv",
        "data/sub/../roti.mg2",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    let tokens: &[&[u8]] = &[
        b"\0--dump\0",
        b"-",
        b",",
        b"9223372036854775807",
        b"\0--timeout\0",
        b"1e308",
        b"..",
        b"/",
        b"data",
        b"link-to-data",
        b"\0--allow-any-path",
        b"0",
        b"257",
    ];
    let (_, _) = campaign("cli_args", 11, 3000, &corpus, tokens, false, |input| {
        magic::fuzzing::parse_cli_bytes(input);
        magic::fuzzing::dump_path_bytes(input);
        (1, 0)
    });
}

#[test]
fn every_reader_refuses_fifos_links_folders_and_huge_declared_sizes_at_once() {
    let messages = magic::fuzzing::read_special_files();
    assert!(messages.len() >= 9, "{messages:?}");
    assert!(messages.iter().any(|m| m.contains("FIFO")), "{messages:?}");
    assert!(
        messages.iter().any(|m| m.contains("a folder")),
        "{messages:?}"
    );
    assert!(
        messages.iter().any(|m| m.contains("more than the limit")),
        "{messages:?}"
    );
}
