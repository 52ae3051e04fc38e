//! The names a classic file may give: identifiers, the Rhai words they may
//! not be, and the memo's constants that cannot be set.

use super::ast::{err, Pos, SyntaxError};

pub(super) fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic()
}

pub(super) fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Checks a name the user wrote (variable, parameter, macro).
pub(super) fn check_name(name: &str, what: &str, pos: Pos) -> Result<(), SyntaxError> {
    let mut chars = name.chars();
    let ok = chars.next().is_some_and(is_ident_start) && chars.all(is_ident_char);
    if !ok {
        return err(
            format!("`{name}` is not a valid {what} name (a letter, then letters, digits or _)"),
            pos,
        );
    }
    if RESERVED.contains(&name) {
        return err(
            format!("`{name}` cannot be a {what} name: it is a word of the Rhai language the macros run as"),
            pos,
        );
    }
    Ok(())
}

/// Refuses to set (or bind as a parameter or loop variable) one of the
/// memo's constants, `pie` and `g`: the macros read them, so a script's
/// `g = 100` would silently change every result after it.
pub fn check_settable(name: &str, pos: Pos) -> Result<(), SyntaxError> {
    let lower = name.to_ascii_lowercase();
    if crate::script::CONSTANTS.contains(&lower.as_str()) {
        return err(
            format!(
                "`{name}` is one of the memo's constants (pie = π, g = {} m/s²), which the macros read: it cannot be set; use another name",
                crate::script::G
            ),
            pos,
        );
    }
    Ok(())
}

/// Rhai keywords a variable may not be called.
pub(super) const RESERVED: &[&str] = &[
    "let",
    "const",
    "fn",
    "if",
    "else",
    "while",
    "loop",
    "for",
    "in",
    "do",
    "until",
    "break",
    "continue",
    "return",
    "throw",
    "try",
    "catch",
    "switch",
    "true",
    "false",
    "import",
    "export",
    "as",
    "private",
    "global",
    "this",
    "is",
    "print",
    "debug",
    "eval",
    "type_of",
    "Fn",
    "call",
    "curry",
    "is_def_var",
    "is_def_fn",
    "is_shared",
    "var",
    "static",
    "shared",
    "sync",
    "async",
    "await",
    "yield",
    "with",
    "new",
    "use",
    "go",
    "spawn",
    "thread",
    "goto",
    "exit",
    "match",
    "case",
    "public",
    "protected",
    "super",
    "module",
    "package",
    "default",
    "void",
    "null",
    "nil",
];
