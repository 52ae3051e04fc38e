//! CSV files for modern loggers and for dumps: one header row, numbers only.

use super::{atomic, non_empty, parse_number, IoError};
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

fn csv_error(path: &Path, message: impl Into<String>) -> IoError {
    IoError::Csv {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Reads one column of a CSV file with a header row. Empty cells, text,
/// NaN and infinities are errors naming the line.
pub fn read_column(path: &Path, column: &CsvColumn) -> Result<Vec<f64>, IoError> {
    read_column_capped(path, column, u64::MAX)
}

/// As [`read_column`], refusing unread a file longer than `max_bytes`.
pub fn read_column_capped(
    path: &Path,
    column: &CsvColumn,
    max_bytes: u64,
) -> Result<Vec<f64>, IoError> {
    let bytes = super::read_bounded(path, max_bytes)?;
    parse_column(path, &bytes, column)
}

/// Parses one column of CSV bytes with a header row; `path` names it in
/// errors.
pub fn parse_column(path: &Path, bytes: &[u8], column: &CsvColumn) -> Result<Vec<f64>, IoError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes);
    let header = reader
        .headers()
        .map_err(|e| csv_error(path, e.to_string()))?
        .clone();
    let index = match column {
        CsvColumn::Name(name) => header.iter().position(|h| h == name).ok_or_else(|| {
            csv_error(
                path,
                format!(
                    "no column named '{name}'; the header has: {}",
                    header.iter().collect::<Vec<_>>().join(", ")
                ),
            )
        })?,
        CsvColumn::Number(n) if *n >= 1 && *n <= header.len() => n - 1,
        CsvColumn::Number(n) => {
            return Err(csv_error(
                path,
                format!(
                    "column {n} does not exist: the file has {} columns",
                    header.len()
                ),
            ))
        }
    };
    let mut values = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| csv_error(path, format!("line {line}: {e}")))?;
        let cell = record
            .get(index)
            .ok_or_else(|| csv_error(path, format!("line {line} has no column {column}")))?;
        values.push(parse_number(path, line, cell)?);
    }
    non_empty(path, values)
}

/// Writes a table as CSV by atomic rename. Numbers are written in Rust's
/// shortest round-trip form, so reading them back gives the same `f64`; they
/// never need quoting, so rows are formatted directly (a 40-frame dump of a
/// 2048-point trial is 80 000 numbers).
pub fn write_table(path: &Path, table: &Table) -> Result<(), IoError> {
    use std::fmt::Write as _;
    let mut header = csv::Writer::from_writer(Vec::new());
    header
        .write_record(&table.header)
        .map_err(|e| csv_error(path, e.to_string()))?;
    let header = header
        .into_inner()
        .map_err(|e| csv_error(path, e.to_string()))?;
    let mut text = String::from_utf8(header).map_err(|e| csv_error(path, e.to_string()))?;
    text.reserve(table.rows.len() * table.header.len() * 20);
    for row in &table.rows {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            let _ = write!(text, "{v}");
        }
        text.push('\n');
    }
    atomic::write(path, text.as_bytes())
}
