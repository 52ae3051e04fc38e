//! Signal processing shared by the rig, armfit and the macros: the data
//! system's Butterworth low-pass and its analytic delay, fractional delays,
//! the trapezoidal second-order oscillator that models slow sensors, and
//! sine fits at a known frequency, and power spectra; for scripts, general
//! filters (`filter`; the IIR designs of `iir_design`, FIR designs of
//! `fir`, responses of `freqz`, SciPy's filtfilt/lfilter options in
//! `filtfilt`, decimation and FFT resampling options in `decimate`),
//! averaged spectra (`welch`), resampling and
//! interpolation (`resample`), correlation (`correlate`), fits (`fit`) and
//! the Allan deviation (`allan`).
//!
//! Rules kept here: pure functions of their inputs (no files, no globals);
//! bad arguments give a `DspError`, never a panic. The commands' functions
//! (`*_within`) take a [`Budget`]: every allocation that grows with the
//! input is estimated with it first, and every loop that can run long ticks
//! a [`crate::budget::Meter`], so `--max-memory` and `--timeout` hold inside
//! them; the plain names run them with `Budget::unlimited()`.

pub mod allan;
pub mod bessel;
pub mod butterworth;
pub mod correlate;
pub mod curvefit;
pub mod decimate;
pub mod delay;
pub mod elliptic;
pub mod filter;
pub mod filtfilt;
pub mod fir;
pub mod fit;
pub mod flyback;
pub mod freqz;
pub mod iir_design;
pub mod interp1d;
pub mod lags;
pub mod oscillator;
pub mod periodogram;
pub mod polyfit;
pub mod resample;
pub mod sections;
pub mod sine_errors;
pub mod sine_fit;
pub mod smooth;
pub mod spectrum;
pub mod welch;
pub mod window;
pub mod zpk;

/// An invalid argument to a signal-processing function.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DspError {
    #[error("invalid filter design: {0}")]
    Design(String),
    #[error("invalid argument: {0}")]
    Argument(String),
    /// The work would pass the memory ceiling or ran past the deadline.
    #[error(transparent)]
    Budget(#[from] BudgetError),
}

use crate::budget::BudgetError;

/// The bytes a complex FFT buffer of `len` points takes.
pub(crate) const COMPLEX_BYTES: u64 = 16;

/// A number as a message shows it: the shortest digits that read back
/// exactly, in exponent form when that is shorter, so `1e-300` is not
/// printed as 300 zeros and `1e300` not as 301 digits.
pub fn num(v: f64) -> String {
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// The median (the upper one for an even count); `values` must not be empty.
pub(crate) fn median(values: &[f64]) -> f64 {
    // The element a full sort would put at n/2, found in O(n): under
    // `total_cmp` equal values have equal bits, so it is the same value
    // (armfit takes three medians of 2048 points a trial; the sorts were 5 %
    // of a batch trial's instructions).
    let mut scratch = values.to_vec();
    let middle = scratch.len() / 2;
    *scratch
        .select_nth_unstable_by(middle, |a, b| a.total_cmp(b))
        .1
}

#[cfg(test)]
mod median_tests {
    use super::median;

    #[test]
    fn median_is_the_sorted_middle_bit_for_bit() {
        // Odd and even counts, repeated values, both zeros: the element a
        // full sort puts at n/2 (the upper median).
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        for n in [1usize, 2, 3, 4, 7, 64, 2047, 2048] {
            let values: Vec<f64> = (0..n)
                .map(|i| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    match i % 5 {
                        0 => 0.0,
                        1 => -0.0,
                        _ => (x % 1000) as f64 / 8.0 - 60.0,
                    }
                })
                .collect();
            let mut sorted = values.clone();
            sorted.sort_by(|a, b| a.total_cmp(b));
            assert_eq!(
                median(&values).to_bits(),
                sorted[n / 2].to_bits(),
                "n = {n}"
            );
        }
        assert_eq!(median(&[3.0, 1.0, 2.0, 10.0]), 3.0);
    }
}
