//! ASCII number files (`limfr`, `acoeff`, `bcoeff`, `freq`): numbers separated
//! by white space, commas or newlines, as MAGIC's `read` accepted.

use super::{atomic, non_empty, parse_number, IoError};
use std::path::Path;

/// Reads every number in an ASCII file; refuses text and non-finite values.
pub fn read_numbers(path: &Path) -> Result<Vec<f64>, IoError> {
    read_numbers_capped(path, u64::MAX)
}

/// As [`read_numbers`], refusing unread a file longer than `max_bytes`.
pub fn read_numbers_capped(path: &Path, max_bytes: u64) -> Result<Vec<f64>, IoError> {
    let bytes = super::read_bounded(path, max_bytes)?;
    parse_numbers(path, &super::utf8_text(path, bytes)?)
}

/// Parses the numbers of an ASCII file's text; `path` names it in errors.
pub fn parse_numbers(path: &Path, text: &str) -> Result<Vec<f64>, IoError> {
    let mut values = Vec::new();
    for (index, line) in text.lines().enumerate() {
        for word in line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|w| !w.is_empty())
        {
            values.push(parse_number(path, index + 1, word)?);
        }
    }
    non_empty(path, values)
}

/// Writes numbers one per line, with full precision, by atomic rename.
pub fn write_numbers(path: &Path, values: &[f64]) -> Result<(), IoError> {
    let mut text = String::new();
    for v in values {
        text.push_str(&format!("{v:e}\n"));
    }
    atomic::write(path, text.as_bytes())
}
