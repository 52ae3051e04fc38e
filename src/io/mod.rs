//! Reading and writing the files a trial folder holds: `.mg2` channel files
//! (2-byte integers), ASCII number files (`limfr`, `acoeff`, `freq`) and CSV.
//!
//! Rules kept here: every error names the file; outputs are written to a
//! temporary file in the same folder and renamed, so a failed write never
//! leaves a half-written file behind; inputs are only ever opened read-only.

pub mod ascii;
pub mod atomic;
pub mod csv;
pub mod mg2;

use std::path::{Path, PathBuf};

/// An I/O failure, always naming the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    #[error("cannot read '{path}': {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write '{path}': {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("'{path}' is {len} bytes long, not a whole number of 2-byte values")]
    OddLength { path: PathBuf, len: u64 },
    #[error("'{path}' is empty")]
    Empty { path: PathBuf },
    #[error("'{path}', line {line}: '{text}' is not a number")]
    NotANumber {
        path: PathBuf,
        line: usize,
        text: String,
    },
    #[error("'{path}', line {line}: value {value} is not finite")]
    NotFinite {
        path: PathBuf,
        line: usize,
        value: f64,
    },
    #[error("'{path}': {message}")]
    Csv { path: PathBuf, message: String },
}

/// Parses one number of a text file, refusing text, NaN and infinities.
pub(crate) fn parse_number(path: &Path, line: usize, text: &str) -> Result<f64, IoError> {
    let value: f64 = text.parse().map_err(|_| IoError::NotANumber {
        path: path.to_path_buf(),
        line,
        text: text.to_string(),
    })?;
    if !value.is_finite() {
        return Err(IoError::NotFinite {
            path: path.to_path_buf(),
            line,
            value,
        });
    }
    Ok(value)
}

/// Refuses a file that held no values.
pub(crate) fn non_empty(path: &Path, values: Vec<f64>) -> Result<Vec<f64>, IoError> {
    if values.is_empty() {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(values)
}

impl IoError {
    pub(crate) fn read(path: &Path, source: std::io::Error) -> Self {
        IoError::Read {
            path: path.to_path_buf(),
            source,
        }
    }
    pub(crate) fn write(path: &Path, source: std::io::Error) -> Self {
        IoError::Write {
            path: path.to_path_buf(),
            source,
        }
    }
}
