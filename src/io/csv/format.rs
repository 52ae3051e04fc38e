//! What a CSV file is to magic: which column is wanted, how the text is
//! laid out, what a cell holds, and what a read returns (the types the
//! reader and the writer share).

use crate::io::IoError;
use std::path::Path;

/// Which column to read: by header name, or by 1-based number.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvColumn {
    Name(String),
    Number(usize),
}

impl std::fmt::Display for CsvColumn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CsvColumn::Name(name) => write!(f, "'{name}'"),
            CsvColumn::Number(n) => write!(f, "{n}"),
        }
    }
}

/// A table of numbers with a header row.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

pub(super) fn csv_error(path: &Path, message: impl Into<String>) -> IoError {
    IoError::Csv {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// How a CSV file's text is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CsvFormat {
    /// The field separator; `None`: detected from the header (see
    /// [`detect_delimiter`]).
    pub delimiter: Option<u8>,
    /// Numbers written with a decimal comma (`3,14`), as European loggers
    /// do; the separator must then be another character.
    pub decimal_comma: bool,
}

/// What a cell of a wanted column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellKind {
    /// A number (NaN and infinities refused).
    Number,
    /// An ISO 8601 date-time, read as seconds (see [`parse_iso8601`]).
    IsoTime,
}

/// The wanted columns of a CSV file, with where each data row came from.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvData {
    /// The header's names, in file order.
    pub header: Vec<String>,
    /// The separator used (given or detected).
    pub delimiter: u8,
    /// The file line (1-based, counting comment and blank lines) of the
    /// header.
    pub header_line: usize,
    /// One vector per wanted column, one value per data row. An
    /// [`CellKind::IsoTime`] column holds seconds after `time_origin`.
    pub columns: Vec<Vec<f64>>,
    /// The file line of each data row.
    pub lines: Vec<usize>,
    /// For an ISO time column: its seconds are counted from this instant,
    /// in seconds since 1970-01-01T00:00:00Z (the first stamp's whole
    /// second, so the times keep their nanoseconds); else 0.
    pub time_origin: f64,
}
