//! NumPy `.npy` files of one array: written as format 1.0, little-endian
//! float64, one dimension (`np.load` gives the frame back); read from
//! format 1.0, 2.0 or 3.0 with any integer or float dtype of either byte
//! order, in one dimension or with every other dimension 1. Errors name the
//! file and say what is wrong with it.

use super::{atomic, read_bounded, IoError};
use std::path::Path;

const MAGIC: &[u8] = b"\x93NUMPY";

/// The bytes of a `.npy` 1.0 file holding `values` as `<f8`, shape `(n,)`.
pub fn to_bytes(values: &[f64]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({},), }}",
        values.len()
    );
    // Magic (6) + version (2) + length (2) + header, padded with spaces and
    // ended by a newline so the data start on a multiple of 64 bytes.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * values.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// Writes `values` as a `.npy` file, atomically.
pub fn write(path: &Path, values: &[f64]) -> Result<(), IoError> {
    atomic::write(path, &to_bytes(values))
}

fn bad(path: &Path, message: String) -> IoError {
    IoError::read(
        path,
        std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    )
}

/// Reads a `.npy` file of at most `max_values` values as `f64`.
pub fn read(path: &Path, max_values: u64) -> Result<Vec<f64>, IoError> {
    // Header (at most 64 KiB for format 1.0, more is refused) and data.
    let max_bytes = 65_536u64.saturating_add(max_values.saturating_mul(8));
    let bytes = read_bounded(path, max_bytes).map_err(|e| match e {
        IoError::TooLarge { found, .. } => IoError::TooLarge {
            path: path.to_path_buf(),
            found: found.saturating_sub(128) / 8,
            limit: max_values,
            unit: "values",
        },
        other => other,
    })?;
    parse(path, &bytes, max_values)
}

/// Parses the bytes of a `.npy` file (see [`read`]).
pub fn parse(path: &Path, bytes: &[u8], max_values: u64) -> Result<Vec<f64>, IoError> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err(bad(
            path,
            "not a NumPy .npy file (it does not start with \\x93NUMPY)".into(),
        ));
    }
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => {
            return Err(bad(
                path,
                format!(".npy format version {v} is not one of 1, 2, 3"),
            ))
        }
    };
    let data_start = start + header_len;
    if bytes.len() < data_start {
        return Err(bad(path, "the .npy header is cut short".into()));
    }
    let header = std::str::from_utf8(&bytes[start..data_start])
        .map_err(|_| bad(path, "the .npy header is not text".into()))?;
    let descr = quoted_value(header, "descr")
        .ok_or_else(|| bad(path, "the .npy header has no 'descr'".into()))?;
    let fortran = header
        .split("'fortran_order':")
        .nth(1)
        .map(|s| s.trim_start().starts_with("True"))
        .unwrap_or(false);
    let shape = shape(header).ok_or_else(|| bad(path, "the .npy header has no 'shape'".into()))?;
    let count = shape.iter().try_fold(1u64, |acc, &d| acc.checked_mul(d));
    let count = count.ok_or_else(|| bad(path, "the .npy shape overflows".into()))?;
    if shape.iter().filter(|&&d| d != 1).count() > 1 {
        return Err(bad(
            path,
            format!("the array has shape {shape:?}: a frame needs one dimension"),
        ));
    }
    let _ = fortran; // one dimension: the order does not matter
    if count > max_values {
        return Err(IoError::TooLarge {
            path: path.to_path_buf(),
            found: count,
            limit: max_values,
            unit: "values",
        });
    }
    let (order, kind, size) = dtype(&descr).ok_or_else(|| {
        bad(
            path,
            format!("dtype '{descr}' is not a number type (use float64, float32 or an integer)"),
        )
    })?;
    let data = &bytes[data_start..];
    let need = count as usize * size;
    if data.len() != need {
        return Err(bad(
            path,
            format!(
                "the header promises {count} values of {size} bytes ({need} bytes) but the file holds {}",
                data.len()
            ),
        ));
    }
    let little = order != '>';
    Ok(data
        .chunks_exact(size)
        .map(|c| {
            let mut b = [0u8; 8];
            b[..size].copy_from_slice(c);
            if !little {
                b[..size].reverse();
            }
            match (kind, size) {
                ('f', 8) => f64::from_le_bytes(b),
                ('f', 4) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                ('i', 1) => b[0] as i8 as f64,
                ('i', 2) => i16::from_le_bytes([b[0], b[1]]) as f64,
                ('i', 4) => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                ('i', 8) => i64::from_le_bytes(b) as f64,
                ('u', 1) => b[0] as f64,
                ('u', 2) => u16::from_le_bytes([b[0], b[1]]) as f64,
                ('u', 4) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                _ => u64::from_le_bytes(b) as f64,
            }
        })
        .collect())
}

/// The string value of `'key': '...'` in a header dictionary.
fn quoted_value(header: &str, key: &str) -> Option<String> {
    let rest = header.split(&format!("'{key}':")).nth(1)?.trim_start();
    let quote = rest.chars().next()?;
    if quote != '\'' && quote != '"' {
        return None;
    }
    let rest = &rest[1..];
    Some(rest[..rest.find(quote)?].to_string())
}

fn shape(header: &str) -> Option<Vec<u64>> {
    let rest = header.split("'shape':").nth(1)?.trim_start();
    let rest = rest.strip_prefix('(')?;
    let inside = &rest[..rest.find(')')?];
    inside
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().ok())
        .collect()
}

/// Byte order, kind and size of a simple dtype such as `<f8`.
fn dtype(descr: &str) -> Option<(char, char, usize)> {
    let mut chars = descr.chars();
    let order = chars.next()?;
    if !matches!(order, '<' | '>' | '|' | '=') {
        return None;
    }
    let kind = chars.next()?;
    let size: usize = chars.as_str().parse().ok()?;
    let ok = match kind {
        'f' => matches!(size, 4 | 8),
        'i' | 'u' => matches!(size, 1 | 2 | 4 | 8),
        _ => false,
    };
    ok.then_some((order, kind, size))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_header_alignment() {
        let values = [1.5, -2.0, 3.25e-300, 0.0];
        let bytes = to_bytes(&values);
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        assert_eq!(bytes[10 + header_len - 1], b'\n');
        assert_eq!(parse(Path::new("t.npy"), &bytes, 10).unwrap(), values);
        let err = parse(Path::new("t.npy"), &bytes, 3).unwrap_err();
        assert!(
            err.to_string().contains("more than the limit of 3"),
            "{err}"
        );
        assert!(parse(Path::new("t.npy"), &bytes[..bytes.len() - 1], 10).is_err());
        assert!(parse(Path::new("t.npy"), b"hello world", 10).is_err());
    }

    #[test]
    fn reads_other_dtypes_and_shapes() {
        // np.array([[1], [-2], [300]], dtype='>i2') saved by NumPy 2.x.
        let mut bytes = MAGIC.to_vec();
        bytes.extend_from_slice(&[1, 0]);
        let mut header = "{'descr': '>i2', 'fortran_order': False, 'shape': (3, 1), }".to_string();
        header.push_str(&" ".repeat(64 - (10 + header.len() + 1) % 64));
        header.push('\n');
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for v in [1i16, -2, 300] {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
        assert_eq!(
            parse(Path::new("t.npy"), &bytes, 10).unwrap(),
            [1.0, -2.0, 300.0]
        );
    }
}
