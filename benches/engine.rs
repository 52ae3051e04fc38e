//! Engine benchmarks (issue 2): per-command dispatch overhead through Rhai on
//! 1-point frames, and `accs` on 2048-point frames run as the Rhai macro
//! against the same sequence of engine calls made directly from Rust.
//!
//!     cargo bench --bench engine

mod common;

use common::median;
use magic::frames::Workspace;
use magic::script::{Session, SessionOptions};
use rhai::Dynamic;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

const G: f64 = 9.8062;

fn theta_phi(num: usize) -> (Vec<f64>, Vec<f64>) {
    let theta = (1..=num)
        .map(|p| (37.0 + 0.74 * p as f64 / 3.0 * 180.0 / PI).rem_euclid(360.0))
        .collect();
    let phi = (1..=num)
        .map(|p| 19.7 * (0.837 * p as f64 / 3.0).sin())
        .collect();
    (theta, phi)
}

const COEF_A: [f64; 8] = [0.012, -0.004, 0.002, 0.0, 0.001, 0.0, 0.0, -0.0005];
const COEF_B: [f64; 8] = [-0.008, 0.003, 0.0, 0.0015, 0.0, 0.0, 0.0007, 0.0];

fn session_for_accs(num: usize) -> Session {
    let mut s = Session::new(SessionOptions::default()).unwrap();
    let _ = s.run_source("expt.rhai", "expt(1, 1);").unwrap();
    let (theta, phi) = theta_phi(num);
    s.workspace_mut().set_frame("bench", 1, theta).unwrap();
    s.workspace_mut().set_frame("bench", 2, phi).unwrap();
    s.set_var("num", Dynamic::from_int(num as i64));
    let arr =
        |c: &[f64; 8]| Dynamic::from_array(c.iter().map(|&x| Dynamic::from_float(x)).collect());
    s.set_var("a", arr(&COEF_A));
    s.set_var("b", arr(&COEF_B));
    s
}

/// The macro `accs` as direct engine calls, step for step (with `expt(1, 1)`'s values).
fn accs_direct(ws: &mut Workspace, num: i64, freq: f64) -> magic::frames::FrameResult<()> {
    let (ap0, thap, be00, be0, thbe, ga00, ga0, thga, rx, rz) = (
        0.0082, 114.0, -0.0011, 0.0106, -171.0, -0.0033, 0.0020, -21.0, 0.148, 0.020,
    );
    let freqsq = freq * freq;
    let rbig = 0.7523;
    ws.point(3, num)?;
    ws.sinfr(1, 10, true)?;
    ws.cosfr(1, 11, true)?;
    ws.addc(1, -thga, 12)?;
    ws.sinfr(12, 12, true)?;
    ws.multc(12, ga0, 12)?;
    ws.move_frame(12, 21)?;
    ws.addc(12, ga00, 12)?;
    ws.multc(12, 180.0 / PI, 16)?;
    ws.add(2, 16, 6)?;
    ws.addc(1, -thbe, 13)?;
    ws.sinfr(13, 13, true)?;
    ws.multc(13, be0, 13)?;
    ws.move_frame(13, 19)?;
    ws.move_frame(13, 20)?;
    ws.addc(13, be00, 13)?;
    ws.multc(13, 180.0 / PI, 17)?;
    ws.move_frame(10, 14)?;
    ws.multc(14, freqsq * rbig, 14)?;
    ws.move_frame(11, 15)?;
    ws.multc(15, freqsq * rbig, 15)?;
    ws.addc(1, -thap, 18)?;
    ws.sinfr(18, 18, true)?;
    ws.multc(18, ap0, 3)?;
    ws.multc(3, 180.0 / PI, 4)?;
    ws.add(2, 4, 5)?;
    ws.multc(3, freqsq * rx, 18)?;
    ws.multc(19, freqsq * rx, 19)?;
    ws.multc(20, freqsq * rz, 20)?;
    ws.multc(21, freqsq * rz, 21)?;
    for (coef_sin, coef_cos, out) in [(COEF_A, COEF_B, 22), (COEF_B, COEF_A, 23)] {
        ws.move_frame(1, out)?;
        ws.multc(out, 0.0, out)?;
        for n in 1..=8 {
            let nf = n as f64;
            let (ks, kc) = if out == 22 {
                (coef_sin[n - 1], coef_cos[n - 1])
            } else {
                (-nf * coef_sin[n - 1], nf * coef_cos[n - 1])
            };
            ws.multc(1, nf, 26)?;
            ws.sinfr(26, 27, true)?;
            ws.multc(27, ks, 27)?;
            ws.add(27, out, out)?;
            ws.cosfr(26, 28, true)?;
            ws.multc(28, kc, 28)?;
            ws.add(28, out, out)?;
        }
    }
    ws.mult(14, 22, 24)?;
    ws.multc(24, -2.0, 24)?;
    ws.mult(15, 23, 26)?;
    ws.add(24, 26, 24)?;
    ws.sub(24, 14, 24)?;
    ws.sub(24, 18, 24)?;
    ws.add(24, 21, 24)?;
    ws.mult(15, 22, 25)?;
    ws.multc(25, -2.0, 25)?;
    ws.mult(14, 23, 26)?;
    ws.sub(25, 26, 25)?;
    ws.sub(25, 15, 25)?;
    ws.add(25, 19, 25)?;
    ws.sinfr(5, 8, true)?;
    ws.cosfr(5, 9, true)?;
    ws.mult(20, 9, 26)?;
    ws.mult(24, 8, 27)?;
    ws.sub(26, 27, 26)?;
    ws.mult(20, 8, 27)?;
    ws.mult(24, 9, 28)?;
    ws.add(27, 28, 27)?;
    ws.mult(16, 9, 28)?;
    ws.mult(17, 8, 29)?;
    ws.add(28, 29, 28)?;
    ws.mult(17, 9, 29)?;
    ws.mult(16, 8, 8)?;
    ws.sub(29, 8, 29)?;
    ws.derivx(2, 9)?;
    ws.multc(9, 3.0, 9)?;
    ws.sinfr(6, 8, true)?;
    ws.cosfr(6, 7, true)?;
    ws.addc(25, G, 30)?;
    ws.mult(12, 24, 31)?;
    ws.sub(30, 31, 31)?;
    ws.multc(28, PI / 180.0, 41)?;
    ws.mult(41, 30, 41)?;
    ws.add(27, 41, 32)?;
    ws.multc(29, PI / 180.0, 41)?;
    ws.mult(41, 30, 41)?;
    ws.add(26, 41, 33)?;
    ws.mult(3, 20, 34)?;
    ws.add(24, 34, 34)?;
    ws.mult(3, 24, 35)?;
    ws.sub(20, 35, 35)?;
    ws.mult(34, 7, 36)?;
    ws.mult(30, 8, 37)?;
    ws.add(36, 37, 36)?;
    ws.mult(30, 7, 38)?;
    ws.mult(24, 8, 37)?;
    ws.sub(38, 37, 38)?;
    ws.mult(4, 7, 39)?;
    ws.mult(17, 8, 37)?;
    ws.sub(39, 37, 39)?;
    ws.mult(13, 30, 37)?;
    ws.add(35, 37, 37)?;
    ws.multc(9, PI / 180.0, 8)?;
    ws.multc(34, 180.0 / PI / G, 40)?;
    ws.add(40, 6, 40)?;
    ws.point(5, num)?;
    ws.setto(5.0 / 3.0, num as f64 / 3.0)
}

fn main() {
    // 1. Dispatch: addc on a 1-point frame, 100 000 calls in a Rhai loop,
    // less the same loop with no call.
    let mut s = Session::new(SessionOptions::default()).unwrap();
    s.workspace_mut().set_frame("bench", 1, vec![1.0]).unwrap();
    let calls = 100_000;
    let with = s
        .compile(
            "loop.rhai",
            &format!("point(1, 1); for i in 0..{calls} {{ addc(1, 1.0, 2); }}"),
        )
        .unwrap();
    let without = s
        .compile("empty.rhai", &format!("for i in 0..{calls} {{ }}"))
        .unwrap();
    let mut per_call = Vec::new();
    for _ in 0..15 {
        let t0 = Instant::now();
        let _ = s.run_ast(&without).unwrap();
        let empty = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let _ = s.run_ast(&with).unwrap();
        per_call.push((t0.elapsed().as_secs_f64() - empty) / calls as f64);
    }
    // The same call made directly on the workspace, for the floor.
    let mut ws = Workspace::new();
    ws.set_frame("bench", 1, vec![1.0]).unwrap();
    ws.point(1, 1).unwrap();
    let t0 = Instant::now();
    for _ in 0..calls {
        ws.addc(black_box(1), black_box(1.0), 2).unwrap();
    }
    let direct_call = t0.elapsed().as_secs_f64() / calls as f64;
    let dispatch = median(per_call);
    println!("dispatch: addc on a 1-point frame via Rhai {:.3} µs/command; direct Rust {:.3} µs; Rhai overhead {:.3} µs", dispatch * 1e6, direct_call * 1e6, (dispatch - direct_call) * 1e6);

    // 2. accs on 2048-point frames: the Rhai macro against direct calls.
    let num = 2047;
    let mut s = session_for_accs(num);
    let accs = s.compile("accs-bench.rhai", "accs(0.74);").unwrap();
    let mut rhai_times = Vec::new();
    for _ in 0..50 {
        let t0 = Instant::now();
        let _ = s.run_ast(&accs).unwrap();
        rhai_times.push(t0.elapsed().as_secs_f64());
    }
    let rhai_accs = median(rhai_times);
    let (theta, phi) = theta_phi(num);
    let mut ws = Workspace::new();
    ws.set_frame("bench", 1, theta).unwrap();
    ws.set_frame("bench", 2, phi).unwrap();
    let mut direct_times = Vec::new();
    for _ in 0..50 {
        let t0 = Instant::now();
        accs_direct(&mut ws, num as i64, 0.74).unwrap();
        direct_times.push(t0.elapsed().as_secs_f64());
    }
    let direct_accs = median(direct_times);
    // Same numbers both ways: the benchmark compares like with like.
    let a = s.workspace().frame(36).unwrap().values.clone();
    let b = &ws.frame(36).unwrap().values;
    let worst = a
        .iter()
        .zip(b.iter())
        .skip(4)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-12,
        "the direct sequence differs from the macro by {worst}"
    );
    println!(
        "accs, 2048-point frames: Rhai macro {:.3} ms, direct engine calls {:.3} ms, ratio {:.2}",
        rhai_accs * 1e3,
        direct_accs * 1e3,
        rhai_accs / direct_accs
    );
}
