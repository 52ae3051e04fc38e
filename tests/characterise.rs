//! `magic characterise` end to end: a unit that differs from its datasheet
//! (scale, bias, delay, noise, misalignment) characterised from trials whose
//! truth has been deleted, every truth inside 3σ, and the same numbers as
//! the planned programme; the standard errors' coverage over 20 seeds; the
//! Schaevitz inclinometer against Eqs. 12 and 13 and the memo's Table 1;
//! bad inputs refused with nothing written; the sheet in a headless browser.

mod common;

use magic::characterise::plan::Programme;
use magic::characterise::{run, CharacteriseOptions, TableChoice};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TRUE_IMU: &str = "tests/fixtures/characterise/true_imu.toml";
const NOMINAL_IMU: &str = "tests/fixtures/characterise/nominal_imu.toml";

fn magic(args: &[&str]) -> Output {
    Command::new(common::MAGIC).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

type Sheet = BTreeMap<(String, String), (f64, f64, String)>;

fn read_sheet(path: &Path) -> Sheet {
    let mut reader = csv::Reader::from_path(path).unwrap();
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        [
            "channel",
            "quantity",
            "estimate",
            "std_error",
            "unit",
            "method"
        ]
    );
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (
                (r[0].to_string(), r[1].to_string()),
                (
                    r[2].parse().unwrap(),
                    r[3].parse().unwrap(),
                    r[4].to_string(),
                ),
            )
        })
        .collect()
}

/// The true values of tests/fixtures/characterise/true_imu.toml, in the
/// sheet's units: (channel, quantity, truth).
fn truths() -> Vec<(&'static str, &'static str, f64)> {
    let g = 9.80665;
    // The 16-bit logger's rounding adds lsb²/12 per sample to the white
    // noise: N² + lsb²/(12·fs).
    let with_lsb = |n: f64, full_scale: f64| {
        let lsb = 2.0 * full_scale / 65536.0;
        (n * n + lsb * lsb / 12.0 / 100.0).sqrt()
    };
    vec![
        ("gx", "misalignment_deg", 0.5),
        ("gx", "bias", 0.3),
        ("gx", "noise_density", with_lsb(0.2 / 60.0, 250.0)),
        ("gx", "bias_instability", 5.0 / 3600.0),
        ("gy", "scale", 1.002),
        ("gy", "delay_s", 0.015),
        ("gy", "bias", -0.2),
        ("gy", "noise_density", with_lsb(0.3 / 60.0, 250.0)),
        ("gy", "bias_instability", 5.0 / 3600.0),
        ("gy", "misalignment_deg", 0.0),
        ("ax", "scale", 0.997),
        ("ax", "delay_s", 0.0),
        ("ax", "bias", 0.020 * g),
        ("ax", "noise_density", with_lsb(0.05 / 60.0, 4.0 * g)),
        ("ax", "bias_instability", 50e-6 * g),
    ]
}

/// Deletes what the issue says the estimate must not read: truth.csv and
/// trial.toml's [sensor] section.
fn strip_truth(trial: &Path) {
    std::fs::remove_file(trial.join("truth.csv")).unwrap();
    let toml = std::fs::read_to_string(trial.join("trial.toml")).unwrap();
    let mut out = String::new();
    let mut skipping = false;
    for line in toml.lines() {
        if line.starts_with('[') {
            skipping = line.trim() == "[sensor]" || line.starts_with("[sensor.");
        }
        if !skipping {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(!out.contains("[sensor]") && toml.contains("[sensor]"));
    std::fs::write(trial.join("trial.toml"), out).unwrap();
}

#[test]
fn a_unit_off_its_datasheet_is_found_within_3_sigma_from_trials_without_truth() {
    let planned = common::scratch_dir("characterise", "planned");
    let run1 = magic(&[
        "characterise",
        "--sensor-file",
        TRUE_IMU,
        "--quick",
        "--out",
        planned.to_str().unwrap(),
    ]);
    assert!(run1.status.success(), "{}", text(&run1));
    let planned_sheet = read_sheet(&planned.join("calibration.csv"));
    let mut trials: Vec<PathBuf> = std::fs::read_dir(planned.join("trials"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    trials.sort();
    assert_eq!(
        trials.len(),
        13,
        "one static record and six sweeps on each table"
    );
    for t in &trials {
        strip_truth(t);
    }
    // The datasheet file has no true values at all; delete the `true =`
    // of a scale too, if it had one, by giving the nominal file.
    let out = common::scratch_dir("characterise", "from_trials");
    let mut args: Vec<String> = ["characterise", "--sensor-file", NOMINAL_IMU, "--out"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(out.display().to_string());
    args.push("--trials".into());
    args.extend(trials.iter().map(|t| t.display().to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run2 = magic(&args);
    assert!(run2.status.success(), "{}", text(&run2));
    let sheet = read_sheet(&out.join("calibration.csv"));
    for (ch, q, truth) in truths() {
        let (est, se, _) = sheet
            .get(&(ch.to_string(), q.to_string()))
            .unwrap_or_else(|| panic!("{ch} {q} missing"));
        assert!(
            (est - truth).abs() <= 3.0 * se,
            "{ch} {q}: {est} ± {se} against the truth {truth} ({:.1}σ)",
            (est - truth) / se
        );
        assert!(*se > 0.0 && se.is_finite(), "{ch} {q}: {se}");
        // The same recordings, read from disk without their truth, give
        // the planned run's numbers: nothing came from the truth.
        let (p_est, p_se, _) = planned_sheet[&(ch.to_string(), q.to_string())];
        assert!(
            (p_est - est).abs() <= 1e-9 * (1.0 + est.abs())
                && (p_se - se).abs() <= 1e-9 * (1.0 + se),
            "{ch} {q}: planned {p_est} ± {p_se}, from trials {est} ± {se}"
        );
    }
    // gx turns about forward, which neither table turns: no scale, and the
    // sheet says why.
    assert!(!sheet.contains_key(&("gx".into(), "scale".into())));
    let md = std::fs::read_to_string(out.join("calibration.md")).unwrap();
    assert!(md.contains("## Channel `gx`") && md.contains("needs its axis along one of them"));
    assert!(out.join("bode-gy.png").exists() && out.join("allan-ax.png").exists());
}

fn options(
    sensor: &str,
    out: &str,
    seed: u64,
    programme: Programme,
    table: TableChoice,
) -> CharacteriseOptions {
    CharacteriseOptions {
        sensor_path: sensor.into(),
        sensor_text: std::fs::read_to_string(sensor).unwrap(),
        out_dir: common::scratch_path("characterise", out),
        trials: vec![],
        table,
        seeds: 1,
        quick: true,
        jobs: 0,
        seed,
        programme: Some(programme),
        budget: magic::budget::Budget::unlimited(),
    }
}

/// Over 20 seeds, each quantity's truth lies inside ±2σ in about 95 % of
/// runs. 20 runs of a 3-channel unit at small sizes (800 s static, four
/// 100 s sweeps on the pitching table); the binomial 95 % band for 20
/// runs at p = 0.95 is 16 or more inside.
#[test]
fn standard_errors_cover_the_truth_95_percent_of_the_time() {
    let small = Programme {
        static_s: 800.0,
        sweep_hz: vec![0.11, 0.21, 0.31, 0.5],
        sweep_points: 300,
        amplitude_deg: 20.0,
    };
    let checked = [
        ("gx", "misalignment_deg"),
        ("gx", "bias"),
        ("gx", "noise_density"),
        ("gy", "scale"),
        ("gy", "delay_s"),
        ("gy", "bias"),
        ("gy", "noise_density"),
        ("ax", "scale"),
        ("ax", "bias"),
        ("ax", "noise_density"),
        ("gy", "bias_instability"),
    ];
    let truth: BTreeMap<(&str, &str), f64> =
        truths().into_iter().map(|(c, q, t)| ((c, q), t)).collect();
    let mut inside: BTreeMap<(&str, &str), usize> = BTreeMap::new();
    let runs = 20;
    for seed in 0..runs {
        let r = run(&options(
            TRUE_IMU,
            "coverage",
            100 + seed * 7919,
            small.clone(),
            TableChoice::Vert,
        ))
        .expect("the programme runs");
        for (ch, q) in checked {
            let c = r.channels.iter().find(|c| c.name == ch).unwrap();
            let est = c.quantities.iter().find(|x| x.quantity == q).unwrap();
            let t = truth[&(ch, q)];
            if (est.estimate - t).abs() <= 2.0 * est.std_error {
                *inside.entry((ch, q)).or_default() += 1;
            }
        }
    }
    let total: usize = inside.values().sum();
    let rate = total as f64 / (runs as usize * checked.len()) as f64;
    eprintln!("coverage inside ±2σ: {inside:?}, overall {rate:.3}");
    for (ch, q) in checked {
        let n = inside.get(&(ch, q)).copied().unwrap_or(0);
        assert!(n >= 15, "{ch} {q}: truth inside ±2σ in {n} of {runs} runs");
    }
    assert!((0.90..=0.99).contains(&rate), "overall coverage {rate}");
}

#[test]
fn the_schaevitz_sheet_follows_eqs_12_and_13_and_the_memos_table_1() {
    let out = common::scratch_dir("characterise", "schinc");
    let o = magic(&[
        "characterise",
        "--sensor-file",
        "sensors/schinc.toml",
        "--quick",
        "--table",
        "vert",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let sheet = read_sheet(&out.join("calibration.csv"));
    let get = |q: &str| sheet[&("inc".to_string(), q.to_string())].clone();
    // Eqs. 12 and 13 with the memo's 0.5 Hz and decay 3.6 1/s, here.
    let (w0, z) = (PI, 3.6);
    for (f, memo_gain, memo_delay) in [(0.11, 0.93, 0.72), (0.21, 0.79, 0.67), (0.31, 0.66, 0.61)] {
        let w: f64 = 2.0 * PI * f;
        let gain = w0 * w0 / ((w0 * w0 - w * w).powi(2) + (2.0 * z * w).powi(2)).sqrt();
        let delay = (2.0 * z * w).atan2(w0 * w0 - w * w) / w;
        let (g, gs, _) = get(&format!("gain_at_{f}_hz"));
        let (d, ds, _) = get(&format!("delay_at_{f}_hz"));
        assert!(
            (g - gain).abs() < 4.0 * gs + 2e-4,
            "{f} Hz: gain {g} ± {gs}, Eq. 12 {gain}"
        );
        assert!(
            (d - delay).abs() < 4.0 * ds + 1e-3,
            "{f} Hz: delay {d} ± {ds}, Eq. 13 {delay}"
        );
        // The printed table: memo.rs's decay rate gives it within 0.015 in
        // gain and 0.016 s in delay (tests/sweep.rs holds the twin to 0.02).
        assert!(
            (g - memo_gain).abs() <= 0.02,
            "{f} Hz: {g} against Table 1's {memo_gain}"
        );
        assert!(
            (d - memo_delay).abs() <= 0.02,
            "{f} Hz: {d} s against Table 1's {memo_delay} s"
        );
    }
    // Low-frequency delay 2ζ/ω0² and unit static gain.
    let (d0, d0s, _) = get("delay_s");
    assert!(
        (d0 - 2.0 * z / (w0 * w0)).abs() < 4.0 * d0s + 1e-3,
        "{d0} ± {d0s}"
    );
    let (k, ks, _) = get("scale");
    assert!((k - 1.0).abs() < 4.0 * ks, "{k} ± {ks}");
    // Half power where |H|² = 1/2: w² + (4ζ² − 2ω0²) w − ω0⁴ = 0.
    let b = 4.0 * z * z - 2.0 * w0 * w0;
    let wb = (-b + (b * b + 4.0 * w0.powi(4)).sqrt()) / 2.0;
    let (bw, bws, _) = get("bandwidth_hz");
    assert!(
        (bw - wb.sqrt() / (2.0 * PI)).abs() < 4.0 * bws + 1e-4,
        "{bw} ± {bws}"
    );
}

#[test]
fn bad_programmes_are_refused_naming_what_is_missing_and_nothing_is_written() {
    // A table sweep of 0.001°, under one count of phi.mg2: nothing moves
    // that the encoders see.
    let trials = common::scratch_dir("characterise", "bad_trials");
    let sim = |args: &[&str], name: &str| {
        let dir = trials.join(name);
        let mut a = vec![
            "simulate",
            "--sensor-file",
            "sensors/schinc.toml",
            "--out",
            dir.to_str().unwrap(),
        ];
        a.extend_from_slice(args);
        let o = magic(&a);
        assert!(o.status.success(), "{}", text(&o));
        dir
    };
    let yaw = sim(
        &[
            "--table",
            "vert",
            "--arm-hz",
            "0",
            "--table-hz",
            "0.2",
            "--amplitude",
            "0.001",
            "--points",
            "300",
        ],
        "still",
    );
    let short_static = sim(
        &["--table", "vert", "--static", "--duration-s", "300"],
        "short",
    );
    let long_static = sim(
        &["--table", "vert", "--static", "--duration-s", "900"],
        "static",
    );
    let pitch: Vec<PathBuf> = ["0.11", "0.21", "0.31"]
        .iter()
        .map(|f| {
            sim(
                &[
                    "--table",
                    "vert",
                    "--arm-hz",
                    "0",
                    "--table-hz",
                    f,
                    "--points",
                    "300",
                ],
                &format!("p{f}"),
            )
        })
        .collect();
    let cases: Vec<(Vec<&Path>, &str)> = vec![
        (vec![&yaw, &long_static], "excites no channel of schinc"),
        (
            vec![&short_static, &pitch[0], &pitch[1], &pitch[2]],
            "the Allan floor needs at least 800 s",
        ),
        (vec![&pitch[0], &pitch[1], &pitch[2]], "no static record"),
        (
            vec![&long_static, &pitch[0], &pitch[1]],
            "2 excited frequencies (scale and delay need 3)",
        ),
    ];
    for (i, (given, message)) in cases.iter().enumerate() {
        let out = common::scratch_path("characterise", &format!("bad_out_{i}"));
        let _ = std::fs::remove_dir_all(&out);
        let mut args = vec![
            "characterise",
            "--sensor-file",
            "sensors/schinc.toml",
            "--out",
            out.to_str().unwrap(),
            "--trials",
        ];
        args.extend(given.iter().map(|p| p.to_str().unwrap()));
        let o = magic(&args);
        let t = text(&o);
        assert!(!o.status.success(), "case {i} succeeded: {t}");
        assert!(
            t.starts_with("error: ") && t.contains(message),
            "case {i}: {t}"
        );
        assert!(!t.contains("panicked"), "{t}");
        assert!(!out.exists(), "case {i} wrote {}", out.display());
    }
    // A channel the table cannot move, with the arm still: the gyro
    // package's levelled accelerometers; --trials makes it an error.
    let gyro = common::scratch_dir("characterise", "gyro_trials");
    let mut given = Vec::new();
    for (name, args) in [
        ("s", vec!["--static", "--duration-s", "900"]),
        (
            "a",
            vec!["--arm-hz", "0", "--table-hz", "0.11", "--points", "300"],
        ),
        (
            "b",
            vec!["--arm-hz", "0", "--table-hz", "0.21", "--points", "300"],
        ),
        (
            "c",
            vec!["--arm-hz", "0", "--table-hz", "0.31", "--points", "300"],
        ),
    ] {
        let dir = gyro.join(name);
        let mut a = vec![
            "simulate",
            "--sensor",
            "gyro",
            "--table",
            "vert",
            "--out",
            dir.to_str().unwrap(),
        ];
        a.extend(args);
        assert!(magic(&a).status.success());
        given.push(dir);
    }
    let out = common::scratch_path("characterise", "gyro_out");
    let _ = std::fs::remove_dir_all(&out);
    let mut args = vec![
        "characterise",
        "--sensor-file",
        "sensors/gyro.toml",
        "--out",
        out.to_str().unwrap(),
        "--trials",
    ];
    args.extend(given.iter().map(|p| p.to_str().unwrap()));
    let o = magic(&args);
    let t = text(&o);
    assert!(
        !o.status.success() && t.contains("channel faac: no trial excites its input"),
        "{t}"
    );
    assert!(!out.exists());
}

/// calibration.html in a real headless browser, as tests/paper.rs does it:
/// the title, one table and its figures per channel, figures decoded.
#[test]
fn the_sheet_renders_in_a_headless_browser() {
    let candidates = [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "headless_shell",
    ];
    let browser = std::env::var("MAGIC_CHROMIUM").ok().or_else(|| {
        candidates
            .iter()
            .find(|c| {
                Command::new(c)
                    .arg("--version")
                    .output()
                    .is_ok_and(|o| o.status.success())
            })
            .map(|c| c.to_string())
    });
    let Some(browser) = browser else {
        assert!(
            std::env::var_os("MAGIC_REQUIRE_BROWSER").is_none(),
            "MAGIC_REQUIRE_BROWSER is set but no Chromium was found ({})",
            candidates.join(", ")
        );
        eprintln!("SKIPPED the_sheet_renders_in_a_headless_browser: no Chromium found");
        return;
    };
    let dir = common::scratch_dir("characterise", "browser");
    let out = dir.join("sheet");
    let o = magic(&[
        "characterise",
        "--sensor-file",
        "sensors/watson.toml",
        "--quick",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let profile = format!("--user-data-dir={}", dir.join("profile").display());
    let chromium = || {
        let mut c = Command::new(&browser);
        c.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &profile,
        ]);
        c
    };
    let url = format!("file://{}", out.join("calibration.html").display());
    // The DOM after the images decoded: a script writes each one's natural width.
    let dom = chromium()
        .args(["--virtual-time-budget=5000", "--dump-dom", &url])
        .output()
        .expect("the browser runs");
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("<h1>Calibration sheet: watson</h1>"),
        "{dom:.400}"
    );
    assert_eq!(dom.matches("<table>").count(), 1, "one table per channel");
    assert_eq!(dom.matches("<img").count(), 2, "Bode and Allan");
    assert!(dom.contains("<code>scale</code>") && dom.contains("deg/s/V"));
    let shot = dir.join("sheet.png");
    let status = chromium()
        .args([
            "--window-size=1100,3000",
            &format!("--screenshot={}", shot.display()),
            &url,
        ])
        .status()
        .unwrap();
    assert!(status.success());
    let img = image::open(&shot).unwrap().to_rgb8();
    // The figures' plotted ink: some rows far down the page are not blank.
    let inked = (1200..img.height().min(3000))
        .filter(|&y| (0..img.width()).any(|x| img.get_pixel(x, y).0.iter().any(|&c| c < 128)))
        .count();
    assert!(
        inked > 300,
        "only {inked} inked rows below the table: the figures did not draw"
    );
}

/// The memo's Table 1 is not any one oscillator's to its printed two
/// decimals: over f0 0.2-1.2 Hz and decay 0.5-8 1/s, Eqs. 12 and 13 miss
/// one of its six numbers by more than 0.0075 everywhere (the best, near
/// 0.46 Hz and 3.1 1/s, by 0.0079), so no sheet of an Eq. 12 sensor can
/// reproduce it within ±0.005 and the test above holds 0.02 (the twin's
/// 0.5 Hz and 3.6 1/s miss by 0.015 in gain and 0.016 s in delay).
#[test]
fn no_oscillator_reproduces_table_1_to_its_printed_precision() {
    let table = magic::memo::sensors::SCHAEVITZ_TABLE_1;
    let worst = |f0: f64, z: f64| {
        let w0 = 2.0 * PI * f0;
        table
            .iter()
            .map(|&(f, g, d, _)| {
                let w = 2.0 * PI * f;
                let gain = w0 * w0 / ((w0 * w0 - w * w).powi(2) + (2.0 * z * w).powi(2)).sqrt();
                let delay = (2.0 * z * w).atan2(w0 * w0 - w * w) / w;
                (gain - g).abs().max((delay - d).abs())
            })
            .fold(0.0, f64::max)
    };
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..=500 {
        for j in 0..=375 {
            let (f0, z) = (0.2 + 0.002 * i as f64, 0.5 + 0.02 * j as f64);
            let e = worst(f0, z);
            if e < best.0 {
                best = (e, f0, z);
            }
        }
    }
    assert!(best.0 > 0.0075 && best.0 < 0.0085, "{best:?}");
    assert!(
        (best.1 - 0.464).abs() < 0.01 && (best.2 - 3.12).abs() < 0.1,
        "{best:?}"
    );
    let twin = worst(0.5, 3.6);
    assert!(twin > 0.005 && twin < 0.02, "{twin}");
}
