//! The trial's random draws: independent streams from the seed, the
//! Gaussian deviate, and the per-trial physical parameters (arm speed law,
//! start angle, table motion, platform error). Both the built-in models
//! (`simulate`) and the sensor-file engine (`engine`) draw through here, so
//! one seed gives one trial whichever way it is run.

use super::arm::ArmSpeedLaw;
use super::constants::ARM_HARMONICS;
use super::platform::{PlatformWander, WANDER_FRACTION_OF_VERTICAL_ERROR, WANDER_TAU_S};
use super::sensors::PlatformError;
use super::table::TableMotion;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Independent random streams, so that e.g. the noise level never changes
/// the arm's coefficients.
pub(super) const STREAM_PARAMETERS: u64 = 1;
pub(super) const STREAM_NOISE: u64 = 2;
pub(super) const STREAM_FLYBACK: u64 = 3;

pub(super) fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Standard normal deviate (Box-Muller).
pub(super) fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// The same draws for any sensor: `vertical_error_deg` bounds the gyro
/// platform's held error (drawn whether or not the sensor has a platform, so
/// the stream is the same for every sensor) and scales its wander.
pub(super) fn draw_parameters_for(
    seed: u64,
    arm_hz: f64,
    table_hz: f64,
    amplitude_deg: f64,
    vertical_error_deg: f64,
) -> (ArmSpeedLaw, f64, TableMotion, PlatformError) {
    let mut rng = rng(seed, STREAM_PARAMETERS);
    let mut a = [0.0; ARM_HARMONICS];
    let mut b = [0.0; ARM_HARMONICS];
    for n in 0..ARM_HARMONICS {
        // "a and b are the Fourier coefficients (<<1)": |a_n|, |b_n| ≤ 0.02/n.
        let bound = 0.02 / (n + 1) as f64;
        a[n] = rng.gen_range(-bound..bound);
        b[n] = rng.gen_range(-bound..bound);
    }
    let arm = ArmSpeedLaw {
        omega0_rad_s: 2.0 * PI * arm_hz,
        a,
        b,
    };
    let theta_start_rad = rng.gen_range(0.0..2.0 * PI);
    let table = TableMotion {
        amplitude_deg,
        frequency_hz: table_hz,
        phase_deg: rng.gen_range(-180.0..180.0),
        // Fig. 5: one sharp peak; the linkage adds a 1-2 % second harmonic.
        harmonic2_ratio: rng.gen_range(0.01..0.02),
        harmonic2_phase_deg: rng.gen_range(-180.0..180.0),
    };
    let error_deg = vertical_error_deg * rng.gen_range(0.5..1.0);
    let direction: f64 = rng.gen_range(0.0..2.0 * PI);
    // The wander's phases on their own stream, so no draw above moves.
    let wander = PlatformWander::draw(
        &mut self::rng(seed, STREAM_WANDER),
        WANDER_FRACTION_OF_VERTICAL_ERROR * vertical_error_deg,
        WANDER_TAU_S,
    );
    let platform = PlatformError {
        pitch_error_deg: error_deg * direction.cos(),
        roll_error_deg: error_deg * direction.sin(),
        wander,
    };
    (arm, theta_start_rad, table, platform)
}

/// The stream of the gyro platform's wander (`rig::platform`).
pub(super) const STREAM_WANDER: u64 = 5;

/// The stream of the motors' realised speeds ([`stated_speed_errors`]).
pub(super) const STREAM_MOTORS: u64 = 4;

/// Where a motor's realised speed lies within the memo's stated figure:
/// two uniform deviates in −1..1, (arm, table), from their own stream so
/// that no other draw of the seed moves. The memo sets each speed by the
/// voltage on a DC motor ("the centre frequency is determined by the
/// voltage applied", Fig. 5) and states the result to two or three
/// figures, so a trial "at 0.16 and 0.12 Hz" ran anywhere within half the
/// last digit of each: never exactly 4:3. `magic simulate` runs the
/// frequencies it is given exactly; `magic paper` places its trials with
/// these (docs/rig.md, "The motors' realised speeds").
pub fn stated_speed_errors(seed: u64) -> (f64, f64) {
    let mut rng = rng(seed, STREAM_MOTORS);
    (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
}
