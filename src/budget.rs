//! What native work may spend: a wall-clock deadline and a memory ceiling.
//!
//! Rhai counts a script's operations, but one operation can be a native
//! command that runs for minutes (a plot of millions of points, a fly-back
//! repair, a CSV of the whole workspace). Every long native loop takes a
//! `Budget` and calls [`Budget::check_time`] every few thousand steps, and
//! every large allocation is estimated first with [`Budget::check_bytes`], so
//! `--timeout` and `--max-memory` hold for every command, not only for the
//! script's own steps.

use std::time::{Duration, Instant};

/// The default memory ceiling for one allocation-heavy step (`--max-memory`).
pub const DEFAULT_MAX_MEMORY: u64 = 512 << 20;

/// A deadline and a memory ceiling; `Copy`, so it is passed by value.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    deadline: Option<Instant>,
    timeout: Duration,
    max_bytes: u64,
}

/// Why native work stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BudgetError {
    #[error("it ran longer than the time limit of {seconds} s (--timeout)")]
    Timeout { seconds: f64 },
    #[error("{what} would need about {need_mb} MB, more than the memory limit of {limit_mb} MB (--max-memory)")]
    Memory {
        what: String,
        need_mb: u64,
        limit_mb: u64,
    },
}

impl Default for Budget {
    fn default() -> Self {
        Budget::unlimited()
    }
}

impl Budget {
    /// No deadline, the default memory ceiling: library callers and tests.
    pub fn unlimited() -> Self {
        Budget {
            deadline: None,
            timeout: Duration::MAX,
            max_bytes: DEFAULT_MAX_MEMORY,
        }
    }

    /// A budget that ends `timeout` after `start`.
    pub fn new(start: Instant, timeout: Duration, max_bytes: u64) -> Self {
        Budget {
            deadline: start.checked_add(timeout),
            timeout,
            max_bytes,
        }
    }

    pub fn max_bytes(&self) -> u64 {
        self.max_bytes
    }

    /// The same budget with another memory ceiling.
    pub fn with_max_bytes(mut self, max_bytes: u64) -> Self {
        self.max_bytes = max_bytes;
        self
    }

    /// An error once the deadline has passed.
    pub fn check_time(&self) -> Result<(), BudgetError> {
        match self.deadline {
            Some(deadline) if Instant::now() > deadline => Err(BudgetError::Timeout {
                seconds: self.timeout.as_secs_f64(),
            }),
            _ => Ok(()),
        }
    }

    /// An error if `bytes` (an estimate of what `what` is about to
    /// allocate) exceeds the ceiling.
    pub fn check_bytes(&self, what: &str, bytes: u64) -> Result<(), BudgetError> {
        if bytes > self.max_bytes {
            return Err(BudgetError::Memory {
                what: what.to_string(),
                need_mb: bytes.div_ceil(1 << 20),
                limit_mb: self.max_bytes >> 20,
            });
        }
        Ok(())
    }
}

/// Parses `--timeout` seconds: positive, finite, and representable (a
/// `Duration` cannot hold 1e20 s; anything past a year is "no limit" in
/// practice, so it is refused rather than silently clamped).
pub fn timeout_from_secs(seconds: f64) -> Result<Duration, String> {
    const MAX_SECONDS: f64 = 366.0 * 24.0 * 3600.0;
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(format!(
            "--timeout must be a positive number of seconds, found {seconds}"
        ));
    }
    if seconds > MAX_SECONDS {
        return Err(format!(
            "--timeout {seconds} is more than the longest allowed, {MAX_SECONDS} s (a year)"
        ));
    }
    Duration::try_from_secs_f64(seconds).map_err(|e| format!("--timeout {seconds}: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_passed_deadline_is_an_error_naming_the_limit() {
        let b = Budget::new(
            Instant::now() - Duration::from_secs(2),
            Duration::from_secs(1),
            10,
        );
        let e = b.check_time().unwrap_err().to_string();
        assert!(e.contains("1 s (--timeout)"), "{e}");
        assert!(Budget::unlimited().check_time().is_ok());
    }

    #[test]
    fn memory_estimates_over_the_ceiling_are_refused() {
        let b = Budget::unlimited().with_max_bytes(1 << 20);
        assert!(b.check_bytes("x", 1 << 20).is_ok());
        let e = b.check_bytes("writecsv", 3 << 20).unwrap_err().to_string();
        assert!(
            e.contains("writecsv") && e.contains("3 MB") && e.contains("--max-memory"),
            "{e}"
        );
    }

    #[test]
    fn timeouts_too_large_or_not_positive_are_refused() {
        assert!(timeout_from_secs(1e20).is_err());
        assert!(timeout_from_secs(0.0).is_err());
        assert!(timeout_from_secs(f64::NAN).is_err());
        assert_eq!(timeout_from_secs(1.5).unwrap(), Duration::from_millis(1500));
    }

    #[test]
    fn a_huge_timeout_from_now_does_not_overflow() {
        let b = Budget::new(Instant::now(), Duration::MAX, 1);
        assert!(b.check_time().is_ok());
    }
}
