//! The macro folders read and made Rhai, for a session.
//!
//! The classic reader (`crate::classic`) turns `.mac` text into Rhai and
//! reads no files; the Rhai layer (`crate::script`) takes macros already in
//! Rhai and knows nothing of the classic syntax. This module sits above
//! both: it reads each macro folder (through the bounded reader
//! `script::macros::read_macro_text`), translates its `.mac` files with the
//! classic reader once every macro's name is known, and hands the result to
//! the session. `Session::new` is defined here for that reason.

use crate::classic;
use crate::script::macros::{self, MacroDef, MacroError};
use crate::script::{ScriptError, Session, SessionOptions};
use std::path::{Path, PathBuf};

impl Session {
    /// Builds the engine, registers the commands, loads and compiles the
    /// macros: the options' folders first (in order), then those of
    /// `MAGIC_MACROS`, then the built-ins.
    pub fn new(options: SessionOptions) -> Result<Session, ScriptError> {
        // The limits are refused before any folder is read, as they always were.
        Session::check_limits(&options.limits)?;
        let dirs = session_dirs(&options);
        let defs = load(&dirs).map_err(ScriptError::plain)?;
        Session::with_macros(options, &dirs, defs)
    }
}

/// The macro folders a session of `options` reads: its own, then those of
/// `MAGIC_MACROS`.
pub fn session_dirs(options: &SessionOptions) -> Vec<PathBuf> {
    let mut dirs = options.macro_dirs.clone();
    dirs.extend(macros::env_dirs());
    dirs
}

/// Every macro visible to a session: user folders first (in the order given,
/// then those of `MAGIC_MACROS`), then the built-ins; the first of a name wins.
pub fn load(user_dirs: &[PathBuf]) -> Result<Vec<MacroDef>, MacroError> {
    let mut found: Vec<MacroDef> = Vec::new();
    // Classic files: label, text, parsed file, (macro index, index in found).
    type Pending = (String, String, classic::ClassicFile, Vec<(usize, usize)>);
    let mut classic: Vec<Pending> = Vec::new();
    for dir in user_dirs {
        let entries = std::fs::read_dir(dir).map_err(|source| MacroError::Folder {
            dir: dir.clone(),
            source,
        })?;
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "rhai") || classic::is_classic_path(p))
            .collect();
        paths.sort();
        for path in paths {
            if classic::is_classic_path(&path) {
                // MAGIC line syntax: any number of macros a file, translated
                // below, once every macro's name is known.
                let text = macros::read_macro_text(&path).map_err(MacroError::File)?;
                let label = path.display().to_string();
                let Some(file) = classic::parse_macro_file(&label, &text)
                    .map_err(|e| MacroError::Translation(strip_error(e.rendered)))?
                else {
                    continue;
                };
                let mut wanted = Vec::new();
                for (i, m) in file.macros.iter().enumerate() {
                    if found.iter().any(|d| d.name == m.name) {
                        continue;
                    }
                    wanted.push((i, found.len()));
                    found.push(MacroDef {
                        name: m.name.clone(),
                        params: m.params.clone(),
                        summary: m.summary.clone(),
                        origin: format!("{label} (macro {})", m.name),
                        text: String::new(),
                        builtin: false,
                    });
                }
                classic.push((label, text, file, wanted));
                continue;
            }
            let name = stem(&path);
            if found.iter().any(|m| m.name == name) {
                continue;
            }
            let text = macros::read_macro_text(&path).map_err(MacroError::File)?;
            found.push(macros::parse(
                &name,
                path.display().to_string(),
                text,
                false,
            )?);
        }
    }
    macros::add_builtins(&mut found)?;
    // A classic macro's text is not translated yet: its signature (the
    // variables it may create) comes from its lines. The signatures serve
    // only that translation: without classic macros (every start with the
    // built-ins alone) scanning every macro's text for them was 16 % of a
    // watson run's instructions, for nothing.
    if !classic.is_empty() {
        let mut raw: Vec<_> = found.iter().map(classic::raw_signature_of_def).collect();
        for (_, _, file, wanted) in &classic {
            for &(i, at) in wanted {
                raw[at] = classic::raw_signature_of_macro(&file.macros[i]);
            }
        }
        let known = classic::close_signatures(raw);
        for (label, text, file, wanted) in classic {
            for (i, at) in wanted {
                found[at].text =
                    classic::macro_runtime_text(&file.macros[i], &label, &text, &known)
                        .map_err(|e| MacroError::Translation(strip_error(e.rendered)))?;
            }
        }
    }
    macros::check_names_are_not_variables(&found)?;
    Ok(found)
}

/// A rendered error without its leading `error: `, which the caller adds.
fn strip_error(rendered: String) -> String {
    rendered
        .strip_prefix("error: ")
        .map(str::to_string)
        .unwrap_or(rendered)
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_user_macro_named_like_a_builtin_variable_is_refused() {
        let dir = std::env::temp_dir().join(format!("magic-macro-clash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        crate::io::atomic::write(
            &dir.join("thetafr.rhai"),
            "// macro thetafr\n// Clashes.\nlet q = 1;\n".as_bytes(),
        )
        .unwrap();
        let err = load(std::slice::from_ref(&dir)).unwrap_err();
        assert!(
            matches!(&err, MacroError::NameIsAVariable { user, .. } if user == "fseries"),
            "{err:?}"
        );
        let err = err.to_string();
        assert!(err.contains("a macro cannot be named `thetafr`"), "{err}");
        assert!(
            err.contains("macro `fseries` uses `thetafr` as a variable (macros/fseries.rhai:"),
            "{err}"
        );
        // The built-ins alone are consistent.
        assert!(load(&[]).is_ok());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
