//! The architecture invariants of `docs/architecture.md`, checked on the
//! source text: the layering (no import runs back up the data chain) and
//! the one opener and one writer for files.

use std::path::{Path, PathBuf};

fn sources(dir: &str) -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut stack = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join(dir)];
    while let Some(d) = stack.pop() {
        if d.is_file() {
            let text = std::fs::read_to_string(&d).unwrap();
            out.push((d, text));
            continue;
        }
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                out.push((path, text));
            }
        }
    }
    assert!(!out.is_empty(), "no sources under {dir}");
    out
}

/// The code before the file's unit tests: tests may use whatever they like.
fn non_test(text: &str) -> &str {
    text.split("#[cfg(test)]").next().unwrap_or(text)
}

fn refuse(dir: &str, words: &[&str], why: &str) {
    for (path, text) in sources(dir) {
        for word in words {
            assert!(
                !non_test(&text).contains(word),
                "{} names `{word}`: {why}",
                path.display()
            );
        }
    }
}

#[test]
fn the_frame_engine_knows_nothing_of_rhai_or_the_script_layer() {
    refuse(
        "src/frames",
        &["rhai", "crate::script", "crate::cli"],
        "the frame engine is a plain Rust library",
    );
}

#[test]
fn the_twin_never_reaches_the_engine_or_scripts() {
    refuse(
        "src/rig",
        &[
            "crate::frames",
            "crate::script",
            "crate::armfit",
            "crate::paper",
        ],
        "the twin makes trials from physics alone, so it can prove the analysis",
    );
}

#[test]
fn io_is_the_bottom_layer() {
    refuse(
        "src/io",
        &["crate::frames", "crate::script", "crate::rig", "crate::cli"],
        "file formats know nothing above them",
    );
}

#[test]
fn memo_constants_come_from_the_memo_module_not_the_twin() {
    for dir in [
        "src/script",
        "src/armfit.rs",
        "src/classic",
        "src/batch",
        "src/frames",
    ] {
        refuse(
            dir,
            &["rig::constants"],
            "the memo's numbers live in crate::memo; the twin is not a constants library",
        );
    }
}

#[test]
fn every_read_goes_through_the_one_opener_and_every_write_through_the_atomic_writer() {
    for (path, text) in sources("src") {
        let name = path.to_string_lossy().replace('\\', "/");
        if name.ends_with("src/fuzzing.rs") {
            continue; // writes its own scratch inputs
        }
        let code = non_test(&text);
        if !name.ends_with("src/io/open.rs") {
            for word in ["File::open(", "read_to_string(", "fs::read("] {
                assert!(
                    !code.contains(word),
                    "{name} reads with `{word}`: use io::open (no FIFO waits, sizes checked)"
                );
            }
        }
        if !name.ends_with("src/io/atomic.rs") && !name.ends_with("src/io/open.rs") {
            for word in ["File::create(", "fs::write(", "OpenOptions::new()"] {
                for (i, line) in code.lines().enumerate() {
                    // A deliberate exception says so just above: `// sandbox-ok: why`.
                    let marked = code
                        .lines()
                        .skip(i.saturating_sub(3))
                        .take(i - i.saturating_sub(3))
                        .any(|l| l.contains("sandbox-ok"));
                    assert!(
                        !line.contains(word) || marked,
                        "{name}:{} opens a file with `{word}`: use io::open / io::atomic (no links followed, no FIFO waits, no half files), or mark a deliberate exception `// sandbox-ok: why`",
                        i + 1
                    );
                }
            }
        }
    }
}

/// Only the CLI says `error:`: the library's errors are typed and carry no
/// prefix (a script's diagnostic is headed by `script::error`, which renders
/// it; the fuzz harness checks that heading).
#[test]
fn only_the_cli_and_the_script_diagnostic_write_the_error_prefix() {
    for (path, text) in sources("src") {
        let allowed = ["src/cli/", "src/script/error.rs", "src/fuzzing.rs"]
            .iter()
            .any(|a| path.to_string_lossy().contains(a));
        if allowed {
            continue;
        }
        for (n, line) in non_test(&text).lines().enumerate() {
            let trimmed = line.trim_start();
            // Taking a diagnostic's heading off is not writing one.
            if trimmed.starts_with("//") || trimmed.contains("strip_prefix") {
                continue;
            }
            assert!(
                !line.contains("\"error: "),
                "{}:{}: a library message starts with `error: `; return a typed error and let the CLI add the prefix",
                path.display(),
                n + 1
            );
        }
    }
}

/// The integration tests share one helper module: the binary under test
/// and scratch folders (named by suite and process, so binaries running at
/// once never collide) come from `tests/common`.
#[test]
fn test_suites_take_the_binary_and_scratch_folders_from_tests_common() {
    for (path, text) in sources("tests") {
        if path.ends_with("common/mod.rs") || path.ends_with("architecture.rs") {
            continue;
        }
        for word in ["env!(\"CARGO_BIN_EXE_magic\")", "std::env::temp_dir()"] {
            assert!(
                !text.contains(word),
                "{} names `{word}`: use tests/common (MAGIC, magic(), scratch_path, scratch_dir, Scratch)",
                path.display()
            );
        }
    }
}

// ---- the module graph ------------------------------------------------------
//
// Each file of `src/` is a room; each `crate::…`, `super::…` or `self::…`
// path in its code (unit tests and comments left out) is an arrow to the
// longest prefix of the path that is a file (`src/a/b.rs`, `src/a/b/mod.rs`
// or `src/a.rs`). The same reading as `import-cycles.py` in the shared
// tools, written here so the test needs nothing but the sources.

type Graph = std::collections::BTreeMap<String, std::collections::BTreeSet<String>>;

/// The code of a file as the graph reads it: no unit tests, no `//` comments.
fn graph_code(text: &str) -> String {
    let code = match text.find("#[cfg(test)]") {
        Some(at) if text[at + 12..].trim_start().starts_with("mod tests") => &text[..at],
        _ => text,
    };
    code.lines()
        .map(|l| l.find("//").map_or(l, |at| &l[..at]))
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Every path the code names from `crate`, `super` or `self`, resolved to
/// module segments from the crate root (`use a::{b, c::d}` gives two).
fn named_paths(module: &[String], code: &str) -> Vec<Vec<String>> {
    let chars: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let word_start = i == 0 || !is_ident(chars[i - 1]);
        let rest: String = chars[i..chars.len().min(i + 7)].iter().collect();
        let root = ["crate", "super", "self"]
            .into_iter()
            .find(|r| rest.starts_with(r) && word_start);
        let Some(root) = root else {
            i += 1;
            continue;
        };
        let mut j = i + root.len();
        if chars.get(j).is_some_and(|&c| is_ident(c)) {
            i = j;
            continue;
        }
        let mut base: Vec<String> = match root {
            "crate" => Vec::new(),
            "self" => module.to_vec(),
            _ => module[..module.len() - 1.min(module.len())].to_vec(),
        };
        // `super::super::…`: one level up for each.
        while chars[j..].starts_with(&[':', ':', 's', 'u', 'p', 'e', 'r'])
            && !chars.get(j + 7).is_some_and(|&c| is_ident(c))
        {
            base.pop();
            j += 7;
        }
        // A bare `super` (as in `pub(super)`) or `self` names no path.
        if !chars[j..].starts_with(&[':', ':']) {
            i = j;
            continue;
        }
        let (paths, end) = use_tree(&chars, j, base);
        out.extend(paths);
        i = end.max(i + 1);
    }
    out
}

/// Reads `::a::b`, `::a::{b, c::{d}}`… from `at`: the full paths it names.
fn use_tree(chars: &[char], mut at: usize, mut path: Vec<String>) -> (Vec<Vec<String>>, usize) {
    loop {
        if !chars[at..].starts_with(&[':', ':']) {
            return (vec![path], at);
        }
        at += 2;
        while chars.get(at).is_some_and(|c| c.is_whitespace()) {
            at += 1;
        }
        if chars.get(at) == Some(&'{') {
            let mut found = Vec::new();
            at += 1;
            loop {
                while chars
                    .get(at)
                    .is_some_and(|&c| c.is_whitespace() || c == ',')
                {
                    at += 1;
                }
                match chars.get(at) {
                    None => return (found, at),
                    Some('}') => return (found, at + 1),
                    _ => {}
                }
                let start = at;
                while chars.get(at).is_some_and(|&c| is_ident(c)) {
                    at += 1;
                }
                if at == start {
                    at += 1; // `*`, `as` renames' spaces and the like
                    continue;
                }
                let word: String = chars[start..at].iter().collect();
                let mut item = path.clone();
                if word != "self" {
                    item.push(word);
                }
                let (paths, end) = use_tree(chars, at, item);
                found.extend(paths);
                at = end;
                // Skip an `as name` rename up to the next item.
                while chars
                    .get(at)
                    .is_some_and(|&c| c != ',' && c != '}' && c != ';')
                {
                    at += 1;
                }
            }
        }
        let start = at;
        while chars.get(at).is_some_and(|&c| is_ident(c)) {
            at += 1;
        }
        if at == start {
            return (vec![path], at);
        }
        path.push(chars[start..at].iter().collect());
    }
}

/// The file-level import graph of `src/`, by path relative to the crate.
fn import_graph() -> Graph {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files: std::collections::BTreeMap<Vec<String>, String> = Default::default();
    let mut texts = Vec::new();
    for (path, text) in sources("src") {
        let rel = path
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let mut module: Vec<String> = rel
            .trim_end_matches(".rs")
            .split('/')
            .map(String::from)
            .collect();
        if module.last().is_some_and(|m| m == "mod") {
            module.pop();
        }
        if module == ["lib"] || module == ["main"] {
            module.clear();
        }
        let name = format!("src/{rel}");
        files.insert(module.clone(), name.clone());
        texts.push((module, name, text));
    }
    let mut graph = Graph::new();
    for (module, name, text) in texts {
        let arrows = graph.entry(name.clone()).or_default();
        for path in named_paths(&module, &graph_code(&text)) {
            let target = (1..=path.len()).rev().find_map(|k| files.get(&path[..k]));
            if let Some(target) = target.filter(|t| **t != name) {
                arrows.insert(target.clone());
            }
        }
    }
    graph
}

/// The graph's cycles: each set of files that reach one another, sorted.
fn cycles(graph: &Graph) -> Vec<Vec<String>> {
    let reach = |from: &String| {
        let mut seen = std::collections::BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(n) = stack.pop() {
            for next in graph.get(&n).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let reached: std::collections::BTreeMap<&String, _> =
        graph.keys().map(|n| (n, reach(n))).collect();
    let mut out: Vec<Vec<String>> = Vec::new();
    for (n, r) in &reached {
        if !r.contains(*n) || out.iter().any(|c| c.contains(n)) {
            continue;
        }
        let cycle: Vec<String> = reached
            .iter()
            .filter(|(m, mr)| r.contains(**m) && mr.contains(*n))
            .map(|(m, _)| (*m).clone())
            .collect();
        out.push(cycle);
    }
    out
}

#[test]
fn the_module_graph_has_no_cycle() {
    let graph = import_graph();
    // The reading works: it sees arrows the code is known to hold.
    let arrow = |from: &str, to: &str| graph[from].contains(to);
    assert!(arrow("src/script/session.rs", "src/script/macro_call.rs"));
    assert!(arrow("src/rig/engine.rs", "src/rig/record.rs"));
    assert!(arrow("src/macro_sources.rs", "src/classic/mod.rs"));
    let found = cycles(&graph);
    assert!(
        found.is_empty(),
        "the imports go round (each line a set of files that import one another): {}",
        found
            .iter()
            .map(|c| c.join(" <-> "))
            .collect::<Vec<_>>()
            .join("; ")
    );
}

/// The floors of `docs/architecture.md`, top to bottom: a file imports only
/// from its own floor or below (within a floor, the graph has no cycle).
const FLOORS: &[&[&str]] = &[
    &["src/main.rs", "src/lib.rs", "src/cli/", "src/fuzzing"],
    &[
        "src/batch/",
        "src/sweep/",
        "src/paper/",
        "src/characterise/",
    ],
    &["src/macro_sources.rs"],
    &["src/classic/"],
    &["src/script/"],
    &[
        "src/armfit.rs",
        "src/plot/",
        "src/frames/",
        "src/rig/",
        "src/reference/",
    ],
    &["src/dsp/"],
    &["src/io/", "src/budget.rs", "src/memo.rs"],
];

fn floor_of(file: &str) -> usize {
    FLOORS
        .iter()
        .position(|f| f.iter().any(|p| file.starts_with(p)))
        .unwrap_or_else(|| {
            panic!("{file} is on no floor of FLOORS: add it, and to docs/architecture.md")
        })
}

#[test]
fn no_import_runs_up_a_floor() {
    for (from, arrows) in import_graph() {
        for to in arrows {
            assert!(
                floor_of(&to) >= floor_of(&from),
                "{from} imports {to}, a floor above it (docs/architecture.md, the floors)"
            );
        }
    }
}

/// The Rhai layer takes macros already translated: it never names the
/// classic reader, which sits above it (`crate::macro_sources` joins them).
#[test]
fn the_script_layer_never_names_the_classic_reader() {
    for (path, text) in sources("src/script") {
        let code = non_test(&text);
        for word in ["crate::classic", "classic::", "super::classic"] {
            assert!(
                !code.contains(word),
                "{} names `{word}`: the Rhai layer takes macro sources already translated",
                path.display()
            );
        }
    }
    for (from, arrows) in import_graph() {
        if from.starts_with("src/script/") {
            assert!(
                arrows.iter().all(|to| !to.starts_with("src/classic/")),
                "{from} imports the classic reader: {arrows:?}"
            );
        }
    }
}

/// The classic reader is a front end of text: it reads no file (whoever
/// reads one, the session or `macro_sources`, hands it the text).
#[test]
fn the_classic_reader_reads_no_file() {
    refuse(
        "src/classic",
        &[
            "crate::io",
            "read_macro_text",
            "read_dir",
            "crate::macro_sources",
        ],
        "the classic reader turns `.mac` text into Rhai; the layer above reads the files",
    );
}
