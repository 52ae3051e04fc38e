//! The macro library: the ported memo macros embedded in the binary, and the
//! user's macro folders, searched first so a user's file overrides a built-in.
//!
//! A macro is a `.rhai` file whose first code line is a comment in MAGIC's
//! own form, `// macro accs freq`, naming the macro (the file's stem) and
//! its parameters; the next comment line is its one-line summary.

use std::path::{Path, PathBuf};

/// Environment variable holding extra macro folders (separated like PATH).
pub const MACROS_ENV: &str = "MAGIC_MACROS";

/// The built-in macros, ported from the memo's Appendix A.
pub static BUILTIN: &[(&str, &str)] = &[
    ("expt", include_str!("../../macros/expt.rhai")),
    ("readrig", include_str!("../../macros/readrig.rhai")),
    ("watson", include_str!("../../macros/watson.rhai")),
    ("schinc", include_str!("../../macros/schinc.rhai")),
    ("humino", include_str!("../../macros/humino.rhai")),
    ("schacc", include_str!("../../macros/schacc.rhai")),
    ("fseries", include_str!("../../macros/fseries.rhai")),
    ("fnseries", include_str!("../../macros/fnseries.rhai")),
    ("accs", include_str!("../../macros/accs.rhai")),
];

/// One macro: where it came from, its parameters and its text.
#[derive(Debug, Clone)]
pub struct MacroDef {
    pub name: String,
    pub params: Vec<String>,
    pub summary: String,
    /// `macros/accs.rhai (built in)` or the user file's path: used in errors.
    pub origin: String,
    pub text: String,
    pub builtin: bool,
}

/// Parses a macro file's header.
pub fn parse(name: &str, origin: String, text: String, builtin: bool) -> Result<MacroDef, String> {
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let header = lines.next().unwrap_or("");
    let words: Vec<&str> = header
        .strip_prefix("//")
        .map(|rest| rest.split_whitespace().collect())
        .unwrap_or_default();
    if words.first() != Some(&"macro") || words.get(1) != Some(&name) {
        return Err(format!(
            "{origin}: the first line must be `// macro {name}` followed by the parameter names, found `{header}`"
        ));
    }
    let params: Vec<String> = words[2..].iter().map(|w| w.to_string()).collect();
    for p in &params {
        if !p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || p.starts_with(|c: char| c.is_ascii_digit())
        {
            return Err(format!("{origin}: parameter `{p}` is not a valid name"));
        }
    }
    let summary = lines
        .next()
        .and_then(|l| l.strip_prefix("//"))
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    Ok(MacroDef {
        name: name.to_string(),
        params,
        summary,
        origin,
        text,
        builtin,
    })
}

/// Every macro visible to a session: user folders first (in the order given,
/// then those of `MAGIC_MACROS`), then the built-ins; the first of a name wins.
pub fn load(user_dirs: &[PathBuf]) -> Result<Vec<MacroDef>, String> {
    let mut found: Vec<MacroDef> = Vec::new();
    for dir in user_dirs {
        let entries = std::fs::read_dir(dir)
            .map_err(|e| format!("cannot read macro folder '{}': {e}", dir.display()))?;
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "rhai"))
            .collect();
        paths.sort();
        for path in paths {
            let name = stem(&path);
            if found.iter().any(|m| m.name == name) {
                continue;
            }
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read macro '{}': {e}", path.display()))?;
            found.push(parse(&name, path.display().to_string(), text, false)?);
        }
    }
    for (name, text) in BUILTIN {
        if found.iter().any(|m| m.name == *name) {
            continue;
        }
        found.push(parse(
            name,
            format!("macros/{name}.rhai"),
            text.to_string(),
            true,
        )?);
    }
    Ok(found)
}

/// Macro folders from the environment variable.
pub fn env_dirs() -> Vec<PathBuf> {
    std::env::var_os(MACROS_ENV)
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        })
        .unwrap_or_default()
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}
