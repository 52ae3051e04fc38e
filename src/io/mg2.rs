//! `.mg2` channel files: one channel of a trial as 2-byte signed integers
//! (counts), little-endian as the rig's PC wrote them, no header.

use super::{atomic, IoError};
use std::path::Path;

/// Reads every value of an `.mg2` file.
pub fn read_i2(path: &Path) -> Result<Vec<i16>, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::read(path, e))?;
    if bytes.len() % 2 != 0 {
        return Err(IoError::OddLength {
            path: path.to_path_buf(),
            len: bytes.len() as u64,
        });
    }
    Ok(bytes
        .chunks_exact(2)
        .map(|pair| i16::from_le_bytes([pair[0], pair[1]]))
        .collect())
}

/// Writes counts to an `.mg2` file by atomic rename.
pub fn write_i2(path: &Path, counts: &[i16]) -> Result<(), IoError> {
    let mut bytes = Vec::with_capacity(counts.len() * 2);
    for c in counts {
        bytes.extend_from_slice(&c.to_le_bytes());
    }
    atomic::write(path, &bytes)
}

/// Rounds physical counts to the nearest integer count, clipping to the
/// 2-byte range as the A/D converter's output word would.
pub fn to_counts(values: &[f64]) -> Vec<i16> {
    values
        .iter()
        .map(|v| v.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_byte_order() {
        let dir = std::env::temp_dir().join(format!("mg2-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.mg2");
        write_i2(&path, &[1, -2, 4092]).unwrap();
        // 4092 = 0x0FFC, little-endian: FC 0F.
        assert_eq!(
            std::fs::read(&path).unwrap(),
            vec![1, 0, 0xFE, 0xFF, 0xFC, 0x0F]
        );
        assert_eq!(read_i2(&path).unwrap(), vec![1, -2, 4092]);
        std::fs::write(&path, [1u8, 2, 3]).unwrap();
        assert!(matches!(read_i2(&path), Err(IoError::OddLength { len: 3, .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn counts_clip() {
        assert_eq!(to_counts(&[1.4, -1.6, 1e9, -1e9]), vec![1, -2, 32767, -32768]);
    }
}
