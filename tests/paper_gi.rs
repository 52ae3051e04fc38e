//! g·I ≈ A (the memo's Eqs. 14 and 16) with both instruments simulated on
//! one motion: a strapdown fore-aft accelerometer and a pendulum
//! inclinometer in one sensor file, on the pitching table at the memo's
//! conditions of Fig. 30 (arm 0.16 Hz, pitch 0.20 Hz, 20°). The paper's
//! `gi_equals_a` row has no trial that carries both (it sets the LSMP-2's A
//! against Eq. 14's calculated I); this test has the two readings of the
//! same motion.
//!
//! The tolerance is the second-order part, derived exactly (docs/paper.md,
//! "g·I ≈ A"): with the strapdown fore-aft and vertical specific forces
//! written F sin I and F cos I (I the pendulum angle, F their magnitude),
//! A = F sin I, so
//!     A − g·I = (F − g) sin I − g (I − sin I),
//! and |F − g| ≤ |a| (the sensor's acceleration), so
//!     max |A − g·I| ≤ max|a| · sin I_max + g (I_max − sin I_max),
//! I_max ≤ max|pitch| + atan(max|a| / (g − max|a|)). Both channels pass the
//! same linear 1 Hz Butterworth, so the recorded difference is the filtered
//! difference; its frequencies (ν ± ω ≤ 0.36 Hz, 3ν) pass at a gain within
//! 1e-4 of one. Quantisation adds at most half an LSB of each.

use magic::rig::engine::{self, SensorTrialSpec};
use magic::rig::{SensorDef, TableKind};

const LSB_A: f64 = 0.001; // m/s² per count
const LSB_I: f64 = 0.001; // degrees per count

const BOTH: &str = r#"
name = "gi_pair"
description = "an ideal pendulum inclinometer and an ideal strapdown fore-aft accelerometer on one mount"

[mounting]
on = "table"
horiz = { offset_m = { starboard = -0.147, fore = 0.0, up = -0.112 } }
vert = { offset_m = { starboard = -0.147, fore = 0.0, up = -0.112 } }

[encoders]
phi_calibration = "schacc"

[[channels]]
name = "inc"
senses = "pendulum_angle"
axis = [1.0, 0.0, 0.0]
up_axis = [0.0, 0.0, -1.0]
record = { to = "rig", file = "inc.mg2", calibration = { offset_counts = 0.0, units_per_count = 0.001, added = 0.0 }, adc_noise = "0 deg", quantity = "inclinometer angle, bow-up" }

[[channels]]
name = "faac"
senses = "specific_force"
axis = [1.0, 0.0, 0.0]
record = { to = "rig", file = "faac.mg2", calibration = { offset_counts = 0.0, units_per_count = 0.001, added = 0.0 }, adc_noise = "0 m/s2", quantity = "strapdown fore-aft specific force" }
"#;

fn values(trial: &magic::rig::Trial, file: &str, lsb: f64) -> Vec<f64> {
    let ch = trial
        .channels
        .iter()
        .find(|c| c.file_name == file)
        .unwrap_or_else(|| panic!("no {file}"));
    ch.counts.iter().map(|&c| c as f64 * lsb).collect()
}

#[test]
fn g_times_the_inclinometer_equals_the_accelerometer_to_second_order() {
    let def = SensorDef::parse(BOTH, "gi_pair.toml").unwrap();
    let mut spec = SensorTrialSpec::new(def, TableKind::Vert, 0.16, 0.20);
    spec.amplitude_deg = 20.0;
    spec.noise_scale = 0.0;
    spec.seed = 30;
    let trial = engine::run(&spec).unwrap();
    let g = magic::memo::GRAVITY_M_S2;
    let i_deg = values(&trial, "inc.mg2", LSB_I);
    let a = values(&trial, "faac.mg2", LSB_A);
    // Skip the filter's first second (its start from rest is in the pre-roll,
    // so this only guards the first samples).
    let skip = 3;
    let diff: Vec<f64> = a
        .iter()
        .zip(&i_deg)
        .skip(skip)
        .map(|(a, i)| a - g * i.to_radians())
        .collect();
    let worst = diff.iter().fold(0.0f64, |m, d| m.max(d.abs()));

    // The bound from the motion (truth.csv's rows: the level-frame
    // acceleration and the true pitch).
    let acc = trial
        .truth
        .iter()
        .map(|r| {
            (r.level_fore_m_s2.powi(2) + r.level_lat_m_s2.powi(2) + (r.level_vert_m_s2 - g).powi(2))
                .sqrt()
        })
        .fold(0.0f64, f64::max);
    let pitch = trial
        .truth
        .iter()
        .fold(0.0f64, |m, r| m.max(r.pitch_deg.abs()))
        .to_radians();
    // The motion is the arm's: |a| near R ω0² (the speed law's harmonics
    // add up to a tenth), the pitch the table's 20° and the incidental pitch.
    let r_w2 = magic::memo::ARM_RADIUS_M * (2.0 * std::f64::consts::PI * 0.16f64).powi(2);
    assert!(
        acc > 0.9 * r_w2 && acc < 1.3 * r_w2,
        "|a| {acc} against R ω0² {r_w2}"
    );
    assert!(
        (pitch.to_degrees() - 20.0).abs() < 1.0,
        "{}",
        pitch.to_degrees()
    );
    let i_max = pitch + (acc / (g - acc)).atan();
    let second_order = acc * i_max.sin() + g * (i_max - i_max.sin());
    let quantisation = 0.5 * LSB_A + g * (0.5 * LSB_I).to_radians();
    let bound = second_order + quantisation;
    assert!(
        worst <= bound,
        "max |A − g·I| {worst:.4} m/s² above the second-order bound {bound:.4} (|a| ≤ {acc:.3}, I ≤ {:.2}°)",
        i_max.to_degrees()
    );
    // And the second-order part is there: where the vertical acceleration
    // peaks with the pitch (their phases drift through each other over the
    // record), (F − g) sin I reaches R ω0² sin Φ; at least half of that is
    // seen, so the two channels are not one quantity read twice.
    let floor = 0.5 * r_w2 * 20f64.to_radians().sin();
    assert!(worst >= floor, "max |A − g·I| {worst:.4} below {floor:.4}");
    // First order: A and g·I are one quantity, slope of A on g·I within the
    // bound's share of the amplitude (g sin 20° ≈ 3.35 m/s²).
    let gi: Vec<f64> = i_deg
        .iter()
        .skip(skip)
        .map(|i| g * i.to_radians())
        .collect();
    let a = &a[skip..];
    let n = gi.len() as f64;
    let (mx, my) = (gi.iter().sum::<f64>() / n, a.iter().sum::<f64>() / n);
    let sxy: f64 = gi.iter().zip(a).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = gi.iter().map(|x| (x - mx).powi(2)).sum();
    let slope = sxy / sxx;
    let share = bound / (g * 20f64.to_radians().sin());
    assert!(
        (slope - 1.0).abs() <= share,
        "slope {slope:.4} off 1 by more than {share:.4}"
    );
    eprintln!(
        "g·I ≈ A: max |A − g·I| {worst:.4} m/s² (bound {bound:.4}, floor {floor:.4}); slope {slope:.4} (within {share:.4})"
    );
}
