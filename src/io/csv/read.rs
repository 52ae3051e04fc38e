//! Reading CSV text: lines counted with comments and blanks, fields split
//! with quotes, the separator found from the header, the wanted columns
//! checked cell by cell.

use super::format::{csv_error, CellKind, CsvColumn, CsvData, CsvFormat};
use super::iso8601::parse_iso8601;
use crate::io::{parse_number, IoError};
use std::path::Path;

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
    let bytes = crate::io::read_bounded(path, max_bytes)?;
    parse_column(path, &bytes, column)
}

/// Parses one column of CSV bytes with a header row (separator detected);
/// `path` names it in errors.
pub fn parse_column(path: &Path, bytes: &[u8], column: &CsvColumn) -> Result<Vec<f64>, IoError> {
    let data = parse_columns(
        path,
        bytes,
        &[(column.clone(), CellKind::Number)],
        CsvFormat::default(),
        &crate::budget::Budget::unlimited(),
    )?;
    Ok(data.columns.into_iter().next().expect("one column"))
}

/// Reads the wanted columns of a CSV file, refusing unread a file longer
/// than `max_bytes`.
pub fn read_columns_capped(
    path: &Path,
    wanted: &[(CsvColumn, CellKind)],
    format: CsvFormat,
    max_bytes: u64,
    budget: &crate::budget::Budget,
) -> Result<CsvData, IoError> {
    let bytes = crate::io::read_bounded(path, max_bytes)?;
    parse_columns(path, &bytes, wanted, format, budget)
}

/// The lines of a text with their 1-based file line numbers, the line end
/// (`\n` or `\r\n`) removed.
fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}

/// Whether a line holds no data: blank, or a `#` comment.
fn skipped(line: &str) -> bool {
    let t = line.trim_start();
    t.is_empty() || t.starts_with('#')
}

/// Splits one line into trimmed fields. Runs of spaces or tabs separate
/// fields when the separator is a space; otherwise a field may be quoted
/// (`"a;b"`, `""` for a quote inside).
fn split_fields(line: &str, delimiter: u8) -> Result<Vec<String>, String> {
    if delimiter == b' ' {
        return Ok(line.split_whitespace().map(str::to_string).collect());
    }
    let d = delimiter as char;
    let mut fields = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars
            .peek()
            .is_some_and(|c| *c == ' ' || (*c == '\t' && d != '\t'))
        {
            chars.next();
        }
        let mut field = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        field.push('"');
                    }
                    Some('"') => break,
                    Some(c) => field.push(c),
                    None => return Err("a quoted field is not closed on its line".into()),
                }
            }
            while chars.peek().is_some_and(|c| *c != d) {
                let c = chars.next().expect("peeked");
                if !c.is_whitespace() {
                    return Err(format!("'{c}' after a quoted field"));
                }
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c == d {
                    break;
                }
                field.push(c);
                chars.next();
            }
            let trimmed = field.trim_end().len();
            field.truncate(trimmed);
        }
        fields.push(field);
        match chars.next() {
            Some(_) => continue,
            None => return Ok(fields),
        }
    }
}

/// The separator of a CSV file from its header (and its first data row):
/// the most frequent of `,` `;` tab outside quotes in the header (in that
/// order on a tie); with none of them, runs of spaces when the header and
/// the first data row split into as many fields, more than one; else `,`
/// (a single column).
pub fn detect_delimiter(header: &str, first_row: Option<&str>) -> u8 {
    let mut counts = [0usize; 3];
    let mut quoted = false;
    for c in header.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => counts[0] += 1,
            ';' if !quoted => counts[1] += 1,
            '\t' if !quoted => counts[2] += 1,
            _ => {}
        }
    }
    let best = (0..3).max_by_key(|&i| (counts[i], 3 - i)).expect("three");
    if counts[best] > 0 {
        return [b',', b';', b'\t'][best];
    }
    let words = header.split_whitespace().count();
    if words > 1 && first_row.is_some_and(|r| r.split_whitespace().count() == words) {
        return b' ';
    }
    b','
}

fn delimiter_name(d: u8) -> String {
    match d {
        b'\t' => "tab".into(),
        b' ' => "spaces".into(),
        d => format!("'{}'", d as char),
    }
}

/// Parses the wanted columns of CSV bytes: the first line that is neither
/// blank nor a `#` comment is the header, every later such line a data
/// row with as many fields. Errors name the file line (comment and blank
/// lines counted) and the column.
pub fn parse_columns(
    path: &Path,
    bytes: &[u8],
    wanted: &[(CsvColumn, CellKind)],
    format: CsvFormat,
    budget: &crate::budget::Budget,
) -> Result<CsvData, IoError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        csv_error(
            path,
            format!("line {line} holds bytes that are not UTF-8 text"),
        )
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = numbered_lines(text).filter(|(_, l)| !skipped(l)).peekable();
    let Some((header_line, header_text)) = lines.next() else {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    };
    let delimiter = match format.delimiter {
        Some(d) => d,
        None => detect_delimiter(header_text, lines.peek().map(|(_, l)| *l)),
    };
    if format.decimal_comma && delimiter == b',' {
        return Err(csv_error(
            path,
            "numbers with a decimal comma need another field separator (';' or tab), but the \
             fields are separated by ','",
        ));
    }
    let at_line = |line: usize, m: String| csv_error(path, format!("line {line}: {m}"));
    let header = split_fields(header_text, delimiter).map_err(|m| at_line(header_line, m))?;
    let mut index = Vec::with_capacity(wanted.len());
    for (column, _) in wanted {
        let i = match column {
            CsvColumn::Name(name) => header.iter().position(|h| h == name).ok_or_else(|| {
                csv_error(
                    path,
                    format!(
                        "no column named '{}'; the header (line {header_line}, fields separated \
                         by {}) has: {}",
                        crate::io::quote(name),
                        delimiter_name(delimiter),
                        header
                            .iter()
                            .map(|h| crate::io::quote(h))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?,
            CsvColumn::Number(n) if *n >= 1 && *n <= header.len() => n - 1,
            CsvColumn::Number(n) => {
                return Err(csv_error(
                    path,
                    format!(
                        "column {n} does not exist: the file has {} columns (fields separated \
                         by {})",
                        header.len(),
                        delimiter_name(delimiter)
                    ),
                ))
            }
        };
        index.push(i);
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    let mut rows = Vec::new();
    let mut origin_ns: Option<i128> = None;
    for (k, (line, row)) in lines.enumerate() {
        if k % 4096 == 4095 {
            budget
                .check_time()
                .map_err(|e| csv_error(path, format!("line {line}: {e}")))?;
        }
        let fields = split_fields(row, delimiter).map_err(|m| at_line(line, m))?;
        if fields.len() != header.len() {
            return Err(at_line(
                line,
                format!(
                    "{} fields where the header (line {header_line}) has {} (fields separated \
                     by {})",
                    fields.len(),
                    header.len(),
                    delimiter_name(delimiter)
                ),
            ));
        }
        for (c, ((column, kind), &i)) in wanted.iter().zip(&index).enumerate() {
            let cell = fields[i].as_str();
            let value = match kind {
                CellKind::Number => number_cell(path, line, column, cell, format, delimiter)?,
                CellKind::IsoTime => {
                    let ns = parse_iso8601(cell).map_err(|m| {
                        at_line(
                            line,
                            format!("column {column}: '{}' {m}", crate::io::quote(cell)),
                        )
                    })?;
                    let origin =
                        *origin_ns.get_or_insert(ns.div_euclid(1_000_000_000) * 1_000_000_000);
                    (ns - origin) as f64 * 1e-9
                }
            };
            columns[c].push(value);
        }
        rows.push(line);
    }
    if rows.is_empty() {
        return Err(IoError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(CsvData {
        header,
        delimiter,
        header_line,
        columns,
        lines: rows,
        time_origin: origin_ns.map_or(0.0, |ns| (ns / 1_000_000_000) as f64),
    })
}

/// One number cell, its errors naming the line (and the decimal-comma
/// option when the cell holds a comma).
fn number_cell(
    path: &Path,
    line: usize,
    column: &CsvColumn,
    cell: &str,
    format: CsvFormat,
    delimiter: u8,
) -> Result<f64, IoError> {
    if format.decimal_comma {
        if cell.contains('.') {
            return Err(csv_error(
                path,
                format!(
                    "line {line}, column {column}: '{}' has a decimal point, but the numbers \
                     were said to use a decimal comma",
                    crate::io::quote(cell)
                ),
            ));
        }
        return parse_number(path, line, &cell.replace(',', "."));
    }
    if delimiter != b',' && cell.contains(',') && cell.replace(',', ".").parse::<f64>().is_ok() {
        return Err(csv_error(
            path,
            format!(
                "line {line}, column {column}: '{}' is not a number; numbers written with a \
                 decimal comma need the option decimal: \",\"",
                crate::io::quote(cell)
            ),
        ));
    }
    parse_number(path, line, cell)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_separator_is_found_from_the_header_and_lines_count_comments() {
        assert_eq!(detect_delimiter("t;gx;gy", Some("0;1;2")), b';');
        assert_eq!(detect_delimiter("t\tgx", None), b'\t');
        assert_eq!(detect_delimiter("\"a,b\";c;d", None), b';');
        assert_eq!(detect_delimiter("t gx  gy", Some("0 1 2")), b' ');
        // A one-column header with a space in its name is one column.
        assert_eq!(detect_delimiter("yaw rate", Some("1.5")), b',');
        let path = Path::new("log.csv");
        let text = b"# logger\n\n\"t\";\"gx\"\n# note\n0;1\n\n0.5;2\n";
        let data = parse_columns(
            path,
            text,
            &[(CsvColumn::Name("gx".into()), CellKind::Number)],
            CsvFormat::default(),
            &crate::budget::Budget::unlimited(),
        )
        .unwrap();
        assert_eq!(data.delimiter, b';');
        assert_eq!(data.header_line, 3);
        assert_eq!(data.lines, [5, 7]);
        assert_eq!(data.columns, [vec![1.0, 2.0]]);
        let bad = b"# c\nt,gx\n\n0,1\n1,2,3\n";
        let e = parse_column(path, bad, &CsvColumn::Number(2)).unwrap_err();
        assert!(
            e.to_string()
                .contains("line 5: 3 fields where the header (line 2) has 2"),
            "{e}"
        );
        let e = parse_column(path, b"t;gx\n0;1,5\n", &CsvColumn::Number(2)).unwrap_err();
        assert!(e.to_string().contains("decimal: \",\""), "{e}");
    }
}
