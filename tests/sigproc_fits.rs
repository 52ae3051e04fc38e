//! Issue 23's fits and stability commands against their peers' reference
//! values: NIST StRD certified values (linear: Norris, Pontius, Wampler1–5;
//! nonlinear: Misra1a, Chwirut2, Thurber, MGH09, BoxBOD, Eckerle4, Rat43
//! from both NIST start points), NBS14's 10- and 1000-point Allan
//! deviations (the values allantools' tests hold, from Stable32 / NIST SP
//! 1065 p. 107-108), and allantools / numpy.polyfit / scipy.stats.linregress /
//! scipy.optimize.curve_fit outputs recorded by
//! `tests/fixtures/sigproc/make_allan.py` in `tests/fixtures/sigproc/fits/`.
//! No Python is needed to run these tests.

// Indices pair the computed, certified and fixture arrays.
#![allow(clippy::needless_range_loop)]

mod common;

use common::SessionDirs as Dirs;

use common::fixtures::{self, assert_rel, rel_err as rel, rows};

use magic::dsp::allan::{self, DataType, Estimator, Taus};
use magic::dsp::curvefit::{curvefit_within, CurveFitOptions};
use magic::dsp::polyfit::{polyfit_full, CovMode};
use magic::frames::XAxis;
use magic::script::Session;
use rhai::Dynamic;

fn fixture(name: &str) -> String {
    fixtures::read(&format!("fits/{name}"))
}

fn put(s: &Session, frame: i64, values: &[f64], dx: f64) {
    s.workspace_mut()
        .put("test", frame, values.to_vec(), XAxis::uniform(0.0, dx, "s"))
        .unwrap();
}

fn run(s: &mut Session, script: &str) -> Dynamic {
    s.run_source("t.rhai", script)
        .unwrap_or_else(|e| panic!("{script}: {}", e.message))
}

fn num(v: &Dynamic) -> f64 {
    v.as_float()
        .or_else(|_| v.as_int().map(|i| i as f64))
        .unwrap_or_else(|_| panic!("{v} is not a number"))
}

fn map_num(m: &Dynamic, key: &str) -> f64 {
    let m = m.clone().cast::<rhai::Map>();
    num(m
        .get(key)
        .unwrap_or_else(|| panic!("no key {key} in {m:?}")))
}

fn array(v: &Dynamic) -> Vec<f64> {
    v.clone().into_array().unwrap().iter().map(num).collect()
}

// ---------------------------------------------------------------- Allan

/// NBS14's 10-point sets (NIST SP 1065 p. 107; allantools'
/// tests/nbs14/test_nbs14_10point.py): phase and its frequency.
const NBS14_PHASE: [f64; 10] = [
    0.00000, 103.11111, 123.22222, 157.33333, 166.44444, 48.55555, -96.33333, -2.22222, 111.88889,
    0.00000,
];
const NBS14_FREQ: [f64; 9] = [
    892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0,
];

#[test]
fn nbs14_ten_point_deviations_match_the_published_table() {
    // (estimator, σ(τ=1), σ(τ=2)); TOTDEV is SP 1065's doubly reflected one.
    let table = [
        (Estimator::Adev, 91.22945, 115.8082),
        (Estimator::Oadev, 91.22945, 85.95287),
        (Estimator::Mdev, 91.22945, 74.78849),
        (Estimator::Totdev, 91.22945, 93.90379),
        (Estimator::Hdev, 70.80608, 116.7980),
        (Estimator::Tdev, 52.67135, 86.35831),
        (Estimator::Ohdev, 70.80607, 85.61487),
    ];
    let taus = Taus::List(vec![1.0, 2.0]);
    for (est, t1, t2) in table {
        for (data, kind) in [
            (&NBS14_PHASE[..], DataType::Phase),
            (&NBS14_FREQ[..], DataType::Freq),
        ] {
            let d = allan::deviation(est, data, 1.0, kind, &taus).unwrap();
            assert_eq!(d.tau, [1.0, 2.0], "{est:?} {kind:?}");
            // allantools' tolerance for these tables: 1e-4 relative.
            assert_rel(&format!("{est:?} {kind:?} τ=1"), d.dev[0], t1, 1e-4);
            assert_rel(&format!("{est:?} {kind:?} τ=2"), d.dev[1], t2, 1e-4);
        }
    }
}

/// NBS14's 1000-point frequency set: the Park–Miller generator of NIST
/// SP 1065 p. 107, normalised to [0, 1].
fn nbs14_1000() -> Vec<f64> {
    let mut n = vec![1_234_567_890u64];
    for i in 0..999 {
        n.push(16807 * n[i] % 2_147_483_647);
    }
    assert_eq!(&n[1..4], [395_529_916, 1_209_410_747, 633_705_974]);
    n.iter().map(|&v| v as f64 / 2_147_483_647.0).collect()
}

#[test]
fn nbs14_thousand_point_deviations_match_the_published_table() {
    // SP 1065 p. 108 at τ = 1, 10, 100 (allantools' test_nbs14_1000point.py).
    let table = [
        (Estimator::Adev, [2.922319e-01, 9.965736e-02, 3.897804e-02]),
        (Estimator::Oadev, [2.922319e-01, 9.159953e-02, 3.241343e-02]),
        (Estimator::Mdev, [2.922319e-01, 6.172376e-02, 2.170921e-02]),
        (
            Estimator::Totdev,
            [2.922319e-01, 9.134743e-02, 3.406530e-02],
        ),
        (Estimator::Hdev, [2.943883e-01, 1.052754e-01, 3.910860e-02]),
        (Estimator::Tdev, [1.687202e-01, 3.563623e-01, 1.253382e-00]),
        (Estimator::Ohdev, [2.943883e-01, 9.581083e-02, 3.237638e-02]),
    ];
    let freq = nbs14_1000();
    let phase = allan::family::frequency_to_phase(&freq, 1.0, &Default::default()).unwrap();
    let taus = Taus::List(vec![1.0, 10.0, 100.0]);
    for (est, want) in table {
        for (data, kind) in [(&freq, DataType::Freq), (&phase, DataType::Phase)] {
            let d = allan::deviation(est, data, 1.0, kind, &taus).unwrap();
            for i in 0..3 {
                assert_rel(
                    &format!("{est:?} {kind:?} τ={}", d.tau[i]),
                    d.dev[i],
                    want[i],
                    1e-4,
                );
            }
        }
    }
}

#[test]
fn every_estimator_matches_allantools_on_every_grid() {
    let data: Vec<f64> = fixture("allan_data.txt")
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let list = Taus::List(vec![0.5, 1.25, 1.5, 3.5, 3.7, 10.0, 50.0, 1000.0]);
    let mut checked = 0;
    for est in Estimator::ALL {
        let text = fixture(&format!("allan_{}.txt", est.name()));
        for kind in [DataType::Freq, DataType::Phase] {
            let k = if kind == DataType::Freq {
                "freq"
            } else {
                "phase"
            };
            for (label, taus, d) in [
                ("octave", Taus::Octave, &data[..]),
                ("decade", Taus::Decade, &data[..]),
                ("list", list.clone(), &data[..]),
                ("all40", Taus::All, &data[..40]),
            ] {
                let want = rows(&text, &format!("{k}-{label}"));
                let got = allan::deviation(est, d, 2.0, kind, &taus).unwrap();
                let what = format!("{} {k}-{label}", est.name());
                assert_eq!(got.tau.len(), want.len(), "{what}: τ count {:?}", got.tau);
                for (i, w) in want.iter().enumerate() {
                    assert_rel(&format!("{what} τ"), got.tau[i], w[0], 1e-15);
                    assert_rel(&format!("{what} dev τ={}", w[0]), got.dev[i], w[1], 1e-10);
                    assert_rel(&format!("{what} err τ={}", w[0]), got.err[i], w[2], 1e-10);
                    assert_eq!(got.n[i], w[3], "{what} n τ={}", w[0]);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 600, "{checked}");
}

#[test]
fn the_script_commands_store_taus_deviations_and_errors() {
    let d = Dirs::new("sigproc-fits", "allan-script");
    let mut s = d.session();
    // The 10-point phase set at 1 s, and the 9-point frequency set.
    put(&s, 1, &NBS14_PHASE, 1.0);
    put(&s, 2, &NBS14_FREQ, 1.0);
    let n = run(
        &mut s,
        "oadev(1, 3, 4, #{taus: [1, 2], err: 5}) + \
         oadev(2, 6, 7, #{data_type: \"freq\", taus: [1.0, 2.0]})",
    );
    assert_eq!(num(&n), 4.0);
    let ws = s.workspace();
    let (dev, tau, err) = (
        &ws.frame(3).unwrap().values,
        &ws.frame(4).unwrap().values,
        &ws.frame(5).unwrap().values,
    );
    assert_eq!(tau, &[1.0, 2.0]);
    assert_rel("oadev τ=2", dev[1], 85.95287, 1e-4);
    // err = dev/√n, n = N − 2m = 6 at τ = 2.
    assert_rel("oadev err", err[1], dev[1] / 6f64.sqrt(), 1e-14);
    assert_rel("freq oadev", ws.frame(6).unwrap().values[1], 85.95287, 1e-4);
    drop(ws);
    // The rate option: the same samples at 10 Hz give τ ten times smaller.
    let _ = run(&mut s, "mtie(1, 3, 4, #{rate: 10.0, taus: \"all\"})");
    assert_rel(
        "mtie τ",
        s.workspace().frame(4).unwrap().values[0],
        0.1,
        1e-15,
    );
    // Three frequency samples are four phase points: OADEV at τ0 has n = 2.
    put(&s, 8, &[1.0, 3.0, 2.0], 1.0);
    assert_eq!(
        num(&run(&mut s, "oadev(8, 3, 4, #{data_type: \"freq\"})")),
        1.0
    );
    // Bad options are errors naming the command and the option.
    for (script, want) in [
        ("adev(1, 3, 4, #{tau: 1})", "adev: unknown option `tau`"),
        (
            "hdev(1, 3, 4, #{data_type: \"time\"})",
            "hdev: data_type must be",
        ),
        (
            "mdev(1, 3, 3)",
            "mdev: the deviation and τ frames are both 3",
        ),
        (
            "totdev(8, 3, 4, #{taus: [100.0]})",
            "totdev: 3 phase samples: no averaging time",
        ),
    ] {
        let e = s.run_source("bad.rhai", script).unwrap_err().message;
        assert!(e.starts_with(want), "{script}: {e}");
    }
}

// ---------------------------------------------------------------- linear

/// NIST StRD Norris (Norris.dat): (y, x).
const NORRIS: [(f64, f64); 36] = [
    (0.1, 0.2),
    (338.8, 337.4),
    (118.1, 118.2),
    (888.0, 884.6),
    (9.2, 10.1),
    (228.1, 226.5),
    (668.5, 666.3),
    (998.5, 996.3),
    (449.1, 448.6),
    (778.9, 777.0),
    (559.2, 558.2),
    (0.3, 0.4),
    (0.1, 0.6),
    (778.1, 775.5),
    (668.8, 666.9),
    (339.3, 338.0),
    (448.9, 447.5),
    (10.8, 11.6),
    (557.7, 556.0),
    (228.3, 228.1),
    (998.0, 995.8),
    (888.8, 887.6),
    (119.6, 120.2),
    (0.3, 0.3),
    (0.6, 0.3),
    (557.6, 556.8),
    (339.3, 339.1),
    (888.0, 887.2),
    (998.5, 999.0),
    (778.9, 779.0),
    (10.2, 11.1),
    (117.6, 118.3),
    (228.9, 229.2),
    (668.4, 669.1),
    (449.2, 448.9),
    (0.2, 0.5),
];

#[test]
fn norris_by_regress_and_polyfit_meets_the_certified_values() {
    let (y, x): (Vec<f64>, Vec<f64>) = NORRIS.iter().copied().unzip();
    let d = Dirs::new("sigproc-fits", "norris");
    let mut s = d.session();
    put(&s, 1, &x, 1.0);
    put(&s, 2, &y, 1.0);
    let r = run(&mut s, "point(1, 36); regress(1, 2)");
    // Certified: B0 −0.262323073774029 (sd 0.232818234301152),
    // B1 1.00211681802045 (sd 0.429796848199937E-03).
    assert_rel("slope", map_num(&r, "slope"), 1.00211681802045, 1e-12);
    assert_rel(
        "intercept",
        map_num(&r, "intercept"),
        -0.262323073774029,
        1e-10,
    );
    assert_rel(
        "stderr",
        map_num(&r, "stderr"),
        0.429796848199937e-03,
        1e-10,
    );
    assert_rel(
        "intercept_stderr",
        map_num(&r, "intercept_stderr"),
        0.232818234301152,
        1e-10,
    );
    let f = run(&mut s, "polyfit(2, 1, #{x: 1, cov: true})");
    let m = f.clone().cast::<rhai::Map>();
    let p = array(&m["p"]);
    let cov: Vec<Vec<f64>> = m["cov"]
        .clone()
        .into_array()
        .unwrap()
        .iter()
        .map(array)
        .collect();
    assert_rel("polyfit B1", p[0], 1.00211681802045, 1e-12);
    assert_rel("polyfit B0", p[1], -0.262323073774029, 1e-10);
    assert_rel(
        "polyfit sd B1",
        cov[0][0].sqrt(),
        0.429796848199937e-03,
        1e-10,
    );
    assert_rel("polyfit sd B0", cov[1][1].sqrt(), 0.232818234301152, 1e-10);
}

/// NIST StRD Pontius (Pontius.dat): y for x = 150000·k, k = 1 … 20, twice.
const PONTIUS_Y: [f64; 40] = [
    0.11019, 0.21956, 0.32949, 0.43899, 0.54803, 0.65694, 0.76562, 0.87487, 0.98292, 1.09146,
    1.20001, 1.30822, 1.41599, 1.52399, 1.63194, 1.73947, 1.84646, 1.95392, 2.06128, 2.16844,
    0.11052, 0.22018, 0.32939, 0.43886, 0.54798, 0.65739, 0.76596, 0.87474, 0.98300, 1.09150,
    1.20004, 1.30818, 1.41613, 1.52408, 1.63159, 1.73965, 1.84696, 1.95445, 2.06177, 2.16829,
];

/// Certified (B_i, sd_i) checked on a polyfit, B0 first.
fn check_certified(name: &str, x: &[f64], y: &[f64], cert: &[(f64, f64)], tol_p: f64, tol_sd: f64) {
    let deg = cert.len() - 1;
    let f = polyfit_full(x, y, None, deg, CovMode::Scaled).unwrap();
    let cov = f.cov.unwrap();
    for (i, (b, sd)) in cert.iter().enumerate() {
        let k = deg - i; // NumPy order: highest power first
        assert_rel(&format!("{name} B{i}"), f.p[k], *b, tol_p);
        let got_sd = cov[k][k].max(0.0).sqrt();
        if *sd == 0.0 {
            // Exact data: the certified sd is 0; ours is rounding only.
            assert!(
                got_sd <= 1e-9 * b.abs().max(1.0),
                "{name} sd B{i}: {got_sd:e}"
            );
        } else {
            assert_rel(&format!("{name} sd B{i}"), got_sd, *sd, tol_sd);
        }
    }
}

#[test]
fn pontius_and_wampler_by_polyfit_meet_the_certified_values() {
    let x: Vec<f64> = (0..40).map(|i| 150000.0 * (1 + i % 20) as f64).collect();
    check_certified(
        "Pontius",
        &x,
        &PONTIUS_Y,
        &[
            (0.673565789473684E-03, 0.107938612033077E-03),
            (0.732059160401003E-06, 0.157817399981659E-09),
            (-0.316081871345029E-14, 0.486652849992036E-16),
        ],
        1e-9,
        1e-8,
    );
    // Wampler1 and 2 are exact polynomials in x = 0 … 20 (the NIST files
    // list their values): every B_i certified 1 (resp. 10^−i), sd 0.
    let x: Vec<f64> = (0..21).map(|i| i as f64).collect();
    let w1: Vec<f64> = x.iter().map(|x| (0..6).map(|k| x.powi(k)).sum()).collect();
    let ones = [(1.0, 0.0); 6];
    check_certified("Wampler1", &x, &w1, &ones, 1e-8, 0.0);
    let w2: Vec<f64> = x
        .iter()
        .map(|x| (0..6).map(|k| (0.1 * x).powi(k)).sum())
        .collect();
    let tenths: Vec<(f64, f64)> = (0..6).map(|k| (0.1f64.powi(k), 0.0)).collect();
    check_certified("Wampler2", &x, &w2, &tenths, 1e-8, 0.0);
    // Wampler3–5: the same polynomial plus ever larger generated noise.
    let w3 = [
        760.0, -2042.0, 2111.0, -1684.0, 3888.0, 1858.0, 11379.0, 17560.0, 39287.0, 64382.0,
        113159.0, 175108.0, 273291.0, 400186.0, 581243.0, 811568.0, 1121004.0, 1506550.0,
        2002767.0, 2611612.0, 3369180.0,
    ];
    let sd3 = [
        2152.32624678170,
        2363.55173469681,
        779.343524331583,
        101.475507550350,
        5.64566512170752,
        0.112324854679312,
    ];
    let w4 = [
        75901.0, -204794.0, 204863.0, -204436.0, 253665.0, -200894.0, 214131.0, -185192.0,
        221249.0, -138370.0, 315911.0, -27644.0, 455253.0, 197434.0, 783995.0, 608816.0, 1370781.0,
        1303798.0, 2205519.0, 2408860.0, 3444321.0,
    ];
    let w5 = [
        7590001.0,
        -20479994.0,
        20480063.0,
        -20479636.0,
        25231365.0,
        -20476094.0,
        20489331.0,
        -20460392.0,
        18417449.0,
        -20413570.0,
        20591111.0,
        -20302844.0,
        18651453.0,
        -20077766.0,
        21059195.0,
        -19666384.0,
        26348481.0,
        -18971402.0,
        22480719.0,
        -17866340.0,
        10958421.0,
    ];
    for (name, y, scale) in [
        ("Wampler3", &w3, 1.0),
        ("Wampler4", &w4, 100.0),
        ("Wampler5", &w5, 10000.0),
    ] {
        let cert: Vec<(f64, f64)> = sd3.iter().map(|sd| (1.0, sd * scale)).collect();
        check_certified(name, &x, y, &cert, 1e-6, 1e-8);
    }
}

#[test]
fn polyfit_and_regress_match_numpy_and_scipy() {
    let text = fixture("polyfit_cov.txt");
    let data = rows(&text, "data");
    let (x, y, w): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        data.iter().map(|r| r[0]).collect(),
        data.iter().map(|r| r[1]).collect(),
        data.iter().map(|r| r[2]).collect(),
    );
    let check = |tag: &str, got: &[Vec<f64>], tol: f64| {
        let want = rows(&text, tag);
        for (i, row) in want.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert_rel(&format!("{tag}[{i}][{j}]"), got[i][j], *v, tol);
            }
        }
    };
    // numpy's SVD solve and our QR agree to ~1e-12 on this well-posed fit.
    let f = polyfit_full(&x, &y, Some(&w), 3, CovMode::Scaled).unwrap();
    check("p", std::slice::from_ref(&f.p), 1e-11);
    check("cov", f.cov.as_ref().unwrap(), 1e-10);
    let f = polyfit_full(&x, &y, Some(&w), 3, CovMode::Unscaled).unwrap();
    check("unscaled", f.cov.as_ref().unwrap(), 1e-10);
    let f = polyfit_full(&x, &y, None, 2, CovMode::Scaled).unwrap();
    check("p2", std::slice::from_ref(&f.p), 1e-11);
    check("cov2", f.cov.as_ref().unwrap(), 1e-10);
    // The same through the script, x and w as frames.
    let d = Dirs::new("sigproc-fits", "polyfit");
    let mut s = d.session();
    put(&s, 1, &x, 1.0);
    put(&s, 2, &y, 1.0);
    put(&s, 3, &w, 1.0);
    let m = run(&mut s, "polyfit(2, 3, #{x: 1, w: 3, cov: true})").cast::<rhai::Map>();
    check("p", &[array(&m["p"])], 1e-11);
    let e = s
        .run_source("bad.rhai", "polyfit(2, 3, #{x: 1, weights: 3})")
        .unwrap_err()
        .message;
    assert!(e.starts_with("polyfit: unknown option `weights`"), "{e}");

    let text = fixture("linregress.txt");
    let data = rows(&text, "data");
    let want = &rows(&text, "result")[0];
    let (lx, ly): (Vec<f64>, Vec<f64>) = data.iter().map(|r| (r[0], r[1])).unzip();
    put(&s, 4, &lx, 1.0);
    put(&s, 5, &ly, 1.0);
    let r = run(&mut s, "point(1, 50); regress(4, 5)");
    for (key, w) in ["slope", "intercept", "r", "stderr", "intercept_stderr"]
        .iter()
        .zip(want)
    {
        assert_rel(key, map_num(&r, key), *w, 1e-12);
    }
}

// ---------------------------------------------------------------- nonlinear

type Model = fn(f64, &[f64]) -> f64;

struct Nist {
    name: &'static str,
    model: Model,
    /// (y, x) as the NIST files list them.
    data: &'static [(f64, f64)],
    start1: &'static [f64],
    start2: &'static [f64],
    certified: &'static [(f64, f64)],
    rss: f64,
}

const MISRA1A: &[(f64, f64)] = &[
    (10.07, 77.6),
    (14.73, 114.9),
    (17.94, 141.1),
    (23.93, 190.8),
    (29.61, 239.9),
    (35.18, 289.0),
    (40.02, 332.8),
    (44.82, 378.4),
    (50.76, 434.8),
    (55.05, 477.3),
    (61.01, 536.8),
    (66.40, 593.1),
    (75.47, 689.1),
    (81.78, 760.0),
];

const CHWIRUT2: &[(f64, f64)] = &[
    (92.9000, 0.500),
    (57.1000, 1.000),
    (31.0500, 1.750),
    (11.5875, 3.750),
    (8.0250, 5.750),
    (63.6000, 0.875),
    (21.4000, 2.250),
    (14.2500, 3.250),
    (8.4750, 5.250),
    (63.8000, 0.750),
    (26.8000, 1.750),
    (16.4625, 2.750),
    (7.1250, 4.750),
    (67.3000, 0.625),
    (41.0000, 1.250),
    (21.1500, 2.250),
    (8.1750, 4.250),
    (81.5000, 0.500),
    (13.1200, 3.000),
    (59.9000, 0.750),
    (14.6200, 3.000),
    (32.9000, 1.500),
    (5.4400, 6.000),
    (12.5600, 3.000),
    (5.4400, 6.000),
    (32.0000, 1.500),
    (13.9500, 3.000),
    (75.8000, 0.500),
    (20.0000, 2.000),
    (10.4200, 4.000),
    (59.5000, 0.750),
    (21.6700, 2.000),
    (8.5500, 5.000),
    (62.0000, 0.750),
    (20.2000, 2.250),
    (7.7600, 3.750),
    (3.7500, 5.750),
    (11.8100, 3.000),
    (54.7000, 0.750),
    (23.7000, 2.500),
    (11.5500, 4.000),
    (61.3000, 0.750),
    (17.7000, 2.500),
    (8.7400, 4.000),
    (59.2000, 0.750),
    (16.3000, 2.500),
    (8.6200, 4.000),
    (81.0000, 0.500),
    (4.8700, 6.000),
    (14.6200, 3.000),
    (81.7000, 0.500),
    (17.1700, 2.750),
    (81.3000, 0.500),
    (28.9000, 1.750),
];

const THURBER: &[(f64, f64)] = &[
    (80.574, -3.067),
    (84.248, -2.981),
    (87.264, -2.921),
    (87.195, -2.912),
    (89.076, -2.840),
    (89.608, -2.797),
    (89.868, -2.702),
    (90.101, -2.699),
    (92.405, -2.633),
    (95.854, -2.481),
    (100.696, -2.363),
    (101.060, -2.322),
    (401.672, -1.501),
    (390.724, -1.460),
    (567.534, -1.274),
    (635.316, -1.212),
    (733.054, -1.100),
    (759.087, -1.046),
    (894.206, -0.915),
    (990.785, -0.714),
    (1090.109, -0.566),
    (1080.914, -0.545),
    (1122.643, -0.400),
    (1178.351, -0.309),
    (1260.531, -0.109),
    (1273.514, -0.103),
    (1288.339, 0.010),
    (1327.543, 0.119),
    (1353.863, 0.377),
    (1414.509, 0.790),
    (1425.208, 0.963),
    (1421.384, 1.006),
    (1442.962, 1.115),
    (1464.350, 1.572),
    (1468.705, 1.841),
    (1447.894, 2.047),
    (1457.628, 2.200),
];

const MGH09: &[(f64, f64)] = &[
    (1.957000E-01, 4.000000E+00),
    (1.947000E-01, 2.000000E+00),
    (1.735000E-01, 1.000000E+00),
    (1.600000E-01, 5.000000E-01),
    (8.440000E-02, 2.500000E-01),
    (6.270000E-02, 1.670000E-01),
    (4.560000E-02, 1.250000E-01),
    (3.420000E-02, 1.000000E-01),
    (3.230000E-02, 8.330000E-02),
    (2.350000E-02, 7.140000E-02),
    (2.460000E-02, 6.250000E-02),
];

const BOXBOD: &[(f64, f64)] = &[
    (109.0, 1.0),
    (149.0, 2.0),
    (149.0, 3.0),
    (191.0, 5.0),
    (213.0, 7.0),
    (224.0, 10.0),
];

const ECKERLE4: &[(f64, f64)] = &[
    (0.0001575, 400.0),
    (0.0001699, 405.0),
    (0.000235, 410.0),
    (0.0003102, 415.0),
    (0.0004917, 420.0),
    (0.000871, 425.0),
    (0.0017418, 430.0),
    (0.00464, 435.0),
    (0.0065895, 436.5),
    (0.0097302, 438.0),
    (0.0149002, 439.5),
    (0.023731, 441.0),
    (0.0401683, 442.5),
    (0.0712559, 444.0),
    (0.1264458, 445.5),
    (0.2073413, 447.0),
    (0.2902366, 448.5),
    (0.3445623, 450.0),
    (0.3698049, 451.5),
    (0.3668534, 453.0),
    (0.3106727, 454.5),
    (0.2078154, 456.0),
    (0.1164354, 457.5),
    (0.0616764, 459.0),
    (0.03372, 460.5),
    (0.0194023, 462.0),
    (0.0117831, 463.5),
    (0.0074357, 465.0),
    (0.0022732, 470.0),
    (0.00088, 475.0),
    (0.0004579, 480.0),
    (0.0002345, 485.0),
    (0.0001586, 490.0),
    (0.0001143, 495.0),
    (0.000071, 500.0),
];

const RAT43: &[(f64, f64)] = &[
    (16.08, 1.0),
    (33.83, 2.0),
    (65.80, 3.0),
    (97.20, 4.0),
    (191.55, 5.0),
    (326.20, 6.0),
    (386.87, 7.0),
    (520.53, 8.0),
    (590.03, 9.0),
    (651.92, 10.0),
    (724.93, 11.0),
    (699.56, 12.0),
    (689.96, 13.0),
    (637.56, 14.0),
    (717.41, 15.0),
];

const NIST: &[Nist] = &[
    Nist {
        name: "Misra1a",
        model: |x, b| b[0] * (1.0 - (-b[1] * x).exp()),
        data: MISRA1A,
        start1: &[500.0, 1e-4],
        start2: &[250.0, 5e-4],
        certified: &[
            (2.3894212918E+02, 2.7070075241E+00),
            (5.5015643181E-04, 7.2668688436E-06),
        ],
        rss: 1.2455138894E-01,
    },
    Nist {
        name: "Chwirut2",
        model: |x, b| (-b[0] * x).exp() / (b[1] + b[2] * x),
        data: CHWIRUT2,
        start1: &[0.1, 0.01, 0.02],
        start2: &[0.15, 0.008, 0.010],
        certified: &[
            (1.6657666537E-01, 3.8303286810E-02),
            (5.1653291286E-03, 6.6621605126E-04),
            (1.2150007096E-02, 1.5304234767E-03),
        ],
        rss: 5.1304802941E+02,
    },
    Nist {
        name: "Thurber",
        model: |x, b| {
            (b[0] + b[1] * x + b[2] * x * x + b[3] * x * x * x)
                / (1.0 + b[4] * x + b[5] * x * x + b[6] * x * x * x)
        },
        data: THURBER,
        start1: &[1000.0, 1000.0, 400.0, 40.0, 0.7, 0.3, 0.03],
        start2: &[1300.0, 1500.0, 500.0, 75.0, 1.0, 0.4, 0.05],
        certified: &[
            (1.2881396800E+03, 4.6647963344E+00),
            (1.4910792535E+03, 3.9571156086E+01),
            (5.8323836877E+02, 2.8698696102E+01),
            (7.5416644291E+01, 5.5675370270E+00),
            (9.6629502864E-01, 3.1333340687E-02),
            (3.9797285797E-01, 1.4984928198E-02),
            (4.9727297349E-02, 6.5842344623E-03),
        ],
        rss: 5.6427082397E+03,
    },
    Nist {
        name: "MGH09",
        model: |x, b| b[0] * (x * x + x * b[1]) / (x * x + x * b[2] + b[3]),
        data: MGH09,
        start1: &[25.0, 39.0, 41.5, 39.0],
        start2: &[0.25, 0.39, 0.415, 0.39],
        certified: &[
            (1.9280693458E-01, 1.1435312227E-02),
            (1.9128232873E-01, 1.9633220911E-01),
            (1.2305650693E-01, 8.0842031232E-02),
            (1.3606233068E-01, 9.0025542308E-02),
        ],
        rss: 3.0750560385E-04,
    },
    Nist {
        name: "BoxBOD",
        model: |x, b| b[0] * (1.0 - (-b[1] * x).exp()),
        data: BOXBOD,
        start1: &[1.0, 1.0],
        start2: &[100.0, 0.75],
        certified: &[
            (2.1380940889E+02, 1.2354515176E+01),
            (5.4723748542E-01, 1.0455993237E-01),
        ],
        rss: 1.1680088766E+03,
    },
    Nist {
        name: "Eckerle4",
        model: |x, b| (b[0] / b[1]) * (-0.5 * ((x - b[2]) / b[1]).powi(2)).exp(),
        data: ECKERLE4,
        start1: &[1.0, 10.0, 500.0],
        start2: &[1.5, 5.0, 450.0],
        certified: &[
            (1.5543827178E+00, 1.5408051163E-02),
            (4.0888321754E+00, 4.6803020753E-02),
            (4.5154121844E+02, 4.6800518816E-02),
        ],
        rss: 1.4635887487E-03,
    },
    Nist {
        name: "Rat43",
        model: |x, b| b[0] / (1.0 + (b[1] - b[2] * x).exp()).powf(1.0 / b[3]),
        data: RAT43,
        start1: &[100.0, 10.0, 1.0, 1.0],
        start2: &[700.0, 5.0, 0.75, 1.3],
        certified: &[
            (6.9964151270E+02, 1.6302297817E+01),
            (5.2771253025E+00, 2.0828735829E+00),
            (7.5962938329E-01, 1.9566123451E-01),
            (1.2792483859E+00, 6.8761936385E-01),
        ],
        rss: 8.7864049080E+03,
    },
];

/// Runs one NIST problem from one start; the failures, if any.
fn nist_fit(p: &Nist, start: &[f64]) -> Vec<String> {
    let (y, x): (Vec<f64>, Vec<f64>) = p.data.iter().copied().unzip();
    let mut model = |x: f64, b: &[f64]| Ok((p.model)(x, b));
    let opts = CurveFitOptions {
        maxfev: Some(5000),
        ..Default::default()
    };
    let mut bad = Vec::new();
    let fit = match curvefit_within(&mut model, &x, &y, start, &opts, &Default::default()) {
        Ok(f) => f,
        Err(e) => return vec![format!("{} from {start:?}: {e}", p.name)],
    };
    let rss = fit.residual_rms.powi(2) * y.len() as f64;
    if rel(rss, p.rss) > 1e-6 {
        bad.push(format!(
            "{} from {start:?}: RSS {rss:e} vs {:e}",
            p.name, p.rss
        ));
    }
    let Some(cov) = fit.cov else {
        bad.push(format!(
            "{} from {start:?}: no covariance; p {:?}",
            p.name, fit.p
        ));
        return bad;
    };
    for (i, (b, sd)) in p.certified.iter().enumerate() {
        // NIST's expectation: the certified digits, about 6 significant for
        // the parameters (their LRE ≥ 6) and 4 or more for the errors,
        // whose Jacobian here is by forward differences.
        if rel(fit.p[i], *b) > 1e-6 {
            bad.push(format!(
                "{} from {start:?}: b{} {:e} vs {b:e}",
                p.name,
                i + 1,
                fit.p[i]
            ));
        }
        let got_sd = cov[i][i].sqrt();
        if rel(got_sd, *sd) > 1e-4 {
            bad.push(format!(
                "{} from {start:?}: sd b{} {got_sd:e} vs {sd:e}",
                p.name,
                i + 1
            ));
        }
    }
    bad
}

#[test]
fn nist_nonlinear_problems_meet_the_certified_values_from_both_starts() {
    let mut bad = Vec::new();
    for p in NIST {
        for start in [p.start1, p.start2] {
            if p.name == "BoxBOD" && start == p.start1 {
                continue; // below: Levenberg–Marquardt's known plateau
            }
            bad.extend(nist_fit(p, start));
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
    // BoxBOD from (1, 1): b2 runs off to where exp(−b2·x) is 0 at every x,
    // the model is the constant b1 and the best b1 is the mean of y, 172.5;
    // the Jacobian's b2 column vanishes, so no covariance. scipy 1.17's
    // curve_fit ends at the same point ([172.5, 110.95], cov inf with an
    // OptimizeWarning): the same method, the same answer.
    let (y, x): (Vec<f64>, Vec<f64>) = BOXBOD.iter().copied().unzip();
    let mut model = |x: f64, b: &[f64]| Ok(b[0] * (1.0 - (-b[1] * x).exp()));
    let fit = curvefit_within(
        &mut model,
        &x,
        &y,
        &[1.0, 1.0],
        &Default::default(),
        &Default::default(),
    )
    .unwrap();
    assert_rel("BoxBOD plateau b1", fit.p[0], 172.5, 1e-12);
    assert!(fit.p[1] > 50.0 && fit.cov.is_none(), "{fit:?}");
}

#[test]
fn curvefit_through_the_script_fits_misra1a_with_an_x_frame() {
    let d = Dirs::new("sigproc-fits", "curvefit");
    let mut s = d.session();
    let (y, x): (Vec<f64>, Vec<f64>) = MISRA1A.iter().copied().unzip();
    put(&s, 1, &y, 1.0);
    put(&s, 2, &x, 1.0);
    let m = run(
        &mut s,
        "curvefit(|x, p| p[0] * (1.0 - exp(-p[1] * x)), 1, [500.0, 0.0001], #{x: 2})",
    )
    .cast::<rhai::Map>();
    let p = array(&m["p"]);
    assert_rel("b1", p[0], 2.3894212918E+02, 1e-6);
    assert_rel("b2", p[1], 5.5015643181E-04, 1e-6);
    let cov: Vec<Vec<f64>> = m["cov"]
        .clone()
        .into_array()
        .unwrap()
        .iter()
        .map(array)
        .collect();
    assert_rel("sd b1", cov[0][0].sqrt(), 2.7070075241E+00, 1e-4);
    let rms = num(&m["residual_rms"]);
    assert_rel("rss", rms * rms * 14.0, 1.2455138894E-01, 1e-6);
    assert!(num(&m["nfev"]) >= 3.0);
    for (script, want) in [
        (
            "curvefit(|x, p| p[0] * x, 1, [20.0], #{bounds: [0.0, 10.0]})",
            "curvefit: p0[0] = 20 lies outside its bounds 0 … 10",
        ),
        (
            "curvefit(|x, p| p[0] * x, 1, [1.0], #{bounds: [[0.0, 1.0], 10.0]})",
            "curvefit: the lower bounds hold 2 values for 1 parameters",
        ),
        (
            "curvefit(|x, p| p[0] * exp(p[1] * x), 1, [1.0, 1.0], #{x: 2, maxfev: 3})",
            "curvefit: ",
        ),
        (
            "curvefit(|x, p| \"text\", 1, [1.0])",
            "curvefit: the model returned string",
        ),
        (
            "curvefit(|x, p| p[0] * x, 1, [1.0], #{sigmas: 2})",
            "curvefit: unknown option `sigmas`",
        ),
    ] {
        let e = s.run_source("bad.rhai", script).unwrap_err().message;
        assert!(e.starts_with(want), "{script}: {e}");
    }
}

#[test]
fn curvefit_matches_scipy_curve_fit_with_and_without_sigma() {
    let text = fixture("curve_fit.txt");
    let data = rows(&text, "data");
    let x: Vec<f64> = data.iter().map(|r| r[0]).collect();
    let y: Vec<f64> = data.iter().map(|r| r[1]).collect();
    let s: Vec<f64> = data.iter().map(|r| r[2]).collect();
    let mut model = |x: f64, p: &[f64]| Ok(p[0] * (-p[1] * x).exp() + p[2]);
    for (tag, sigma, absolute) in [
        ("plain", None, false),
        ("sigma", Some(s.clone()), false),
        ("absolute", Some(s.clone()), true),
    ] {
        let opts = CurveFitOptions {
            sigma,
            absolute_sigma: absolute,
            maxfev: None,
            bounds: None,
        };
        let fit = curvefit_within(
            &mut model,
            &x,
            &y,
            &[1.0, 1.0, 0.0],
            &opts,
            &Default::default(),
        )
        .unwrap();
        let want_p = &rows(&text, &format!("{tag}_p"))[0];
        for i in 0..3 {
            // scipy stops at xtol 1.49e-8; we go to machine precision.
            assert_rel(&format!("{tag} p{i}"), fit.p[i], want_p[i], 1e-6);
        }
        let want_cov = rows(&text, &format!("{tag}_cov"));
        let cov = fit.cov.unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert_rel(
                    &format!("{tag} cov[{i}][{j}]"),
                    cov[i][j],
                    want_cov[i][j],
                    1e-4,
                );
            }
        }
    }
}

#[test]
fn curvefit_with_an_active_bound_meets_scipys_constrained_optimum() {
    // make_curvefit_bounds.py: SciPy's curve_fit with bounds (its
    // trust-region-reflective method) on curve_fit.txt's data, one bound
    // active in each case (c ≤ 0.45 against a free optimum of 0.498; b ≥ 1.4
    // against 1.310, with sigma), so the constrained optimum is not the
    // free one and the bounded parameter sits on its bound.
    let data = rows(&fixture("curve_fit.txt"), "data");
    let text = fixture("curve_fit_bounds.txt");
    let x: Vec<f64> = data.iter().map(|r| r[0]).collect();
    let y: Vec<f64> = data.iter().map(|r| r[1]).collect();
    let s: Vec<f64> = data.iter().map(|r| r[2]).collect();
    let mut model = |x: f64, p: &[f64]| Ok(p[0] * (-p[1] * x).exp() + p[2]);
    let inf = f64::INFINITY;
    for (tag, lo, hi, sigma, bound) in [
        (
            "upper",
            vec![0.0, 0.0, 0.0],
            vec![10.0, 10.0, 0.45],
            None,
            (2, 0.45),
        ),
        (
            "lower",
            vec![-inf, 1.4, -inf],
            vec![inf; 3],
            Some(s.clone()),
            (1, 1.4),
        ),
    ] {
        let opts = CurveFitOptions {
            sigma,
            bounds: Some((lo, hi)),
            ..Default::default()
        };
        let fit = curvefit_within(
            &mut model,
            &x,
            &y,
            &[1.0, 1.5, 0.0],
            &opts,
            &Default::default(),
        )
        .unwrap_or_else(|e| panic!("{tag}: {e}"));
        assert_eq!(fit.p[bound.0], bound.1, "{tag}: the bound holds exactly");
        let want_p = &rows(&text, &format!("{tag}_p"))[0];
        for i in 0..3 {
            // SciPy's TRF stops at its tolerances (1e-8), and sits within
            // rounding of the bound (0.4499999999999978).
            assert_rel(&format!("{tag} p{i}"), fit.p[i], want_p[i], 1e-6);
        }
        let want_cov = rows(&text, &format!("{tag}_cov"));
        let cov = fit.cov.unwrap_or_else(|| panic!("{tag}: no covariance"));
        for i in 0..3 {
            for j in 0..3 {
                // One-sided differences at slightly different points.
                assert_rel(
                    &format!("{tag} cov[{i}][{j}]"),
                    cov[i][j],
                    want_cov[i][j],
                    1e-4,
                );
            }
        }
    }
    // The same through a script, the lower bounds as one number for every
    // parameter (−1e9: inactive, as SciPy's 0 is), the upper as an array.
    let d = Dirs::new("sigproc-fits", "curvefit_bounds");
    let mut sess = d.session();
    put(&sess, 1, &y, x[1] - x[0]);
    let m = run(
        &mut sess,
        "curvefit(|x, p| p[0] * exp(-p[1] * x) + p[2], 1, [1.0, 1.5, 0.0], \
         #{bounds: [-1e9, [10.0, 10.0, 0.45]]})",
    );
    let p = array(&m.clone_cast::<rhai::Map>()["p"]);
    let want_p = &rows(&text, "upper_p")[0];
    assert_eq!(p[2], 0.45, "{p:?}");
    for i in 0..3 {
        assert_rel(&format!("script p{i}"), p[i], want_p[i], 1e-6);
    }
}

#[test]
fn sinefit_standard_errors_are_the_least_squares_ones() {
    // A sine in noise: the errors sinefit reports equal √diag of curvefit's
    // covariance for the same model, a different code path (forward
    // differences, SVD) to the same definition.
    let fs = 50.0;
    let n = 500;
    let mut state = 7u64;
    let y: Vec<f64> = (0..n)
        .map(|i| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2;
            let t = 3.0 + i as f64 / fs;
            0.4 + 1.3 * (std::f64::consts::TAU * 2.37 * t + 0.6).sin() + noise
        })
        .collect();
    let d = Dirs::new("sigproc-fits", "sinefit");
    let mut s = d.session();
    s.workspace_mut()
        .put("test", 1, y.clone(), XAxis::uniform(3.0, 1.0 / fs, "s"))
        .unwrap();
    let t: Vec<f64> = (0..n).map(|i| 3.0 + i as f64 / fs).collect();
    for (script, fitted) in [
        ("sinefit(1, 2.37)", false),
        ("sinefit(1, 0.0, #{f0: 2.4})", true),
    ] {
        let m = run(&mut s, script);
        let f = map_num(&m, "f_hz");
        let p0 = [
            map_num(&m, "offset"),
            map_num(&m, "amplitude"),
            map_num(&m, "phase_deg").to_radians(),
            f,
        ];
        let k = if fitted { 4 } else { 3 };
        let mut model = |x: f64, p: &[f64]| {
            let f = if fitted { p[3] } else { f };
            Ok(p[0] + p[1] * (std::f64::consts::TAU * f * x + p[2]).sin())
        };
        let fit = curvefit_within(
            &mut model,
            &t,
            &y,
            &p0[..k],
            &Default::default(),
            &Default::default(),
        )
        .unwrap();
        let cov = fit.cov.unwrap();
        assert_rel(
            &format!("{script} offset_se"),
            map_num(&m, "offset_se"),
            cov[0][0].sqrt(),
            1e-4,
        );
        assert_rel(
            &format!("{script} amplitude_se"),
            map_num(&m, "amplitude_se"),
            cov[1][1].sqrt(),
            1e-4,
        );
        assert_rel(
            &format!("{script} phase_deg_se"),
            map_num(&m, "phase_deg_se"),
            cov[2][2].sqrt().to_degrees(),
            1e-4,
        );
        if fitted {
            assert_rel("f_hz_se", map_num(&m, "f_hz_se"), cov[3][3].sqrt(), 1e-4);
            assert_rel("f_hz", f, fit.p[3], 1e-6);
        }
    }
}
