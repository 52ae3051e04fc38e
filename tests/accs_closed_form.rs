//! `accs` against the memo's closed forms. Frames 1 and 2 are built here
//! from exact motion; the ported macros run through a real session.

use magic::script::{Session, SessionOptions};
use rhai::Dynamic;
use std::f64::consts::PI;

const R: f64 = 0.7523;
const G: f64 = 9.8062;
const NUM: usize = 600;

struct Motion {
    omega0: f64,
    theta0_deg: f64,
    phi_amp_deg: f64,
    nu: f64,
    a: [f64; 8],
    b: [f64; 8],
}

/// Time of point p, as the sensor macros label it.
fn t(p: usize) -> f64 {
    p as f64 / 3.0
}

impl Motion {
    fn theta_deg(&self, p: usize) -> f64 {
        (self.theta0_deg + self.omega0 * t(p) * 180.0 / PI).rem_euclid(360.0)
    }
    fn phi_deg(&self, p: usize) -> f64 {
        self.phi_amp_deg * (self.nu * t(p)).sin()
    }
}

/// A session holding frames 1 and 2 of the motion, num, and the arrays a, b.
fn session_with(m: &Motion, plate: i64, incidental: bool) -> Session {
    let mut s = Session::new(SessionOptions::default()).expect("session");
    let _ = s
        .run_source("setup.rhai", &format!("expt({plate}, 1);"))
        .expect("expt");
    if !incidental {
        let _ = s
            .run_source(
                "zero.rhai",
                "ap0 = 0.0; be00 = 0.0; be0 = 0.0; ga00 = 0.0; ga0 = 0.0;",
            )
            .expect("zero");
    }
    {
        let mut ws = s.workspace_mut();
        ws.set_frame("test", 1, (1..=NUM).map(|p| m.theta_deg(p)).collect())
            .unwrap();
        ws.set_frame("test", 2, (1..=NUM).map(|p| m.phi_deg(p)).collect())
            .unwrap();
    }
    s.set_var("num", Dynamic::from_int(NUM as i64));
    let arr =
        |c: &[f64; 8]| Dynamic::from_array(c.iter().map(|&x| Dynamic::from_float(x)).collect());
    s.set_var("a", arr(&m.a));
    s.set_var("b", arr(&m.b));
    let _ = s
        .run_source("accs.rhai", &format!("accs({:e});", m.omega0))
        .expect("accs");
    s
}

fn frame(s: &Session, f: usize) -> Vec<f64> {
    s.workspace()
        .frame(f)
        .unwrap_or_else(|| panic!("frame {f} missing"))
        .values
        .clone()
}

/// Asserts frame f equals `expected(p)` over points 5..=NUM to `tol`.
fn check(s: &Session, f: usize, tol: f64, expected: impl Fn(usize) -> f64) {
    let values = frame(s, f);
    for p in 5..=NUM {
        let (got, want) = (values[p - 1], expected(p));
        assert!(
            (got - want).abs() <= tol,
            "frame {f}, point {p}: accs gives {got}, closed form {want}"
        );
    }
}

fn pure_motion() -> Motion {
    Motion {
        omega0: 0.740,
        theta0_deg: 37.0,
        phi_amp_deg: 19.7,
        nu: 0.837,
        a: [0.0; 8],
        b: [0.0; 8],
    }
}

#[test]
fn uniform_arm_and_pure_yaw_match_eq_2() {
    let m = pure_motion();
    let s = session_with(&m, 1, false);
    let rw2 = R * m.omega0 * m.omega0;
    // 1e-9 relative to the acceleration scale R w^2 (and to g for frame 30).
    let tol = 1e-9 * rw2;
    let th = |p| m.theta_deg(p).to_radians();
    let ph = |p| m.phi_deg(p).to_radians();
    // Lab frame, Eq. 1 differentiated twice (the overall minus sign of Eq. 3).
    check(&s, 24, tol, |p| -rw2 * th(p).sin());
    check(&s, 25, tol, |p| -rw2 * th(p).cos());
    // Eq. 2 rows: lateral, fore-aft, vertical.
    check(&s, 26, tol, |p| rw2 * th(p).sin() * ph(p).sin());
    check(&s, 27, tol, |p| -rw2 * th(p).sin() * ph(p).cos());
    check(&s, 30, 1e-9 * G, |p| -rw2 * th(p).cos() + G);
}

#[test]
fn uniform_arm_and_pure_pitch_match_eq_3_and_14() {
    let m = pure_motion();
    let s = session_with(&m, 0, false);
    let rw2 = R * m.omega0 * m.omega0;
    let th = |p| m.theta_deg(p).to_radians();
    let ph = |p| m.phi_deg(p).to_radians();
    // Strapdown fore-aft on the pitching table: Eq. 3's fore-aft row (with its
    // minus sign) plus the gravity component g sin(phi) of Eq. 15.
    check(&s, 36, 1e-9 * G, |p| {
        -rw2 * (th(p) + ph(p)).sin() + G * ph(p).sin()
    });
    // Eq. 3's vertical row plus g cos(phi).
    check(&s, 38, 1e-9 * G, |p| {
        -rw2 * (th(p) + ph(p)).cos() + G * ph(p).cos()
    });
    // Eq. 14: I = phi + y''/g, in degrees; y'' = -R w^2 sin(theta).
    check(&s, 40, 1e-9 * 20.0, |p| {
        m.phi_deg(p) + (-rw2 * th(p).sin() / G).to_degrees()
    });
    // The table's rate: derivative of phi = A sin(nu t) is A nu cos(nu t); the
    // fourth-order stencil at 3 Hz is good to (nu/3)^4/30 relative.
    let rate = |p: usize| m.phi_amp_deg * m.nu * (m.nu * t(p)).cos();
    // Within two points of the frame's end it falls back to the central
    // difference, good to (nu/3)^2/6.
    let stencil = (m.nu / 3.0).powi(4) / 30.0;
    let central = (m.nu / 3.0).powi(2) / 6.0;
    let d = frame(&s, 9);
    for p in 5..=NUM {
        let tol = if p + 2 <= NUM { stencil } else { central } * 1.5 * m.phi_amp_deg * m.nu;
        assert!(
            (d[p - 1] - rate(p)).abs() <= tol,
            "frame 9, point {p}: {} against {}",
            d[p - 1],
            rate(p)
        );
    }
}

#[test]
fn incidental_terms_and_fourier_series_match_eq_10() {
    let mut m = pure_motion();
    m.a = [0.012, -0.004, 0.002, 0.0, 0.001, 0.0, 0.0, -0.0005];
    m.b = [-0.008, 0.003, 0.0, 0.0015, 0.0, 0.0, 0.0007, 0.0];
    let s = session_with(&m, 1, true);
    // expt's horizontal-table, gyro-package parameters (Table 1).
    let (ap0, thap) = (0.0082, 114f64.to_radians());
    let (be0, thbe) = (0.0106, (-171f64).to_radians());
    let (ga0, thga) = (0.0020, (-21f64).to_radians());
    let (rx, rz) = (0.148, 0.020);
    let w0sq = m.omega0 * m.omega0;
    let th = |p| m.theta_deg(p).to_radians();
    // Eq. 6: (w - w0)/w0, and Eq. 8: w dw/dtheta / w0^2.
    let series = |p| {
        (1..=8)
            .map(|n| m.a[n - 1] * (n as f64 * th(p)).sin() + m.b[n - 1] * (n as f64 * th(p)).cos())
            .sum::<f64>()
    };
    let dseries = |p| {
        (1..=8)
            .map(|n| {
                let n_f = n as f64;
                n_f * m.a[n - 1] * (n_f * th(p)).cos() - n_f * m.b[n - 1] * (n_f * th(p)).sin()
            })
            .sum::<f64>()
    };
    check(&s, 22, 1e-12, series);
    check(&s, 23, 1e-12, dseries);
    // Eq. 10 with w^2 = w0^2 (1 + 2 series) (Eq. 7) and w dw/dtheta = w0^2 dseries
    // (Eq. 8). accs, as the listing, takes w0^2 in the incidental terms; the
    // difference is a product of two small terms, below 1e-4 of R w0^2.
    let w2 = |p| w0sq * (1.0 + 2.0 * series(p));
    let wdw = |p| w0sq * dseries(p);
    let d2x = |p| rz * w2(p) * be0 * (th(p) - thbe).sin();
    let d2y = |p| {
        -R * w2(p) * th(p).sin() + R * wdw(p) * th(p).cos()
            - rx * w2(p) * ap0 * (th(p) - thap).sin()
            + rz * w2(p) * ga0 * (th(p) - thga).sin()
    };
    let d2z = |p| {
        -R * w2(p) * th(p).cos() - R * wdw(p) * th(p).sin()
            + rx * w2(p) * be0 * (th(p) - thbe).sin()
    };
    let loose = 1e-4 * R * w0sq;
    check(&s, 20, loose, d2x);
    check(&s, 24, loose, d2y);
    check(&s, 25, loose, d2z);
    // And exactly, with w0^2 in the incidental terms as the listing has it.
    let exact = 1e-9 * R * w0sq;
    check(&s, 24, exact, |p| {
        -R * w2(p) * th(p).sin() + R * wdw(p) * th(p).cos() - rx * w0sq * ap0 * (th(p) - thap).sin()
            + rz * w0sq * ga0 * (th(p) - thga).sin()
    });
    check(&s, 25, exact, |p| {
        -R * w2(p) * th(p).cos() - R * wdw(p) * th(p).sin() + rx * w0sq * be0 * (th(p) - thbe).sin()
    });
    // The incidental angles themselves (Eq. 4), in degrees.
    check(&s, 16, 1e-12, |p| {
        (-0.0033 + ga0 * (th(p) - thga).sin()).to_degrees()
    });
    check(&s, 17, 1e-12, |p| {
        (-0.0011 + be0 * (th(p) - thbe).sin()).to_degrees()
    });
    check(&s, 4, 1e-12, |p| (ap0 * (th(p) - thap).sin()).to_degrees());
}

#[test]
fn accs_without_a_sensor_macro_says_what_is_missing() {
    let mut s = Session::new(SessionOptions::default()).unwrap();
    let err = s
        .run_source("x.rhai", "expt(1, 1);\naccs(0.74);")
        .unwrap_err();
    assert!(err.message.contains("variable num is not set"), "{err}");
    assert_eq!(err.location.as_ref().unwrap().file, "macros/accs.rhai");
    assert!(
        err.rendered.contains("in macro accs, called at x.rhai:2"),
        "{err}"
    );
}
