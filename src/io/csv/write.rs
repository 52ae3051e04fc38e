//! Writing CSV: numbers in Rust's shortest round-trip form, and a large
//! dump in blocks formatted by two threads, written in order.

use super::format::{csv_error, Table};
use crate::io::{atomic, IoError};
use std::path::Path;

/// Writes a table as CSV by atomic rename. Numbers are written in Rust's
/// shortest round-trip form (by [`push_f64`]), so reading them back gives the
/// same `f64`; they never need quoting, so rows are formatted directly into
/// one byte buffer (a 40-frame dump of a 2048-point trial is 80 000 numbers).
pub fn write_table(path: &Path, table: &Table) -> Result<(), IoError> {
    let mut header = ::csv::Writer::from_writer(Vec::new());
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
