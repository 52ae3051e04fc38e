//! ASCII number files (`limfr`, `acoeff`, `bcoeff`, `freq`): numbers separated
//! by white space, commas or newlines, as MAGIC's `read` accepted.

use super::{atomic, non_empty, parse_number, IoError};
use std::path::Path;

/// Reads every number in an ASCII file; refuses text and non-finite values.
pub fn read_numbers(path: &Path) -> Result<Vec<f64>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::read(path, e))?;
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
