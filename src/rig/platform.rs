//! The gyro package's vertical reference as it wanders within a run
//! (docs/rig.md, "The vertical gyro's platform wander").
//!
//! A vertical gyro holds its platform level by slaving the spin axis to
//! pendulous erection sensors: the gyro's random drift tilts the platform,
//! the erection loop pulls it back with its time constant τ. That is a
//! first-order Gauss-Markov (Ornstein-Uhlenbeck) tilt per gimbal axis, of
//! stationary rms σ and one-sided spectrum S(f) = 4σ²τ / (1 + (2πfτ)²).
//! The twin synthesises it as a sum of sinusoids with random phases whose
//! powers follow S(f) over logarithmic bands: a closed-form function of time
//! (no state in the simulation loop, the same value at every step whichever
//! engine runs it) whose spectrum is the process's by construction.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Sinusoids per axis: two per octave over the band below.
pub const WANDER_COMPONENTS: usize = 16;
/// The erection loop's time constant, s: a vertical gyro erects at a few
/// degrees a minute, so an error of a few tenths of a degree is taken out
/// over about a minute.
pub const WANDER_TAU_S: f64 = 60.0;
/// The wander's rms per axis as a fraction of the sensor file's
/// `vertical_error_deg` (the memo's 0.2°): a tenth, 0.02°, the room the
/// memo's Fig. 11 leaves. Its pitch "agreement is within about 0.2°"
/// (tested as max |51 − 28| < 0.25°) must hold the held error (up to 0.2°,
/// 0.126° in pitch on the figures' gyro_h), the channel's noise peaks
/// (0.02° rms, about 0.07° at most over 2046 samples) and the wander's
/// peak (about 2.5 σ): at a quarter (0.05°) the figures' trial read
/// 0.281°, beyond it.
pub const WANDER_FRACTION_OF_VERTICAL_ERROR: f64 = 0.1;
/// The synthesised band, Hz: from 1/(2 × 700 s) (slower is a constant over
/// a 682 s record, the held error's part) to ten times the loop's corner
/// 1/(2πτ), above which S(f) holds under 1 % of its power.
pub const WANDER_BAND_HZ: (f64, f64) = (1.0 / 1400.0, 10.0 / (2.0 * PI * WANDER_TAU_S));

/// One axis's sinusoids: amplitude (degrees) and phase (rad) per band.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WanderAxis {
    pub amplitude_deg: [f64; WANDER_COMPONENTS],
    pub phase_rad: [f64; WANDER_COMPONENTS],
}

/// The platform's wandering tilt (pitch and roll gimbal axes), degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlatformWander {
    pub frequency_hz: [f64; WANDER_COMPONENTS],
    pub pitch: WanderAxis,
    pub roll: WanderAxis,
    /// The stationary rms asked for, degrees, and the loop's τ, s.
    pub sigma_deg: f64,
    pub tau_s: f64,
}

/// S(f) of a Gauss-Markov tilt of rms σ and time constant τ, deg²/Hz.
pub fn wander_psd(f_hz: f64, sigma_deg: f64, tau_s: f64) -> f64 {
    4.0 * sigma_deg * sigma_deg * tau_s / (1.0 + (2.0 * PI * f_hz * tau_s).powi(2))
}

/// Each band's sinusoid amplitude, degrees, and its centre frequency, Hz.
fn bands(sigma_deg: f64, tau_s: f64) -> [(f64, f64); WANDER_COMPONENTS] {
    let (lo, hi) = WANDER_BAND_HZ;
    let ratio = (hi / lo).powf(1.0 / WANDER_COMPONENTS as f64);
    let mut out = [(0.0, 0.0); WANDER_COMPONENTS];
    for (k, band) in out.iter_mut().enumerate() {
        let (a, b) = (lo * ratio.powi(k as i32), lo * ratio.powi(k as i32 + 1));
        let f = (a * b).sqrt();
        // A sine of amplitude A carries A²/2 of the band's power.
        *band = (f, (2.0 * wander_psd(f, sigma_deg, tau_s) * (b - a)).sqrt());
    }
    out
}

/// The most the wander's mean over a record of `duration_s` can be, degrees,
/// whatever its phases: Σ A_k · min(1, 1/(π f_k T)) (a sinusoid's mean over
/// T is at most A |sin(π f T)| / (π f T)). What the held error's recovery
/// from a record mean (Table 1's means) cannot tell from the wander.
pub fn wander_mean_bound_deg(sigma_deg: f64, tau_s: f64, duration_s: f64) -> f64 {
    bands(sigma_deg, tau_s)
        .iter()
        .map(|(f, a)| a * (1.0f64).min(1.0 / (PI * f * duration_s)))
        .sum()
}

impl PlatformWander {
    /// Draws the phases from `rng` (the seed's own stream for it); σ = 0
    /// gives no wander (every amplitude 0) with the same draws.
    pub fn draw(rng: &mut ChaCha8Rng, sigma_deg: f64, tau_s: f64) -> Self {
        let mut out = PlatformWander {
            sigma_deg,
            tau_s,
            ..Default::default()
        };
        for (k, (f, amp)) in bands(sigma_deg, tau_s).into_iter().enumerate() {
            out.frequency_hz[k] = f;
            out.pitch.amplitude_deg[k] = amp;
            out.roll.amplitude_deg[k] = amp;
        }
        for axis in [&mut out.pitch, &mut out.roll] {
            for p in axis.phase_rad.iter_mut() {
                *p = rng.gen_range(0.0..2.0 * PI);
            }
        }
        out
    }

    /// (pitch, roll) tilt at `t_s`, degrees.
    pub fn at_deg(&self, t_s: f64) -> (f64, f64) {
        if self.sigma_deg == 0.0 {
            return (0.0, 0.0);
        }
        let mut pitch = 0.0;
        let mut roll = 0.0;
        for k in 0..WANDER_COMPONENTS {
            let w = 2.0 * PI * self.frequency_hz[k] * t_s;
            pitch += self.pitch.amplitude_deg[k] * (w + self.pitch.phase_rad[k]).sin();
            roll += self.roll.amplitude_deg[k] * (w + self.roll.phase_rad[k]).sin();
        }
        (pitch, roll)
    }

    /// The synthesised rms per axis, degrees: √(Σ A²/2), what the band
    /// holds of σ (the part below the band is the held error's).
    pub fn rms_deg(&self) -> f64 {
        (self
            .pitch
            .amplitude_deg
            .iter()
            .map(|a| a * a / 2.0)
            .sum::<f64>())
        .sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_bands_hold_the_process_power_in_the_band() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let w = PlatformWander::draw(&mut rng, 0.05, WANDER_TAU_S);
        // ∫ S df over [lo, hi] = σ² (2/π)(atan(2π hi τ) − atan(2π lo τ)).
        let (lo, hi) = WANDER_BAND_HZ;
        let c = 2.0 * PI * WANDER_TAU_S;
        let exact = 0.05 * ((2.0 / PI) * ((c * hi).atan() - (c * lo).atan())).sqrt();
        // Midpoint sums over 16 geometric bands of a Lorentzian: within 3 %.
        assert!(
            (w.rms_deg() / exact - 1.0).abs() < 0.03,
            "{} vs {exact}",
            w.rms_deg()
        );
        // The same rms measured on the synthesised signal over 20 000 s.
        let n = 200_000;
        let ms = (0..n)
            .map(|i| w.at_deg(i as f64 * 0.1).1.powi(2))
            .sum::<f64>()
            / n as f64;
        assert!((ms.sqrt() / w.rms_deg() - 1.0).abs() < 0.1, "{}", ms.sqrt());
    }

    #[test]
    fn no_sigma_no_wander() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let w = PlatformWander::draw(&mut rng, 0.0, WANDER_TAU_S);
        assert_eq!(w.at_deg(123.0), (0.0, 0.0));
    }
}
