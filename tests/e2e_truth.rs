//! End to end against the rig's truth: simulate every sensor/table trial the
//! memo used, armfit it, run the sensor's example script (expt, the sensor
//! macro, accs), and compare the frames with truth.csv as the data system
//! delays it (the filtered channels lag by the 6-pole 1 Hz Butterworth's
//! phase delay; point p is sample k = p - 1, t_k = k/3 s).

mod common;

use magic::armfit::{armfit_folder, ArmfitReport};
use magic::dsp::butterworth::butterworth_phase_delay;
use magic::dsp::oscillator::Oscillator;
use magic::dsp::sine_fit::fit_sine;
use magic::rig::{simulate_in_memory, SensorKind, TableKind, TrialRecord, TrialSpec, TruthRow};
use magic::script::{Session, SessionOptions};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const SAMPLE_HZ: f64 = 3.0;

/// The frames one script run left, points first..=last of the final range.
struct Run {
    frames: BTreeMap<usize, Vec<f64>>,
    first: usize,
    last: usize,
    result: rhai::Map,
}

impl Run {
    /// Frame `n` over the final range.
    fn f(&self, n: usize) -> &[f64] {
        &self.frames[&n][self.first - 1..self.last]
    }
    fn num(&self, key: &str) -> f64 {
        self.result[key].as_float().unwrap()
    }
}

struct Case {
    label: String,
    record: TrialRecord,
    truth: Vec<TruthRow>,
    report: ArmfitReport,
    /// arm_delay = filter_delay_s * 3 (the better alignment).
    better: Run,
    /// The memo's two-sample shift.
    memo: Run,
}

fn unique_dir(label: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    common::scratch_path("e2e-truth", &format!("{label}-{n}"))
}

fn run_script(dir: &Path, script: &str, plate: Option<i64>, arm_delay: Option<f64>) -> Run {
    let out = dir.join("out");
    let mut s = Session::new(SessionOptions {
        data_dir: dir.to_path_buf(),
        out_dir: out,
        ..Default::default()
    })
    .unwrap();
    if let Some(plate) = plate {
        s.set_var("plate", rhai::Dynamic::from_int(plate));
    }
    if let Some(d) = arm_delay {
        s.set_var("arm_delay", rhai::Dynamic::from_float(d));
    }
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(format!("{script}.rhai"));
    let result = s
        .run_file(&path)
        .unwrap_or_else(|e| panic!("{script}: {e}"));
    let result = result
        .try_cast::<rhai::Map>()
        .expect("example returns a map");
    let ws = s.workspace();
    let range = ws.range();
    let mut frames = BTreeMap::new();
    for n in 1..=64 {
        if let Some(fr) = ws.frame(n) {
            frames.insert(n, fr.values.clone());
        }
    }
    Run {
        frames,
        first: range.first,
        last: range.last,
        result,
    }
}

fn case(
    sensor: SensorKind,
    table: TableKind,
    arm_hz: f64,
    table_hz: f64,
    script: &str,
    seed: u64,
) -> Case {
    let label = format!("{}-{}-{arm_hz}-{table_hz}", sensor.name(), table.name());
    let dir = unique_dir(&label);
    let mut spec = TrialSpec::new(sensor, table, arm_hz, table_hz);
    spec.seed = seed;
    let trial = simulate_in_memory(&spec).unwrap();
    trial.write(&dir, false).unwrap();
    let report = armfit_folder(&dir).unwrap();
    let plate = match table {
        TableKind::Horiz => None,
        TableKind::Vert => Some(0),
    };
    let better = run_script(&dir, script, plate, Some(report.filter_delay_s * SAMPLE_HZ));
    let memo = run_script(&dir, script, plate, None);
    let _ = std::fs::remove_dir_all(&dir);
    Case {
        label,
        record: trial.record,
        truth: trial.truth,
        report,
        better,
        memo,
    }
}

/// Catmull-Rom interpolation of `col` at fractional sample index `u`.
fn interp(col: &[f64], u: f64) -> f64 {
    let i = u.floor() as usize;
    let t = u - i as f64;
    let p0 = col[i.saturating_sub(1)];
    let p1 = col[i];
    let p2 = col[(i + 1).min(col.len() - 1)];
    let p3 = col[(i + 2).min(col.len() - 1)];
    0.5 * (2.0 * p1
        + (-p0 + p2) * t
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t
        + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t * t * t)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// sqrt(2) × standard deviation: a sinusoid's amplitude.
fn amplitude(v: &[f64]) -> f64 {
    let m = mean(v);
    std::f64::consts::SQRT_2 * rms(&v.iter().map(|x| x - m).collect::<Vec<_>>())
}

impl Case {
    fn table_hz(&self) -> f64 {
        self.record.table.frequency_hz
    }
    /// The truth column as the data system delays it, at the run's points.
    fn delayed_truth(&self, run: &Run, col: fn(&TruthRow) -> f64, delay_s: f64) -> Vec<f64> {
        let c: Vec<f64> = self.truth.iter().map(col).collect();
        (run.first..=run.last)
            .map(|p| interp(&c, (p - 1) as f64 - delay_s * SAMPLE_HZ))
            .collect()
    }
}

/// RMS of frame - truth, and the truth's amplitude.
fn error(frame: &[f64], truth: &[f64]) -> (f64, f64) {
    let d: Vec<f64> = frame.iter().zip(truth).map(|(a, b)| a - b).collect();
    (rms(&d), amplitude(truth))
}

fn filter_delay(f_hz: f64) -> f64 {
    butterworth_phase_delay(6, 1.0, f_hz)
}

/// Which delay the truth is read at: the filter's phase delay at the arm's
/// or at the table's frequency (the quantity's dominant one).
#[derive(Clone, Copy)]
enum At {
    Arm,
    Table,
}

impl Case {
    fn delay(&self, at: At) -> f64 {
        match at {
            At::Arm => self.report.filter_delay_s,
            At::Table => filter_delay(self.table_hz()),
        }
    }
}

fn remove_mean(v: &[f64]) -> Vec<f64> {
    let m = mean(v);
    v.iter().map(|x| x - m).collect()
}

/// (a): frame vs truth read at its delay, RMS % of the truth's amplitude,
/// better alignment and two-sample shift; asserts the better is ≤ 2 % and
/// not worse.
fn check_a(c: &Case, frame: usize, col: fn(&TruthRow) -> f64, at: At, what: &str) -> (f64, f64) {
    let pct = |run: &Run| {
        let t = c.delayed_truth(run, col, c.delay(at));
        let f = run.f(frame);
        let (e, a) = error(f, &t);
        (100.0 * e / a, a)
    };
    let (better, amp) = pct(&c.better);
    let (memo, _) = pct(&c.memo);
    eprintln!(
        "{} (a) frame {frame} vs {what} (amplitude {amp:.4}): better alignment {better:.3} %, two-sample shift {memo:.3} %",
        c.label
    );
    (better, memo)
}

fn assert_a(c: &Case, frame: usize, col: fn(&TruthRow) -> f64, at: At, what: &str) {
    let (better, memo) = check_a(c, frame, col, at, what);
    assert!(
        better < 2.0,
        "{} frame {frame} vs {what}: {better:.3} % ≥ 2 %",
        c.label
    );
    assert!(
        better <= memo + 0.01,
        "{} frame {frame}: better alignment {better:.3} % worse than two-sample {memo:.3} %",
        c.label
    );
}

impl Case {
    /// Slope of frame y on frame x over the better run's points.
    fn better_regress(&self, x: usize, y: usize) -> f64 {
        let run = &self.better;
        let fx = remove_mean(run.f(x));
        let fy = remove_mean(run.f(y));
        fx.iter().zip(&fy).map(|(a, b)| a * b).sum::<f64>() / fx.iter().map(|a| a * a).sum::<f64>()
    }
}

/// RMS of (frame x - frame y), means removed, over the better run's points.
fn frame_diff(c: &Case, x: usize, y: usize) -> (f64, f64) {
    let run = &c.better;
    let fx = remove_mean(run.f(x));
    let fy = remove_mean(run.f(y));
    let d: Vec<f64> = fx.iter().zip(&fy).map(|(a, b)| a - b).collect();
    (rms(&d), amplitude(&fy))
}

fn noise(c: &Case, file: &str) -> f64 {
    c.record.channels[file].noise_rms
}

/// (c): the port's frame and the listing's version vs a truth column.
fn check_c(
    c: &Case,
    frame: usize,
    listing: &[f64],
    col: fn(&TruthRow) -> f64,
    at: At,
    what: &str,
) -> (f64, f64) {
    let run = &c.better;
    let t = c.delayed_truth(run, col, c.delay(at));
    let (port, amp) = error(run.f(frame), &t);
    let (list, _) = error(listing, &t);
    eprintln!(
        "{} (c) frame {frame} vs {what} (amplitude {amp:.4}): port rms {port:.5}, listing rms {list:.5}",
        c.label
    );
    assert!(
        port < list,
        "{} frame {frame}: port {port:.5} not better than listing {list:.5}",
        c.label
    );
    // The strapdown laterals hold the gravity-tilt term the listing drops
    // (0.07 m/s² rms): bound them absolutely, not only against the listing.
    if frame == 33 || frame == 37 {
        assert!(
            port <= 0.005,
            "{} frame {frame}: {port:.5} m/s² rms against the kinematics, over 0.005",
            c.label
        );
    }
    (port, list)
}

fn combine(a: &[f64], b: &[f64], c2: &[f64], sign: f64) -> Vec<f64> {
    a.iter()
        .zip(b)
        .zip(c2)
        .map(|((x, y), z)| x + sign * y * z)
        .collect()
}

/// The listing's 32 = 27 - 12*30 and 33 = 26 - 13*30 (yawing table).
fn listing_32_33(run: &Run) -> (Vec<f64>, Vec<f64>) {
    (
        combine(run.f(27), run.f(12), run.f(30), -1.0),
        combine(run.f(26), run.f(13), run.f(30), -1.0),
    )
}

/// The listing's 35 = 20 + 3*24 and 37 = 35_listing - 13*30 (pitching table).
fn listing_35_37(run: &Run) -> (Vec<f64>, Vec<f64>) {
    let l35 = combine(run.f(20), run.f(3), run.f(24), 1.0);
    let l37 = combine(&l35, run.f(13), run.f(30), -1.0);
    (l35, l37)
}

fn vert(r: &TruthRow) -> f64 {
    r.level_vert_m_s2
}
fn fore(r: &TruthRow) -> f64 {
    r.level_fore_m_s2
}
fn lat(r: &TruthRow) -> f64 {
    r.level_lat_m_s2
}
fn sfore(r: &TruthRow) -> f64 {
    r.strap_fore_m_s2
}
fn slat(r: &TruthRow) -> f64 {
    r.strap_lat_m_s2
}
fn pitch(r: &TruthRow) -> f64 {
    r.pitch_deg
}
fn yaw_rate(r: &TruthRow) -> f64 {
    r.yaw_rate_deg_s
}
fn pitch_rate(r: &TruthRow) -> f64 {
    r.pitch_rate_deg_s
}

/// The rms the gyro platform's wander puts on a platform accelerometer: a
/// tilt e(t) of rms w (trial.toml's `platform_wander_rms_deg`) turns g·sin e
/// into the fore-aft (pitch) and lateral (roll) axes; the vertical sees
/// g(1 − cos e), under 3e-6 m/s². (The held part of the tilt is a constant,
/// taken out with the mean.)
fn platform_tilt(c: &Case, file: &str) -> f64 {
    match file {
        "faac.mg2" | "laac.mg2" => 9.8062 * c.record.sensor["platform_wander_rms_deg"].to_radians(),
        _ => 0.0,
    }
}

#[test]
fn gyro_horiz() {
    let c = case(SensorKind::Gyro, TableKind::Horiz, 0.12, 0.13, "gyro", 11);
    assert_a(&c, 30, vert, At::Arm, "level vertical");
    assert_a(&c, 27, fore, At::Arm, "level fore-aft");
    assert_a(&c, 26, lat, At::Arm, "level lateral");
    for (x, y, file) in [
        (56, 30, "vacc.mg2"),
        (53, 27, "faac.mg2"),
        (54, 26, "laac.mg2"),
    ] {
        let (d, a) = frame_diff(&c, x, y);
        eprintln!(
            "{} (b) {x} vs {y}: rms {d:.5} (amp {a:.4}, noise {:.5})",
            c.label,
            noise(&c, file)
        );
        // Driven: white A/D noise plus quantisation and the 0.2-0.5 % frame
        // error, and on the horizontal axes the platform's wander tilting g
        // into them (`platform_tilt`).
        let floor = noise(&c, file).hypot(platform_tilt(&c, file));
        assert!(d < 1.3 * floor, "{} {x} vs {y}: {d:.5}", c.label);
    }
    let (l32, l33) = listing_32_33(&c.better);
    check_c(&c, 32, &l32, sfore, At::Arm, "strapdown fore-aft");
    check_c(&c, 33, &l33, slat, At::Arm, "strapdown lateral");
}

#[test]
fn gyro_vert() {
    let c = case(SensorKind::Gyro, TableKind::Vert, 0.12, 0.16, "gyro", 12);
    assert_a(&c, 30, vert, At::Arm, "level vertical");
    assert_a(&c, 34, fore, At::Arm, "level fore-aft");
    for (x, y, file) in [(56, 30, "vacc.mg2"), (53, 34, "faac.mg2")] {
        let (d, a) = frame_diff(&c, x, y);
        eprintln!(
            "{} (b) {x} vs {y}: rms {d:.5} (amp {a:.4}, noise {:.5})",
            c.label,
            noise(&c, file)
        );
        // Driven: white A/D noise plus quantisation and the 0.3 % frame
        // error, and the platform's wander (`platform_tilt`).
        let floor = noise(&c, file).hypot(platform_tilt(&c, file));
        assert!(d < 1.3 * floor, "{} {x} vs {y}: {d:.5}", c.label);
    }
    // Lateral on the pitching table is incidental (frame 35 ~ 0.002 m/s²):
    // what 54 shows is noise plus the platform's pitch-to-roll coupling, g·k·φ
    // (the memo's overlay phi/585), rms g·k·A/√2.
    let (d, a) = frame_diff(&c, 54, 35);
    let k = c.record.sensor["pitch_to_roll_coupling"];
    let coupling =
        9.8062 * k * c.record.table.amplitude_deg.to_radians() / std::f64::consts::SQRT_2;
    let bound = noise(&c, "laac.mg2")
        .hypot(coupling)
        .hypot(platform_tilt(&c, "laac.mg2"));
    eprintln!(
        "{} (b) 54 vs 35: rms {d:.5} (amp {a:.4}); noise (+) coupling {k} predicts {bound:.5}",
        c.label
    );
    assert!(
        d < 1.2 * bound && d > 0.8 * bound,
        "{} 54 vs 35: {d:.5} vs {bound:.5}",
        c.label
    );
    let (l35, l37) = listing_35_37(&c.better);
    let _ = l35;
    check_c(&c, 37, &l37, slat, At::Arm, "strapdown lateral");
    assert_incidental_35(&c);
}

/// regress(51 on 9) as the example does: its slope is the scale
/// correction 3.18/3. Within 1 %: noise over ~2000 points moves it by
/// < 0.1 %; the incidental rate about the sense axis (not in frame 9) and
/// the acceleration leak are the rest.
fn watson_scale(c: &Case) {
    let slope = c.better.num("scale_correction");
    let expected = c.record.sensor["true_deg_s_per_v"] / c.record.sensor["nominal_deg_s_per_v"];
    let reg = c.better_regress(51, 9);
    eprintln!(
        "{} (b) scale_correction {slope:.5} (3.18/3 = {expected:.5}, {:+.3} %); regress {reg:.5}",
        c.label,
        100.0 * (slope / expected - 1.0)
    );
    assert!(
        (slope / expected - 1.0).abs() < 0.01,
        "{}: {slope}",
        c.label
    );
}

#[test]
fn watson_horiz() {
    let c = case(
        SensorKind::Watson,
        TableKind::Horiz,
        0.12,
        0.17,
        "watson",
        13,
    );
    assert_a(&c, 9, yaw_rate, At::Table, "true yaw rate");
    watson_scale(&c);
}

#[test]
fn watson_vert() {
    let c = case(
        SensorKind::Watson,
        TableKind::Vert,
        0.12,
        0.12,
        "watson",
        14,
    );
    assert_a(&c, 9, pitch_rate, At::Table, "true pitch rate");
    watson_scale(&c);
}

fn inclinometer(c: &Case) {
    assert_a(c, 6, pitch, At::Table, "true pitch");
    assert_a(c, 34, fore, At::Arm, "level fore-aft");
    let (d, a) = frame_diff(c, 51, 40);
    eprintln!(
        "{} (b) 51 vs 40: rms {d:.5} deg (amp {a:.4}, noise {:.5}), sensor {:?}",
        c.label,
        noise(c, "inc.mg2"),
        c.record.sensor
    );
    let run = &c.better;
    let f = c.table_hz();
    let t0 = (run.first - 1) as f64 / SAMPLE_HZ;
    let s51 = fit_sine(run.f(51), SAMPLE_HZ, t0, f).unwrap();
    let s40 = fit_sine(run.f(40), SAMPLE_HZ, t0, f).unwrap();
    let gain = s51.amplitude / s40.amplitude;
    let mut dphi = s40.phase_rad - s51.phase_rad;
    while dphi < -std::f64::consts::PI {
        dphi += 2.0 * std::f64::consts::PI;
    }
    while dphi > std::f64::consts::PI {
        dphi -= 2.0 * std::f64::consts::PI;
    }
    let delay = dphi / (2.0 * std::f64::consts::PI * f);
    let osc = Oscillator {
        natural_rad_s: c.record.sensor["natural_rad_s"],
        decay_per_s: c.record.sensor["decay_per_s"],
    };
    eprintln!(
        "{} (b) fitted gain {gain:.4} (Eq. 12 {:.4}), delay {delay:.4} s (Eq. 13 {:.4})",
        c.label,
        osc.gain(f),
        osc.delay_s(f)
    );
    // The sine fit over ~680 s with 0.02° noise pins the gain to ~1e-4 and the
    // delay to ~1e-3 s; the brief allows 0.02 and 0.05 s, this is tighter.
    assert!(
        (gain - osc.gain(f)).abs() < 0.005,
        "{}: gain {gain}",
        c.label
    );
    assert!(
        (delay - osc.delay_s(f)).abs() < 0.01,
        "{}: delay {delay}",
        c.label
    );
    // The whole-record difference 51 - 40 is the oscillator's lag and gain
    // error on a 20° pitch plus ~4° of arm-driven y''/g: predicted from Eq. 12/13
    // at the table frequency alone, rms A·|G e^{-iωτ} - 1|/√2; allow 25 % for the
    // arm-frequency part and noise.
    let w = 2.0 * std::f64::consts::PI * f;
    let g = osc.gain(f);
    let mismatch = (g * g - 2.0 * g * (w * osc.delay_s(f)).cos() + 1.0).sqrt();
    let predicted = s40.amplitude * mismatch / std::f64::consts::SQRT_2;
    eprintln!("{} (b) 51 vs 40 rms {d:.4} deg, Eq. 12/13 predict {predicted:.4} deg at the table frequency", c.label);
    assert!(
        d < 1.25 * predicted + 3.0 * noise(c, "inc.mg2"),
        "{}: {d} vs {predicted}",
        c.label
    );
}

#[test]
fn humino_vert() {
    let c = case(
        SensorKind::Humino,
        TableKind::Vert,
        0.16,
        0.12,
        "humino",
        15,
    );
    inclinometer(&c);
}

#[test]
fn schinc_vert() {
    for (i, tf) in [0.11, 0.21, 0.31].into_iter().enumerate() {
        let c = case(
            SensorKind::Schinc,
            TableKind::Vert,
            0.16,
            tf,
            "schinc",
            16 + i as u64,
        );
        inclinometer(&c);
    }
}

/// 51 against its expected frame: the LSMP-2 reads 2.55/2.50 = 1.02 × the
/// specific force (its 131 Hz resonance adds < 1e-5). The regression
/// has the gain to ±0.003 (noise 0.005 m/s² against a
/// ≥ 0.4 m/s² signal over ~2000 points, plus the frame's 0.2 % error); after
/// the gain, the rest is the A/D noise and the frame's own error.
fn schacc_gain(c: &Case, expected_frame: usize) {
    let truth_gain = c.record.sensor["true_v_per_g"] / c.record.sensor["nominal_v_per_g"];
    let example = c.better.num("gain_vs_expected");
    let gain = c.better_regress(expected_frame, 51);
    let (d, a) = frame_diff(c, 51, expected_frame);
    let run = &c.better;
    let fx = remove_mean(run.f(expected_frame));
    let fy = remove_mean(run.f(51));
    let rest: Vec<f64> = fx.iter().zip(&fy).map(|(x, y)| y - gain * x).collect();
    let rest = rms(&rest);
    eprintln!(
        "{} (b) 51 vs {expected_frame}: rms {d:.5} (amp {a:.4}, noise {:.5}); gain {gain:.5}, {example:.5} from the example, true {truth_gain:.5}; rms after gain {rest:.5}",
        c.label,
        noise(c, "faac.mg2")
    );
    assert!(
        (gain - truth_gain).abs() < 0.003,
        "{}: gain {gain}",
        c.label
    );
    // After the gain: the A/D noise (+) the expected frame's own error, up
    // to 0.5 % of its amplitude (part (a) measures 0.1-0.5 %).
    let bound = 1.5 * noise(c, "faac.mg2").hypot(0.005 * a);
    assert!(rest < bound, "{}: {rest} ≥ {bound}", c.label);
}

/// Incidental-only lateral on the pitching table (~0.002-0.004 m/s²): the
/// port's frame 35 must be within 0.003 m/s² rms of the truth, below the
/// LSMP-2's 0.005 m/s² noise (the gyro package's is 0.01).
fn assert_incidental_35(c: &Case) {
    let (l35, _) = listing_35_37(&c.better);
    let (port, _) = check_c(c, 35, &l35, lat, At::Arm, "level lateral (incidental)");
    assert!(port < 0.003, "{}: frame 35 rms {port}", c.label);
}

#[test]
fn schacc_horiz() {
    let c = case(
        SensorKind::Schacc,
        TableKind::Horiz,
        0.12,
        0.31,
        "schacc",
        20,
    );
    assert_a(&c, 32, sfore, At::Arm, "strapdown fore-aft");
    schacc_gain(&c, 32);
    let (l32, l33) = listing_32_33(&c.better);
    check_c(&c, 32, &l32, sfore, At::Arm, "strapdown fore-aft");
    check_c(&c, 33, &l33, slat, At::Arm, "strapdown lateral");
}

#[test]
fn schacc_vert() {
    let c = case(
        SensorKind::Schacc,
        TableKind::Vert,
        0.16,
        0.20,
        "schacc",
        21,
    );
    // Frame 36 holds g·sin φ at the table frequency (0.20 Hz) and the
    // arm's centripetal term at 0.16 Hz; the Butterworth's delay differs
    // by a few ms between the two, so read at either it fits to well under
    // 1 %. Measured: 0.119 % at the arm's delay, 0.141 % at the table's;
    // asserted under 0.2 % each and within 0.05 % of each other.
    let (at_arm, _) = check_a(&c, 36, sfore, At::Arm, "strapdown fore-aft (arm delay)");
    let (at_table, _) = check_a(&c, 36, sfore, At::Table, "strapdown fore-aft");
    assert!(
        at_arm < 0.2 && at_table < 0.2 && (at_arm - at_table).abs() < 0.05,
        "{}: 36 against the truth: {at_arm:.3} % at the arm's delay, {at_table:.3} % at the table's",
        c.label
    );
    assert_a(&c, 36, sfore, At::Table, "strapdown fore-aft");
    assert_a(&c, 34, fore, At::Arm, "level fore-aft");
    schacc_gain(&c, 36);
    let (l35, l37) = listing_35_37(&c.better);
    let _ = l35;
    check_c(&c, 37, &l37, slat, At::Arm, "strapdown lateral");
    assert_incidental_35(&c);
}
