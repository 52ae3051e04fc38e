//! What the frame engine refuses: `FrameError` (every variant names the
//! command and the frame, point or file), and the checks of arguments and
//! values that make them (frame numbers, finite values, units).

use super::axis::{PointRange, MAX_FRAMES};
use crate::io::IoError;

/// A frame-engine failure. Every variant names the command and the frame,
/// point or file concerned.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    #[error("{command}: frame {frame} does not exist: frames are numbered 1 to {max}", max = MAX_FRAMES)]
    BadFrameNumber { command: &'static str, frame: i64 },
    #[error("{command}: frame {frame} has never been written")]
    NeverWritten { command: &'static str, frame: usize },
    #[error(
        "{command}: point range {range} runs past the end of frame {frame}, which has {len} points"
    )]
    PastEnd {
        command: &'static str,
        frame: usize,
        range: PointRange,
        len: usize,
    },
    #[error("point: {message}")]
    BadRange { message: String },
    #[error("{command}: {what} is {value}, not a finite number")]
    NotFiniteArgument {
        command: &'static str,
        what: &'static str,
        value: f64,
    },
    #[error("{command}: the result at point {point} of frame {frame} would be {value}: {why}")]
    NotFiniteResult {
        command: &'static str,
        frame: usize,
        point: usize,
        value: f64,
        why: &'static str,
    },
    #[error("{command}: {what} would be {value}: {why}")]
    NotFiniteOutput {
        command: &'static str,
        what: String,
        value: f64,
        why: &'static str,
    },
    #[error("{command}: {message}")]
    Invalid {
        command: &'static str,
        message: String,
    },
    #[error("{command}: {source}")]
    Io {
        command: &'static str,
        source: IoError,
    },
    #[error("{command}: {source}")]
    Budget {
        command: &'static str,
        source: crate::budget::BudgetError,
    },
    #[error("{command}: writing frame {frame} would make the frames hold {needed} values in all, more than the frame-memory limit of {limit}")]
    MemoryLimit {
        command: &'static str,
        frame: usize,
        needed: usize,
        limit: usize,
    },
}

pub type FrameResult<T> = Result<T, FrameError>;

/// Whether `v` is NaN or infinite, by its exponent bits (branch-free, so a
/// loop that checks every value still vectorises).
#[inline(always)]
pub(crate) fn not_finite(v: f64) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    v.to_bits() & EXP == EXP
}

/// Whether every value is finite, four lanes at a time.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let mut bad = [false; 4];
    let chunks = values.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for (b, &v) in bad.iter_mut().zip(c) {
            *b |= not_finite(v);
        }
    }
    !(bad.iter().any(|&b| b) || tail.iter().any(|&v| not_finite(v)))
}

/// Checks a frame number is in 1..=MAX_FRAMES.
pub fn frame_number(command: &'static str, number: i64) -> FrameResult<usize> {
    if number < 1 || number > MAX_FRAMES as i64 {
        return Err(FrameError::BadFrameNumber {
            command,
            frame: number,
        });
    }
    Ok(number as usize)
}

/// The longest x-axis unit `setscale` accepts.
pub const MAX_UNIT_CHARS: usize = 16;

/// Units are few and short: each distinct one is stored once for the life
/// of the process (so `XAxis` stays `Copy`), at most 64 of them.
pub fn intern_unit(command: &'static str, unit: &str) -> FrameResult<&'static str> {
    use std::sync::Mutex;
    const BUILT_IN: [&str; 5] = ["", "s", "Hz", "point", "deg"];
    static TABLE: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    if let Some(u) = BUILT_IN.iter().find(|u| **u == unit) {
        return Ok(u);
    }
    if unit.chars().count() > MAX_UNIT_CHARS || unit.chars().any(char::is_control) {
        return Err(FrameError::Invalid {
            command,
            message: format!(
                "the unit must be at most {MAX_UNIT_CHARS} printable characters, found {:?}",
                unit.chars().take(40).collect::<String>()
            ),
        });
    }
    let mut table = TABLE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(u) = table.iter().find(|u| **u == unit) {
        return Ok(u);
    }
    if table.len() >= 64 {
        return Err(FrameError::Invalid {
            command,
            message: "more than 64 distinct units have been used: reuse one".into(),
        });
    }
    let leaked: &'static str = Box::leak(unit.to_string().into_boxed_str());
    table.push(leaked);
    Ok(leaked)
}

/// Refuses NaN and infinite scalar arguments.
pub(crate) fn finite(command: &'static str, what: &'static str, value: f64) -> FrameResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FrameError::NotFiniteArgument {
            command,
            what,
            value,
        })
    }
}
