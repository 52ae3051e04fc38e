//! ASCII number files (`limfr`, `acoeff`, `bcoeff`, `freq`): numbers separated
//! by white space, commas or newlines, as MAGIC's `read` accepted.

use super::{atomic, IoError};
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
            let value: f64 = word.parse().map_err(|_| IoError::NotANumber {
                path: path.to_path_buf(),
                line: index + 1,
                text: word.to_string(),
            })?;
            if !value.is_finite() {
                return Err(IoError::NotFinite {
                    path: path.to_path_buf(),
                    line: index + 1,
                    value,
                });
            }
            values.push(value);
        }
    }
    if values.is_empty() {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(values)
}

/// Writes numbers one per line, with full precision, by atomic rename.
pub fn write_numbers(path: &Path, values: &[f64]) -> Result<(), IoError> {
    let mut text = String::new();
    for v in values {
        text.push_str(&format!("{v:e}\n"));
    }
    atomic::write(path, text.as_bytes())
}
