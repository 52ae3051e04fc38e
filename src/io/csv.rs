//! CSV files for modern loggers and for dumps: one header row, numbers only.

use super::{atomic, parse_number, IoError};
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
    let bytes = super::read_bounded(path, max_bytes)?;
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
                        super::quote(name),
                        delimiter_name(delimiter),
                        header
                            .iter()
                            .map(|h| super::quote(h))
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
                            format!("column {column}: '{}' {m}", super::quote(cell)),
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
                    super::quote(cell)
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
                super::quote(cell)
            ),
        ));
    }
    parse_number(path, line, cell)
}

/// An ISO 8601 date-time, `YYYY-MM-DDTHH:MM:SS[.fraction][Z|±HH:MM|±HHMM]`
/// (a space may stand for the `T`), as nanoseconds since
/// 1970-01-01T00:00:00Z; without a zone it is taken as UTC. Leap seconds
/// (`:60`) are refused.
pub fn parse_iso8601(text: &str) -> Result<i128, String> {
    let bad = |why: &str| Err(format!("is not an ISO 8601 date-time ({why})"));
    let b = text.as_bytes();
    let digits = |from: usize, n: usize| -> Option<i64> {
        let s = b.get(from..from + n)?;
        s.iter()
            .all(u8::is_ascii_digit)
            .then(|| s.iter().fold(0i64, |v, &d| v * 10 + i64::from(d - b'0')))
    };
    if b.len() < 19 {
        return bad("YYYY-MM-DDTHH:MM:SS expected");
    }
    let (Some(year), Some(month), Some(day)) = (digits(0, 4), digits(5, 2), digits(8, 2)) else {
        return bad("the date is not YYYY-MM-DD");
    };
    if b[4] != b'-' || b[7] != b'-' || !(b[10] == b'T' || b[10] == b't' || b[10] == b' ') {
        return bad("the date is not YYYY-MM-DD followed by T");
    }
    let (Some(hour), Some(minute), Some(second)) = (digits(11, 2), digits(14, 2), digits(17, 2))
    else {
        return bad("the time is not HH:MM:SS");
    };
    if b[13] != b':' || b[16] != b':' {
        return bad("the time is not HH:MM:SS");
    }
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let days_in = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if !(1..=12).contains(&month) || day < 1 || day > days_in[month as usize - 1] {
        return bad("no such day");
    }
    if hour > 23 || minute > 59 || second > 59 {
        return bad("no such time of day");
    }
    let mut i = 19;
    let mut nanos: i128 = 0;
    if i < b.len() && (b[i] == b'.' || b[i] == b',') {
        i += 1;
        let start = i;
        let mut scale: i128 = 100_000_000;
        while i < b.len() && b[i].is_ascii_digit() {
            nanos += i128::from(b[i] - b'0') * scale;
            scale /= 10;
            i += 1;
        }
        if i == start {
            return bad("no digits after the decimal sign");
        }
    }
    let offset_s: i64 = match &b[i..] {
        [] | [b'Z'] | [b'z'] => 0,
        [sign @ (b'+' | b'-'), rest @ ..] => {
            let (h, m) = match rest {
                [h1, h2, b':', m1, m2] | [h1, h2, m1, m2] => ([*h1, *h2], [*m1, *m2]),
                [h1, h2] => ([*h1, *h2], [b'0', b'0']),
                _ => return bad("the zone is not ±HH:MM"),
            };
            if !h.iter().chain(&m).all(u8::is_ascii_digit) {
                return bad("the zone is not ±HH:MM");
            }
            let v = i64::from(h[0] - b'0') * 36_000
                + i64::from(h[1] - b'0') * 3600
                + i64::from(m[0] - b'0') * 600
                + i64::from(m[1] - b'0') * 60;
            if *sign == b'+' {
                v
            } else {
                -v
            }
        }
        _ => return bad("unexpected text after the time"),
    };
    // Days from 1970-01-01 in the proleptic Gregorian calendar (H. Hinnant's
    // days_from_civil).
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let seconds = days * 86_400 + hour * 3600 + minute * 60 + second - offset_s;
    Ok(i128::from(seconds) * 1_000_000_000 + nanos)
}

/// Writes a table as CSV by atomic rename. Numbers are written in Rust's
/// shortest round-trip form (by [`push_f64`]), so reading them back gives the
/// same `f64`; they never need quoting, so rows are formatted directly into
/// one byte buffer (a 40-frame dump of a 2048-point trial is 80 000 numbers).
pub fn write_table(path: &Path, table: &Table) -> Result<(), IoError> {
    let mut header = csv::Writer::from_writer(Vec::new());
    header
        .write_record(&table.header)
        .map_err(|e| csv_error(path, e.to_string()))?;
    let mut text = header
        .into_inner()
        .map_err(|e| csv_error(path, e.to_string()))?;
    text.reserve(table.rows.len() * table.header.len() * 20);
    for row in &table.rows {
        for (i, &v) in row.iter().enumerate() {
            if i > 0 {
                text.push(b',');
            }
            push_f64(&mut text, v);
        }
        text.push(b'\n');
    }
    atomic::write(path, &text)
}

/// Appends `v` exactly as `format!("{v}")` writes it (Rust's shortest
/// round-trip digits, never an exponent: `1e300` is a 1 and 300 zeros,
/// `1.0` is `1`, `-0.0` is `-0`), at the speed of zmij: the digits come from
/// zmij's shortest round-trip conversion, and only its layout (`1.0`,
/// `1e-7`) is changed to Display's. NaN and infinities as Display writes
/// them too (the frames never hold them).
pub fn push_f64(out: &mut Vec<u8>, v: f64) {
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(v).as_bytes();
    // zmij writes the plain form when the leading digit's power of ten is
    // -5 to 15, so always for 1e-4 <= |v| < 1e15 (most values): there only
    // the ".0" of a whole number differs from Display, and no exponent
    // needs looking for (the scan for one took as long as the layout).
    let plain = (1e-4..1e15).contains(&v.abs());
    // An exponent is `e`, a sign for negative ones, and 1 to 3 digits: its
    // `e` is among the last five bytes.
    let tail = text.len().saturating_sub(5);
    let exponent = if plain {
        None
    } else {
        text[tail..]
            .iter()
            .position(|&b| b == b'e')
            .map(|i| tail + i)
    };
    let Some(e) = exponent else {
        // Plain form: only the ".0" of a whole number differs.
        let text = match text {
            [whole @ .., b'.', b'0'] => whole,
            _ => text,
        };
        out.extend_from_slice(text);
        return;
    };
    // Scientific form `[-]d[.ddd]e[-]k`: lay the digits out plainly.
    let (mantissa, exponent) = (&text[..e], &text[e + 1..]);
    let (negative, mantissa) = match mantissa.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, mantissa),
    };
    let (exp_negative, exp_digits) = match exponent.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, exponent),
    };
    let k = exp_digits
        .iter()
        .fold(0i64, |k, &d| k * 10 + i64::from(d - b'0'));
    let k = if exp_negative { -k } else { k };
    let mut digits = [0u8; 24];
    let mut n = 0;
    for &d in mantissa.iter().filter(|&&d| d != b'.') {
        digits[n] = d;
        n += 1;
    }
    // zmij writes no trailing zeros in the mantissa of the scientific form,
    // but be safe: Display never shows them after a point.
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    let digits = &digits[..n];
    if negative {
        out.push(b'-');
    }
    // The decimal point sits after `point` digits.
    let point = 1 + k;
    if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-point) as usize, b'0');
        out.extend_from_slice(digits);
    } else if point as usize >= digits.len() {
        out.extend_from_slice(digits);
        out.resize(out.len() + point as usize - digits.len(), b'0');
    } else {
        let (whole, fraction) = digits.split_at(point as usize);
        out.extend_from_slice(whole);
        out.push(b'.');
        out.extend_from_slice(fraction);
    }
}

/// Appends a header or text field as RFC 4180 wants it: bare when it holds
/// no comma, quote, line break or edge space; else quoted, with each `"`
/// doubled. A unit such as `a,b` then stays one field for every reader.
pub fn push_field(out: &mut Vec<u8>, text: &str) {
    let needs_quotes = text
        .bytes()
        .any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r'))
        || text.starts_with(' ')
        || text.ends_with(' ');
    if !needs_quotes {
        out.extend_from_slice(text.as_bytes());
        return;
    }
    out.push(b'"');
    for b in text.bytes() {
        if b == b'"' {
            out.push(b'"');
        }
        out.push(b);
    }
    out.push(b'"');
}

/// Appends a whole number in decimal.
pub fn push_usize(out: &mut Vec<u8>, mut n: usize) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// Rows of a dump per block handed between the two formatting threads:
/// about 64 kB of text for the 40-frame dump of a trial (19 bytes a value).
pub const DUMP_BLOCK_BYTES: usize = 1 << 16;

/// Below this many values a dump is formatted on the calling thread alone:
/// a thread's start (tens of microseconds) would cost more than it saves.
pub const PARALLEL_MIN_VALUES: usize = 16_384;

/// Blocks either thread may hold formatted ahead of the writer: the memory
/// of a dump of any size stays a few hundred kB.
const AHEAD: usize = 8;

/// Writes `blocks` blocks of text to `w` in order, block `b` made by
/// `format(b, buffer)` into an empty buffer. With `parallel`, a second
/// thread takes blocks from the same counter as this one, which writes every
/// block in order, formatting the next unclaimed one itself whenever the
/// one it must write next is not ready: the bytes are the same as one
/// thread's (each block is formatted alone, the blocks are written in
/// order), the shortest round-trip conversion of 86 000 values (the watson
/// dump) is shared between two cores when a second one is free, and when it
/// is not (a busy machine) this thread does nearly all the work instead of
/// waiting for a helper that is not running. Neither thread holds more than
/// [`AHEAD`] blocks beyond the writer. The first error (a failed write, or
/// `format`'s, e.g. the budget's time limit) stops both threads.
pub fn write_blocks(
    w: &mut dyn std::io::Write,
    blocks: usize,
    parallel: bool,
    format: &(dyn Fn(usize, &mut Vec<u8>) -> std::io::Result<()> + Sync),
) -> std::io::Result<()> {
    use std::collections::BTreeMap;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
    let new_buffer = || Vec::with_capacity(DUMP_BLOCK_BYTES + 4096);
    if !parallel || blocks < 2 {
        let mut mine = new_buffer();
        for b in 0..blocks {
            mine.clear();
            format(b, &mut mine)?;
            w.write_all(&mine)?;
        }
        return Ok(());
    }
    let next = AtomicUsize::new(0);
    let written = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let (to_writer, from_helper) = std::sync::mpsc::channel();
        let (next, written, stop) = (&next, &written, &stop);
        let helper = scope.spawn(move || loop {
            // Too far ahead of the writer (this thread ran while it did
            // not): leave the rest to the writer rather than hold more.
            if stop.load(Relaxed) || next.load(Relaxed) >= written.load(Relaxed) + AHEAD {
                return;
            }
            let b = next.fetch_add(1, Relaxed);
            if b >= blocks {
                return;
            }
            let mut buf = new_buffer();
            let made = format(b, &mut buf).map(|()| buf);
            let failed = made.is_err();
            if to_writer.send((b, made)).is_err() || failed {
                return;
            }
        });
        let mut ready: BTreeMap<usize, Vec<u8>> = BTreeMap::new();
        let mut result = Ok(());
        let mut helper_done = false;
        let take = |made: std::io::Result<Vec<u8>>, b: usize, ready: &mut BTreeMap<_, _>| {
            made.map(|buf| {
                ready.insert(b, buf);
            })
        };
        let mut to_write = 0;
        'write: while to_write < blocks {
            while let Ok((b, made)) = from_helper.try_recv() {
                if let Err(e) = take(made, b, &mut ready) {
                    result = Err(e);
                    break 'write;
                }
            }
            if let Some(buf) = ready.remove(&to_write) {
                if let Err(e) = w.write_all(&buf) {
                    result = Err(e);
                    break;
                }
                to_write += 1;
                written.store(to_write, Relaxed);
                continue;
            }
            // The next block is not ready: format an unclaimed one here,
            // unless this thread is already far enough ahead; else the
            // helper holds it, and this thread waits for it.
            if ready.len() < AHEAD {
                let b = next.fetch_add(1, Relaxed);
                if b < blocks {
                    let mut buf = new_buffer();
                    if let Err(e) = take(format(b, &mut buf).map(|()| buf), b, &mut ready) {
                        result = Err(e);
                        break;
                    }
                    continue;
                }
            }
            if helper_done {
                // Unreachable: a block neither thread made. Said, not hung.
                result = Err(std::io::Error::other("a dump block was lost"));
                break;
            }
            match from_helper.recv() {
                Ok((b, made)) => {
                    if let Err(e) = take(made, b, &mut ready) {
                        result = Err(e);
                        break;
                    }
                }
                // The helper ended: every block it claimed was sent, or it
                // panicked (joined below).
                Err(_) => helper_done = true,
            }
        }
        stop.store(true, Relaxed);
        drop(from_helper);
        if let Err(panic) = helper.join() {
            std::panic::resume_unwind(panic);
        }
        result
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shown(v: f64) -> String {
        let mut out = Vec::new();
        push_f64(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    /// Every value reads back to the same bits, and is written as Display
    /// writes it, but for exact ties (the value lies just halfway between two
    /// shortest decimals, both of which read back to it, as 1658206780088562.25):
    /// Display rounds those half up, zmij (as Ryu and Python) half to even.
    /// Returns whether the value was such a tie.
    fn check(v: f64) -> bool {
        let text = shown(v);
        let back: f64 = text.parse().unwrap();
        assert_eq!(back.to_bits(), v.to_bits(), "{text} read back");
        let display = format!("{v}");
        if text == display {
            return false;
        }
        let (t, d) = (text.as_bytes(), display.as_bytes());
        let last = t.iter().rposition(|b| b.is_ascii_digit()).unwrap();
        let differs: Vec<usize> = (0..t.len().min(d.len()))
            .filter(|&i| t[i] != d[i])
            .collect();
        assert!(
            t.len() == d.len() && differs == [last] && t[last] + 1 == d[last],
            "form of {v:e} ({:#x}): {} characters, Display {}",
            v.to_bits(),
            text.len(),
            display.len()
        );
        true
    }

    #[test]
    fn floats_are_written_as_display_writes_them_and_read_back_bit_identically() {
        let tricky = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1 + 0.2,
            0.1,
            1e300,
            -1e300,
            1e-300,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0, // subnormal
            5e-324,                  // the smallest subnormal
            -5e-324,
            2.2250738585072004e-308,
            1e15,
            1e16,
            1e17,
            123456789012345680.0,
            1e-5,
            1e-7,
            1e23,
            0.3,
            2.0f64.powi(53),
            2.0f64.powi(-1074),
            std::f64::consts::PI,
            9.8062,
            -2.5e-10,
            100.0,
            4092.0,
            1.5e-3,
            // Either side of the plain-form fast path's bounds.
            1e-4,
            -1e-4,
            9.999999999999999e-5,
            0.00010000000000000002,
            f64::from_bits(1e-5f64.to_bits() + 1),
            9.999999999999999e-6,
            999999999999999.9,
            -999999999999999.9,
            1e15 + 1.0,
            9999999999999998.0,
        ];
        for v in tricky {
            assert!(!check(v), "{v}");
        }
        // Random bit patterns cover every exponent; numbers from arithmetic
        // like the frames' cover the common lengths.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut ties = 0;
        for i in 0..200_000u64 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() {
                ties += usize::from(check(v));
            }
            ties += usize::from(check((i as f64) * 0.001 - 37.5));
            ties += usize::from(check((i as f64).sqrt() * 1e-9));
        }
        // Ties are rare (0x43179085685d83c9, exactly 1658206780088562.25,
        // is one: Display writes ...562.3, zmij ...562.2).
        assert!(
            ties < 600,
            "{ties} of 600 000 values written unlike Display"
        );
        assert!(check(f64::from_bits(0x4317_9085_685d_83c9)));
        assert_eq!(shown(-0.0 + 0.0), "0");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::NEG_INFINITY), "-inf");
    }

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

    #[test]
    fn iso_8601_date_times() {
        assert_eq!(parse_iso8601("1970-01-01T00:00:00Z").unwrap(), 0);
        assert_eq!(
            parse_iso8601("1969-12-31T23:59:59.25").unwrap(),
            -750_000_000
        );
        // 2024-02-29T12:00:00+02:00 is 10:00 UTC: 1709200800 s.
        assert_eq!(
            parse_iso8601("2024-02-29T12:00:00+02:00").unwrap(),
            1_709_200_800 * 1_000_000_000
        );
        assert_eq!(
            parse_iso8601("2024-02-29T12:00:00.000000001Z").unwrap() % 10,
            1
        );
        for bad in [
            "2024-13-01T00:00:00",
            "2024-01-01",
            "2024-01-01T24:00:00",
            "2024-01-01T00:00:00 UTC",
        ] {
            assert!(parse_iso8601(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn whole_numbers() {
        for n in [0usize, 7, 10, 99, 100, 2048, usize::MAX] {
            let mut out = Vec::new();
            push_usize(&mut out, n);
            assert_eq!(String::from_utf8(out).unwrap(), n.to_string());
        }
    }

    /// Block `b` of a table: rows of values that differ in every block.
    fn block_text(b: usize, buf: &mut Vec<u8>) -> std::io::Result<()> {
        for row in 0..37 {
            push_usize(buf, b * 37 + row);
            for c in 0..5 {
                buf.push(b',');
                push_f64(buf, (b * 37 + row) as f64 / (c as f64 + 3.0));
            }
            buf.push(b'\n');
        }
        Ok(())
    }

    #[test]
    fn two_threads_write_the_same_bytes_as_one() {
        for blocks in [0, 1, 2, 3, 10, 11] {
            let mut one = Vec::new();
            write_blocks(&mut one, blocks, false, &block_text).unwrap();
            let mut two = Vec::new();
            write_blocks(&mut two, blocks, true, &block_text).unwrap();
            assert_eq!(one, two, "{blocks} blocks");
            // Every row once, in order.
            let firsts: Vec<usize> = String::from_utf8(two)
                .unwrap()
                .lines()
                .map(|l| l.split(',').next().unwrap().parse().unwrap())
                .collect();
            assert_eq!(firsts, (0..blocks * 37).collect::<Vec<_>>());
        }
    }

    #[test]
    fn a_failed_block_on_either_thread_stops_the_write() {
        for bad in [4, 5] {
            let fail = |b: usize, buf: &mut Vec<u8>| {
                if b == bad {
                    return Err(std::io::Error::other(format!("block {b} failed")));
                }
                block_text(b, buf)
            };
            let mut out = Vec::new();
            let e = write_blocks(&mut out, 40, true, &fail).unwrap_err();
            assert_eq!(e.to_string(), format!("block {bad} failed"));
            // Only whole blocks before the failed one were written, in order
            // (a failure seen early may stop the writer before all of them).
            let mut before = Vec::new();
            write_blocks(&mut before, bad, false, &block_text).unwrap();
            assert!(
                before.starts_with(&out) && (out.is_empty() || out.ends_with(b"\n")),
                "{bad}"
            );
        }
    }

    /// A writer that refuses its third write.
    struct FailingWriter(usize);
    impl std::io::Write for FailingWriter {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0 += 1;
            if self.0 == 3 {
                return Err(std::io::Error::other("disk full"));
            }
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_failed_write_stops_the_helper_too() {
        let e = write_blocks(&mut FailingWriter(0), 1000, true, &block_text).unwrap_err();
        assert_eq!(e.to_string(), "disk full");
    }
}
