//! Power spectra of a sampled channel (Figs. 5, 10, 20): mean removed,
//! windowed, one-sided power spectral density in units²/Hz.
//!
//! Normalisation: PSD_k = c_k · dt · |X_k|² / Σ w², with c_k = 2 except at
//! DC and Nyquist (1), so Σ PSD_k · df equals the windowed mean square
//! Σ (x w)² / Σ w², which is the variance for the rectangular window and
//! its unbiased estimate for Hann (Parseval).

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// A taper applied before the transform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// Periodic Hann: low leakage, the default.
    #[default]
    Hann,
    /// No taper: exact Parseval, more leakage between bins.
    Rectangular,
}

impl Window {
    /// The window's `n` weights.
    pub fn weights(self, n: usize) -> Vec<f64> {
        match self {
            Window::Rectangular => vec![1.0; n],
            Window::Hann => (0..n)
                .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
                .collect(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    #[error("a power spectrum needs at least 2 samples, found {found}")]
    TooFewSamples { found: usize },
    #[error("sample {index} is {value}: expected a finite number")]
    NonFinite { index: usize, value: f64 },
    #[error("sampling interval is {dt_s} s: expected a finite value > 0")]
    BadInterval { dt_s: f64 },
    #[error("{what} is {value}: expected a finite number")]
    BadParameter { what: &'static str, value: f64 },
}

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Bin frequencies, 0 to Nyquist, spaced 1/(N dt).
    pub frequency_hz: Vec<f64>,
    /// Power spectral density at each bin, in (input units)² per Hz.
    pub psd: Vec<f64>,
    pub dt_s: f64,
    pub window: Window,
}

impl Spectrum {
    /// Frequency spacing of the bins, in Hz.
    pub fn resolution_hz(&self) -> f64 {
        self.frequency_hz.get(1).copied().unwrap_or(0.0)
    }

    /// ∫ PSD df: the mean square of the (mean-removed, windowed) signal.
    pub fn total_power(&self) -> f64 {
        self.psd.iter().sum::<f64>() * self.resolution_hz()
    }

    /// Frequency of the largest bin above DC.
    pub fn peak_frequency_hz(&self) -> f64 {
        self.psd
            .iter()
            .enumerate()
            .skip(1)
            .fold((0usize, f64::NEG_INFINITY), |best, (i, p)| {
                if *p > best.1 {
                    (i, *p)
                } else {
                    best
                }
            })
            .0 as f64
            * self.resolution_hz()
    }

    /// Local maxima of the PSD above DC that reach `min_fraction` of the
    /// largest bin, strongest first, at most `max_count`, each at least
    /// `min_separation_bins` bins from a stronger one. The frequency of each
    /// is refined by a parabola through the log power of the bin and its two
    /// neighbours (exact for a Gaussian-shaped peak, within a tenth of a bin
    /// for a Hann-windowed sinusoid).
    pub fn peaks(
        &self,
        min_fraction: f64,
        max_count: usize,
        min_separation_bins: usize,
    ) -> Vec<SpectralPeak> {
        let p = &self.psd;
        let top = p.iter().skip(1).fold(0.0f64, |m, v| m.max(*v));
        if top <= 0.0 || p.len() < 3 {
            return Vec::new();
        }
        let mut candidates: Vec<usize> = (1..p.len() - 1)
            .filter(|&k| p[k] > p[k - 1] && p[k] >= p[k + 1] && p[k] >= min_fraction * top)
            .collect();
        candidates.sort_by(|a, b| p[*b].total_cmp(&p[*a]));
        let mut chosen: Vec<usize> = Vec::new();
        for k in candidates {
            if chosen.len() >= max_count {
                break;
            }
            if chosen.iter().all(|c| c.abs_diff(k) >= min_separation_bins) {
                chosen.push(k);
            }
        }
        let df = self.resolution_hz();
        chosen
            .into_iter()
            .map(|k| {
                let (a, b, c) = (p[k - 1].ln(), p[k].ln(), p[k + 1].ln());
                let curvature = a - 2.0 * b + c;
                let shift = if curvature < 0.0 && a.is_finite() && c.is_finite() {
                    (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
                } else {
                    0.0
                };
                SpectralPeak {
                    frequency_hz: (k as f64 + shift) * df,
                    psd: p[k],
                    bin: k,
                }
            })
            .collect()
    }

    /// A copy with the PSD multiplied by `factor` at every bin strictly below
    /// `cutoff_hz` (Fig. 20: the rate spectrum ×1000 below 0.132 Hz).
    pub fn scaled_below(&self, cutoff_hz: f64, factor: f64) -> Result<Spectrum, SpectrumError> {
        for (what, value) in [("cut-off frequency", cutoff_hz), ("scale factor", factor)] {
            if !value.is_finite() {
                return Err(SpectrumError::BadParameter { what, value });
            }
        }
        let mut scaled = self.clone();
        for (f, p) in scaled.frequency_hz.iter().zip(scaled.psd.iter_mut()) {
            if *f < cutoff_hz {
                *p *= factor;
            }
        }
        Ok(scaled)
    }
}

/// A local maximum of a spectrum (`Spectrum::peaks`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralPeak {
    /// Interpolated frequency of the peak.
    pub frequency_hz: f64,
    /// PSD of the peak's bin.
    pub psd: f64,
    pub bin: usize,
}

/// One-sided PSD of `samples` taken every `dt_s` seconds, mean removed.
pub fn power_spectrum(
    samples: &[f64],
    dt_s: f64,
    window: Window,
) -> Result<Spectrum, SpectrumError> {
    let n = samples.len();
    if n < 2 {
        return Err(SpectrumError::TooFewSamples { found: n });
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(SpectrumError::BadInterval { dt_s });
    }
    if let Some((index, &value)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SpectrumError::NonFinite { index, value });
    }

    let mean = samples.iter().sum::<f64>() / n as f64;
    let weights = window.weights(n);
    let weight_power: f64 = weights.iter().map(|w| w * w).sum();
    let mut buffer: Vec<Complex<f64>> = samples
        .iter()
        .zip(&weights)
        .map(|(x, w)| Complex::new((x - mean) * w, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);

    let bins = n / 2 + 1;
    let df = 1.0 / (n as f64 * dt_s);
    let frequency_hz = (0..bins).map(|k| k as f64 * df).collect();
    let psd = (0..bins)
        .map(|k| {
            // DC, and Nyquist for even n, have no mirror image to fold in.
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                1.0
            } else {
                2.0
            };
            one_sided * dt_s * buffer[k].norm_sqr() / weight_power
        })
        .collect();
    Ok(Spectrum {
        frequency_hz,
        psd,
        dt_s,
        window,
    })
}

/// Welch's averaged PSD: `samples` cut into segments of `segment_len`
/// overlapping by `overlap` samples, each mean-removed, windowed and
/// transformed as in [`power_spectrum`], and the one-sided PSDs averaged.
/// Averaging K segments cuts the scatter of each bin by about √K at the
/// cost of a resolution of 1/(segment_len dt). A record shorter than one
/// segment is one segment.
pub fn welch_spectrum(
    samples: &[f64],
    dt_s: f64,
    window: Window,
    segment_len: usize,
    overlap: usize,
) -> Result<Spectrum, SpectrumError> {
    let n = samples.len();
    let seg = segment_len.min(n).max(2);
    if overlap >= seg {
        return Err(SpectrumError::BadParameter {
            what: "overlap (must be below the segment length)",
            value: overlap as f64,
        });
    }
    let step = seg - overlap;
    let mut total: Option<Spectrum> = None;
    let mut count = 0usize;
    let mut start = 0;
    while start + seg <= n.max(seg) {
        let part = power_spectrum(&samples[start..(start + seg).min(n)], dt_s, window)?;
        match &mut total {
            None => total = Some(part),
            Some(t) => t.psd.iter_mut().zip(&part.psd).for_each(|(a, b)| *a += b),
        }
        count += 1;
        start += step;
    }
    let mut t = total.ok_or(SpectrumError::TooFewSamples { found: n })?;
    t.psd.iter_mut().for_each(|p| *p /= count as f64);
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const DT_S: f64 = 1.0 / 3.0; // the rig's 3 Hz sampling

    fn sine(n: usize, freq_hz: f64, amplitude: f64, offset: f64) -> Vec<f64> {
        (0..n)
            .map(|i| offset + amplitude * (2.0 * PI * freq_hz * i as f64 * DT_S).sin())
            .collect()
    }

    #[test]
    fn sinusoid_at_a_bin_frequency_peaks_there() {
        let n = 2048;
        let bin = 88; // 88 * 3/2048 = 0.1289 Hz, near the rig's arm frequency
        let f = bin as f64 / (n as f64 * DT_S);
        for window in [Window::Hann, Window::Rectangular] {
            let s = power_spectrum(&sine(n, f, 1.5, 0.0), DT_S, window).unwrap();
            assert!((s.peak_frequency_hz() - f).abs() < 1e-12, "{window:?}");
            assert_eq!(s.frequency_hz.len(), n / 2 + 1);
            assert!(
                (s.frequency_hz[n / 2] - 1.5).abs() < 1e-12,
                "Nyquist is 1.5 Hz"
            );
        }
    }

    #[test]
    fn parseval_integral_of_psd_is_variance() {
        let n = 2048;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * DT_S;
                2.0 * (2.0 * PI * 0.12 * t).sin()
                    + 0.7 * (2.0 * PI * 0.17 * t + 1.0).cos()
                    + 0.3 * ((i * 7919) % 13) as f64 / 13.0
            })
            .collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let variance = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let rect = power_spectrum(&x, DT_S, Window::Rectangular).unwrap();
        assert!((rect.total_power() / variance - 1.0).abs() < 1e-10);
        let hann = power_spectrum(&x, DT_S, Window::Hann).unwrap();
        assert!((hann.total_power() / variance - 1.0).abs() < 0.02);
        let odd = power_spectrum(&x[..2047], DT_S, Window::Rectangular).unwrap();
        let m = x[..2047].iter().sum::<f64>() / 2047.0;
        let v = x[..2047].iter().map(|a| (a - m).powi(2)).sum::<f64>() / 2047.0;
        assert!((odd.total_power() / v - 1.0).abs() < 1e-10, "odd length");
    }

    #[test]
    fn mean_is_removed() {
        let with_offset = power_spectrum(&sine(512, 0.3, 1.0, 250.0), DT_S, Window::Hann).unwrap();
        let without = power_spectrum(&sine(512, 0.3, 1.0, 0.0), DT_S, Window::Hann).unwrap();
        // Without a taper the DC bin is exactly the (removed) mean.
        let rect = power_spectrum(&sine(512, 0.3, 1.0, 250.0), DT_S, Window::Rectangular).unwrap();
        assert!(rect.psd[0] < 1e-20, "DC bin {}", rect.psd[0]);
        for (a, b) in with_offset.psd.iter().zip(&without.psd) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()));
        }
        let constant = power_spectrum(&[4.0; 64], DT_S, Window::Hann).unwrap();
        assert!(constant.psd.iter().all(|p| *p < 1e-20));
    }

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(
            power_spectrum(&[1.0], DT_S, Window::Hann),
            Err(SpectrumError::TooFewSamples { found: 1 })
        );
        assert!(power_spectrum(&[], DT_S, Window::Hann).is_err());
        let err = power_spectrum(&[1.0, f64::NAN, 2.0], DT_S, Window::Hann).unwrap_err();
        assert!(
            matches!(err, SpectrumError::NonFinite { index: 1, .. }),
            "{err}"
        );
        assert!(power_spectrum(&[1.0, f64::INFINITY], DT_S, Window::Hann).is_err());
        assert!(power_spectrum(&[1.0, 2.0], 0.0, Window::Hann).is_err());
    }

    #[test]
    fn scaling_below_a_cutoff_touches_only_low_bins() {
        let s = power_spectrum(&sine(1024, 0.2, 1.0, 0.0), DT_S, Window::Hann).unwrap();
        let scaled = s.scaled_below(0.132, 1000.0).unwrap();
        for ((f, a), b) in s.frequency_hz.iter().zip(&s.psd).zip(&scaled.psd) {
            let expected = if *f < 0.132 { a * 1000.0 } else { *a };
            assert_eq!(*b, expected);
        }
        assert!(s.scaled_below(f64::NAN, 2.0).is_err());
    }

    #[test]
    fn peaks_finds_two_sinusoids_between_bins_strongest_first() {
        let n = 2048;
        // 0.1178 and 0.2511 Hz: the gyro trial's arm and 2ω+ν-like lines, off-bin.
        let (f1, f2) = (0.1178, 0.2511);
        let x: Vec<f64> = sine(n, f1, 1.0, 0.0)
            .iter()
            .zip(sine(n, f2, 0.3, 0.0))
            .map(|(a, b)| a + b)
            .collect();
        let s = power_spectrum(&x, DT_S, Window::Hann).unwrap();
        let peaks = s.peaks(1e-3, 5, 4);
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        let df = s.resolution_hz();
        assert!((peaks[0].frequency_hz - f1).abs() < 0.1 * df, "{peaks:?}");
        assert!((peaks[1].frequency_hz - f2).abs() < 0.1 * df, "{peaks:?}");
        // Power ratio (1/0.3)² = 11.1, within the scalloping of a Hann bin.
        let ratio = peaks[0].psd / peaks[1].psd;
        assert!((ratio / 11.11 - 1.0).abs() < 0.5, "{ratio}");
    }

    #[test]
    fn welch_keeps_the_power_and_steadies_the_noise() {
        // A sine of rms 1/√2 plus deterministic pseudo-noise: Welch's
        // average keeps ∫PSD ≈ the mean square and its floor scatters less
        // than one periodogram's (each bin of which is χ² with 2 degrees of
        // freedom: relative spread about 1).
        let n = 2048;
        let mut state = 12345u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let x: Vec<f64> = sine(n, 0.2, 1.0, 0.0).iter().map(|v| v + noise()).collect();
        let mean_square = {
            let m = x.iter().sum::<f64>() / n as f64;
            x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n as f64
        };
        let w = welch_spectrum(&x, DT_S, Window::Hann, 512, 256).unwrap();
        assert_eq!(w.psd.len(), 257);
        assert!(
            (w.total_power() / mean_square - 1.0).abs() < 0.1,
            "{}",
            w.total_power()
        );
        assert!((w.peak_frequency_hz() - 0.2).abs() <= w.resolution_hz());
        let spread = |s: &Spectrum| {
            let floor: Vec<f64> = s
                .frequency_hz
                .iter()
                .zip(&s.psd)
                .filter(|(f, _)| **f > 0.6 && **f < 1.4)
                .map(|(_, p)| *p)
                .collect();
            let m = floor.iter().sum::<f64>() / floor.len() as f64;
            (floor.iter().map(|p| (p - m).powi(2)).sum::<f64>() / floor.len() as f64).sqrt() / m
        };
        let raw = power_spectrum(&x, DT_S, Window::Hann).unwrap();
        // Seven half-overlapping segments: about √(7·0.7) ≈ 2.2 times steadier.
        assert!(
            spread(&w) < 0.6 * spread(&raw),
            "{} vs {}",
            spread(&w),
            spread(&raw)
        );
        assert!(welch_spectrum(&x, DT_S, Window::Hann, 512, 512).is_err());
    }
}
