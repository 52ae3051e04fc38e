//! `magic paper` end to end: every figure is a PNG and both reports show it.

mod common;

use magic::paper::{generate, PaperOptions};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

#[test]
fn paper_writes_every_figure_and_both_reports() {
    let dir = common::scratch_path("paper", "paper");
    // The library reports its progress by a callback (the CLI draws the bar).
    let heard = std::sync::Mutex::new(Vec::new());
    let report = magic::paper::generate_with_progress(
        &PaperOptions {
            out_dir: dir.clone(),
            threads: 2,
            svg: true,
            residuals: false,
            scale: 1.0,
            // Two seeds: the spread table and its counts, at a modest cost
            // (`magic paper`'s default of ten is run by the CLI).
            seeds: 2,
        },
        &|p| heard.lock().unwrap().push(p),
    )
    .expect("paper generation succeeds");
    let heard = heard.into_inner().unwrap();
    let total = heard[0].total;
    assert_eq!(heard[0].done, 0);
    assert_eq!(
        heard.len(),
        total + 1,
        "one call per step and one at the start"
    );
    let mut done: Vec<usize> = heard.iter().map(|p| p.done).collect();
    done.sort();
    assert_eq!(done, (0..=total).collect::<Vec<_>>());
    let last = heard.iter().max_by_key(|p| p.done).unwrap();
    assert_eq!(last.stage, "writing reports");

    let want: Vec<u32> = (5..=30).filter(|n| ![6, 18].contains(n)).collect();
    let got: Vec<u32> = report.figures.iter().map(|(n, _)| *n).collect();
    assert_eq!(got, want, "Figures 5, 7-17 and 19-30");

    let md = std::fs::read_to_string(&report.report_md).expect("report.md");
    let html = std::fs::read_to_string(&report.report_html).expect("report.html");
    assert!(md.contains("SIMULATED") && html.contains("SIMULATED"));
    assert!(html.contains("Schaevitz") && md.contains("Schaevitz"));
    for n in want {
        let name = format!("fig{n:02}.png");
        let path = dir.join(&name);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(bytes.len() > 1000, "{name} is only {} bytes", bytes.len());
        assert_eq!(bytes[..8], PNG_SIGNATURE, "{name} is not a PNG");
        assert!(md.contains(&format!("]({name})")), "report.md lacks {name}");
        // --svg: the same figure as vector graphics, its text as text.
        let svg = std::fs::read_to_string(dir.join(format!("fig{n:02}.svg")))
            .unwrap_or_else(|e| panic!("fig{n:02}.svg: {e}"));
        assert!(
            svg.starts_with("<svg") && svg.contains("<text"),
            "fig{n:02}.svg"
        );
        // The report's PNG has no title or caption drawn in (the report
        // carries them, `FigureSpec::for_report`); the standalone one does:
        // same size, different pixels.
        let captioned = dir.join(format!("fig{n:02}_captioned.png"));
        let (a, b) = (
            image::open(&path).unwrap().to_rgb8(),
            image::open(&captioned)
                .unwrap_or_else(|e| panic!("{}: {e}", captioned.display()))
                .to_rgb8(),
        );
        assert_eq!(a.dimensions(), b.dimensions(), "{name}");
        assert_ne!(
            a.as_raw(),
            b.as_raw(),
            "{name}: the captioned PNG should differ"
        );
        assert!(
            html.contains(&format!("<!-- {name} -->")),
            "report.html lacks {name}"
        );
        assert!(
            html.contains(&format!("Figure {n}.")),
            "report.html lacks Figure {n}"
        );
    }
    // Table 1 recovered and the §6 checks are in both reports.
    for text in [&md, &html] {
        assert!(text.contains("Table 1: incidental motion recovered"));
        assert!(text.contains("MAGIC-NOTES §6"));
    }
    assert!(
        report.incidental.len() >= 14,
        "α amp/phase, β and γ on both tables"
    );
    let ids: Vec<&str> = report.checks.iter().map(|c| c.id).collect();
    for id in [
        "filter_delay_measured",
        "incidental_yaw_amp",
        "incidental_roll_amp",
        "incidental_pitch_amp",
        "gyro_pitch_0_2",
        "lateral_phi_585",
        "watson_rate_agrees",
        "watson_rejection",
        "watson_scale_h",
        "watson_scale_v",
        "inclinometer_deviation_012",
        "inclinometer_deviation_030",
        "inclinometer_pointwise_012",
        "inclinometer_pointwise_030",
        "schaevitz_deviation_like_humphrey",
        "gyro_roll_qualitative",
        "gyro_pitch_offset_1deg",
        "schaevitz_eq12_13",
        "schaevitz_memo_table",
        "schaevitz_observed_gains",
        "gi_equals_a",
    ] {
        assert!(ids.contains(&id), "§6 row {id} missing");
    }
    // armfit's filter delay is a formula evaluated at ω0: it cannot fail,
    // so it is no longer a row.
    assert!(!ids.contains(&"filter_delay_armfit"));
    // Memo claims are the rows whose "ours" follows from physics the twin
    // simulates, not from a constant taken from the memo: the inclinometer
    // excess (R ω0² against g), the Schaevitz observed gains, g·I ≈ A.
    use magic::paper::checks::CheckKind;
    let claims: Vec<&str> = report
        .checks
        .iter()
        .filter(|c| c.kind == CheckKind::MemoClaim)
        .map(|c| c.id)
        .collect();
    assert_eq!(
        claims,
        [
            "inclinometer_deviation_012",
            "inclinometer_pointwise_012",
            "inclinometer_deviation_030",
            "inclinometer_pointwise_030",
            "schaevitz_deviation_like_humphrey",
            "schaevitz_observed_gains",
            "gyro_roll_qualitative",
            "gyro_pitch_offset_1deg",
            "gi_equals_a"
        ]
    );
    let agree = report
        .checks
        .iter()
        .filter(|c| c.kind == CheckKind::MemoClaim && c.pass)
        .count();
    let twin = report.checks.len() - claims.len();
    let summary = format!(
        "{} memo claims checked, {agree} agree; {twin} twin-consistency checks",
        claims.len()
    );
    assert!(
        md.contains(&summary) && html.contains(&summary),
        "summary line: {summary}"
    );
    // The inclinometer row is measured as the memo reads Figs. 22-23: max
    // |reading| − max |true pitch|. Independently: atan(R ω0²/g) with
    // R = 0.7523 m, ω0 = 2π·0.16 rad/s is 4.4°, and the row must land within
    // ±0.5° of it on both Humphrey trials.
    // Independently: atan(R ω0²/g) with R = 0.7523 m, ω0 = 2π·0.16 rad/s is
    // 4.4°, and the excess must land within ±0.5° of it on both trials.
    let w = 2.0 * std::f64::consts::PI * 0.16;
    let expect = (0.7523 * w * w / 9.8062f64).atan().to_degrees();
    for id in ["inclinometer_deviation_012", "inclinometer_deviation_030"] {
        let c = report.checks.iter().find(|c| c.id == id).unwrap();
        // The row's number is the one its text leads with.
        let lead: f64 = c.ours.split('°').next().unwrap().parse().unwrap();
        assert!(
            (lead - c.value).abs() < 0.006,
            "{id}: {} vs {}",
            c.ours,
            c.value
        );
        assert!(
            (c.value - expect).abs() < 0.5,
            "{id}: {}° beyond the bound against {expect:.2}°",
            c.value
        );
    }
    // The pointwise measure is the excess plus the pendulum's lag on the
    // pitch (Eq. 13's delay times the pitch rate): larger on both trials,
    // by at least half the lag at 0.30 Hz (3.2 Hz, damping 0.3: 30 ms ×
    // 37.7 °/s = 1.1°).
    let v = |id: &str| report.checks.iter().find(|c| c.id == id).unwrap().value;
    assert!(v("inclinometer_pointwise_012") > v("inclinometer_deviation_012"));
    assert!(v("inclinometer_pointwise_030") > v("inclinometer_deviation_030") + 0.55);
    // The observations the twin contradicts are rows, said so, with their
    // cause, and they FAIL (the twin's platform wanders only within the
    // memo's 0.2°, it draws no zero error, its Schaevitz follows the
    // calculated gains).
    for id in [
        "gyro_roll_qualitative",
        "gyro_pitch_offset_1deg",
        "schaevitz_deviation_like_humphrey",
    ] {
        let c = report.checks.iter().find(|c| c.id == id).unwrap();
        assert!(!c.pass, "{id}: {} {}", c.ours, c.note);
        assert!(
            c.note.starts_with("CONTRADICTED by the twin. Cause:"),
            "{id}"
        );
    }
    // The twin's roll follows the calculation closely: correlation > 0.9.
    assert!(v("gyro_roll_qualitative") > 0.9);
    // Its Schaevitz (Eq. 12 gains 0.92 at 0.11 Hz on the pitch, 0.87 at
    // the arm's 0.16 Hz on the 4.46° acceleration term) exceeds the bound
    // by at most 0.92·20.3 + 0.87·4.46 − 20.3 = 2.2° (both in phase), so
    // its largest excess must stay under 2.2° plus 0.3° of noise and
    // harmonic: short of the Humphrey's 4.0-5.0°.
    assert!(v("schaevitz_deviation_like_humphrey") < 2.5);
    // Every row over seeds 1-2: same rows in the same order, each with a
    // value per seed, its count of passes, and its line in the report.
    assert_eq!(report.spread.len(), report.checks.len());
    for (s, c) in report.spread.iter().zip(&report.checks) {
        assert_eq!(s.id, c.id);
        assert_eq!(s.seeds, 2);
        assert_eq!(s.values.len(), 2);
        assert!(
            s.values.iter().all(|v| v.is_finite()),
            "{}: {:?}",
            s.id,
            s.values
        );
        assert!(s.passes <= 2);
        let (lo, med, hi) = s.min_median_max();
        assert!(lo <= med && med <= hi);
        assert!(
            md.lines().any(|l| l.contains(&format!("| {} |", s.id))
                && l.contains(&format!("| {}/2 |", s.passes))),
            "report.md lacks the spread row of {}",
            s.id
        );
    }
    assert!(md.contains("## Every row over seeds 1-2"));
    assert!(md.contains("## What the twin was built with"));
    assert!(md.contains("ORACLE"));
    for c in &report.checks {
        let verdict = if c.pass { "PASS" } else { "FAIL" };
        // The verdict must sit in this check's own row (found by its value).
        let ours = c.ours.replace('|', "\\|");
        assert!(
            md.lines()
                .any(|l| l.contains(&ours) && l.contains(&format!("| {verdict} |"))),
            "report.md lacks the verdict of {} in its row",
            c.id
        );
    }
    // The rows the twin's physics guarantees: the data system is a 1 Hz
    // 6-pole Butterworth (0.615-0.665 s below 0.7 Hz); the incidental
    // motion is Table 1's, recoverable to far better than the memo's 0.1°;
    // the gyro package couples 1 % of pitch into roll (φ/585); the Watson's
    // leak is 5e-4 (deg/s)/(m/s²) and its true scale 3.18 °/s/V, on the
    // yawing table where nothing else shares the table frequency; the
    // Schaevitz model is the Eq. 12/13 oscillator itself.
    for id in [
        "filter_delay_measured",
        "incidental_yaw_amp",
        "incidental_roll_amp",
        "incidental_pitch_amp",
        "lateral_phi_585",
        "watson_rate_agrees",
        "watson_rejection",
        "watson_scale_h",
        "schaevitz_eq12_13",
    ] {
        let c = report.checks.iter().find(|c| c.id == id).unwrap();
        assert!(
            c.pass,
            "§6 row {id} must pass: ours {}, memo {}",
            c.ours, c.memo
        );
    }
    assert!(
        !html.contains("src=\"fig"),
        "report.html must be self-contained (data URIs only)"
    );
    assert_eq!(
        html.matches("src=\"data:image/png;base64,iVBORw0KGgo")
            .count(),
        report.figures.len(),
        "every figure is inlined as a base64 PNG"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn script_plot_commands_write_files_and_name_themselves_in_errors() {
    use magic::rig::{simulate, SensorKind, TableKind, TrialSpec};
    use magic::script::{Session, SessionOptions};
    let dir = common::scratch_path("paper", "plotcmd");
    let trial = dir.join("trial");
    let mut spec = TrialSpec::new(SensorKind::Schinc, TableKind::Vert, 0.16, 0.21);
    spec.points = 600;
    simulate(&spec, &trial, true).unwrap();
    magic::armfit::armfit_folder(&trial).unwrap();
    let out = dir.join("out");
    let mut s = Session::new(SessionOptions {
        data_dir: trial,
        out_dir: out.clone(),
        ..Default::default()
    })
    .unwrap();
    s.set_var("plate", 0_i64.into());
    let peak = s
        .run_source(
            "t",
            r#"expt(0, 0); schinc(); point(1, 1); read(60, "freq"); accs(examine(60).mean);
           let a = plot(51, 40);
           let b = plot([51, 40], "pair.svg");
           let f = figure("Pitch");
           series(f, 51, "triangles", "measured"); series(f, 40, "line", "expected");
           series_right(f, 34, "dashed", "fore-aft"); ylabel(f, "deg"); ylabel_right(f, "m/s2");
           xlabel(f, "Time (s)"); caption(f, "test"); bounds(f, 20.0); refline(f, 0.0, "");
           delaybar(f, 10.0, 0.67, 22.0, "0.67 s"); xrange(f, 5.0, 60.0);
           let c = save(f, "fig.png");
           let m = powspec(51, 70);
           let p = figure("PSD"); spectrum(p, 51, "line", "psd", 0.132, 1000.0); save(p, "psd.png");
           m.peak_hz"#,
        )
        .unwrap();
    for name in ["plot_51_40.png", "pair.svg", "fig.png", "psd.png"] {
        assert!(out.join(name).is_file(), "{name} written");
    }
    let peak = peak.as_float().unwrap();
    assert!(
        (peak - 0.21).abs() < 0.01,
        "PSD peak at the table drive, got {peak}"
    );
    for (bad, command) in [
        ("series(3, 51, \"line\", \"x\")", "series:"),
        ("series(figure(\"a\"), 51, \"wiggly\", \"x\")", "series:"),
        ("save(figure(\"a\"), \"x.bmp\")", "save:"),
        ("plot(250)", "plot:"),
        ("save(figure(\"a\"), \"../escape.png\")", "save:"),
    ] {
        let err = s.run_source("bad", bad).unwrap_err().to_string();
        assert!(err.contains(command), "`{bad}` gave: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Table 1 recovered from the simulated gyro-package and Watson trials is
/// within the tolerances `magic::paper::incidental_fit` justifies (0.21° on
/// means: the package's 0.2° vertical reference; 0.01° on amplitudes: noise
/// and table-frequency leakage; 4° on phases: the 2.2° θ-alignment offset
/// plus noise) of what the twin was simulated with.
#[test]
fn table1_is_recovered_from_simulated_trials() {
    use magic::paper::incidental_fit::{recover_table1, Part};
    use magic::paper::{run_trial, trials};
    use std::collections::BTreeMap;
    let dir = common::scratch_path("paper", "table1");
    let mut results = BTreeMap::new();
    for def in trials()
        .into_iter()
        .filter(|d| ["gyro_h", "gyro_v", "watson_h"].contains(&d.key))
    {
        results.insert(def.key, run_trial(&def, &dir).expect("trial runs"));
    }
    let rows = recover_table1(&results).expect("fits succeed");
    assert_eq!(
        rows.len(),
        2 + 6 + 6,
        "α amp/phase; β, γ mean/amp/phase on both tables"
    );
    for r in &rows {
        assert!(
            r.within_tolerance(),
            "{} {} ({}): recovered {:.4}°, simulated {:.4}°, error {:+.4}° > ±{}°",
            r.angle,
            r.part.name(),
            r.table,
            r.recovered_deg,
            r.simulated_deg,
            r.error_deg(),
            r.part.tolerance_deg()
        );
    }
    // The means carry the platform's vertical-reference error: γ's mean on
    // the horizontal table is off by that error's pitch component (the
    // twin records it), to within noise and the cos φ averaging (≤ 3 %).
    let gh = &results["gyro_h"];
    let platform = gh.record.sensor["platform_pitch_error_deg"];
    let gamma_mean = rows
        .iter()
        .find(|r| r.angle == "pitch γ" && r.part == Part::Mean && r.source.starts_with("gyro_h"))
        .unwrap();
    assert!(
        (gamma_mean.error_deg() + platform).abs() < 0.03 * platform.abs() + 0.005,
        "γ mean error {:+.4}° should be −(platform pitch error {platform:.4}°)",
        gamma_mean.error_deg()
    );
    // Corrected for what trial.toml and armfit know (the platform error and
    // the shift's excess over the filter delay), every mean and phase moves
    // closer to the twin: means to within noise (0.01°, the platform roll
    // error is recorded exactly but the coupling's share of pitch is not
    // undone), phases to within 1° (the filter delay varies 0.615-0.665 s
    // with frequency; armfit's is at ω0 only).
    for r in &rows {
        eprintln!(
            "{} {} {}: error {:+.4}° uncorrected, {:+.4}° corrected ({})",
            r.angle,
            r.part.name(),
            r.table,
            r.error_deg(),
            r.corrected_error_deg(),
            r.correction
        );
    }
    // The means also carry the platform's wander averaged over the record,
    // which trial.toml's held error does not: at most
    // `wander_mean_bound_deg` whatever its phases (printed: σ 0.02°,
    // τ 60 s, 682 s).
    let wander_mean = magic::rig::platform::wander_mean_bound_deg(
        magic::rig::platform::WANDER_FRACTION_OF_VERTICAL_ERROR
            * magic::memo::sensors::GYRO_VERTICAL_ERROR_DEG,
        magic::rig::platform::WANDER_TAU_S,
        gh.truth.last().map_or(0.0, |r| r.t_s),
    );
    eprintln!("the wander's record mean is at most {wander_mean:.4}°");
    for r in rows.iter().filter(|r| r.part != Part::Amp) {
        let limit = if r.part == Part::Phase {
            1.0
        } else {
            0.01 + wander_mean
        };
        assert!(
            r.corrected_error_deg().abs() < limit,
            "{} {} ({}): corrected error {:+.4}° (uncorrected {:+.4}°, {})",
            r.angle,
            r.part.name(),
            r.table,
            r.corrected_error_deg(),
            r.error_deg(),
            r.correction
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// report.html in a real headless browser: Chromium dumps the DOM it built
/// (the title heading, every figure decoded as an image, the tables) and
/// takes a screenshot that must not be blank. Skips, saying so, when no
/// Chromium is installed (set MAGIC_CHROMIUM to its path to choose one).
#[test]
fn report_html_renders_in_a_headless_browser() {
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
                std::process::Command::new(c)
                    .arg("--version")
                    .output()
                    .is_ok_and(|o| o.status.success())
            })
            .map(|c| c.to_string())
    });
    let Some(browser) = browser else {
        // CI installs Chromium and sets this, so a lost browser fails there.
        assert!(
            std::env::var_os("MAGIC_REQUIRE_BROWSER").is_none(),
            "MAGIC_REQUIRE_BROWSER is set but no Chromium was found ({})",
            candidates.join(", ")
        );
        eprintln!(
            "SKIPPED report_html_renders_in_a_headless_browser: no Chromium found ({}; or set MAGIC_CHROMIUM)",
            candidates.join(", ")
        );
        return;
    };
    let dir = common::scratch_path("paper", "browser");
    let report = generate(&PaperOptions {
        out_dir: dir.clone(),
        seeds: 0,
        threads: 0,
        svg: false,
        residuals: false,
        scale: 1.0,
    })
    .expect("paper generation succeeds");
    let url = format!("file://{}", report.report_html.display());
    // A fresh profile, and no background networking: the machine's network
    // is closed and Chromium would otherwise retry its services at start.
    let profile_arg = format!("--user-data-dir={}", dir.join("profile").display());
    let chromium = || {
        let mut cmd = std::process::Command::new(&browser);
        cmd.args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &profile_arg,
        ]);
        cmd
    };
    let dom = chromium()
        .args(["--dump-dom", &url])
        .output()
        .expect("the browser runs");
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("<h1>DREP TM 90-14 figures"),
        "no title heading in the DOM"
    );
    assert_eq!(
        dom.matches("<img").count(),
        report.figures.len(),
        "one image per figure"
    );
    assert!(dom.matches("<table>").count() >= 3, "the report's tables");
    let screenshot = |page: &std::path::Path, name: &str| {
        let shot = dir.join(name);
        let status = chromium()
            .args([
                "--window-size=1100,2400",
                &format!("--screenshot={}", shot.display()),
                &format!("file://{}", page.display()),
            ])
            .status()
            .expect("the browser runs");
        assert!(status.success(), "the browser failed on {}", page.display());
        image::open(&shot).expect("a screenshot").to_rgb8()
    };
    // The longest run of pixels in one row that satisfy `ink`, over rows y0..y1.
    let longest_run = |img: &image::RgbImage, y0: u32, y1: u32, ink: &dyn Fn(&[u8; 3]) -> bool| {
        (y0..y1.min(img.height()))
            .map(|y| {
                let (mut best, mut run) = (0u32, 0u32);
                for x in 0..img.width() {
                    run = if ink(&img.get_pixel(x, y).0) {
                        run + 1
                    } else {
                        0
                    };
                    best = best.max(run);
                }
                best
            })
            .collect::<Vec<_>>()
    };
    let dark = |p: &[u8; 3]| p.iter().all(|c| *c < 80);

    // The page as written: the title heading on top, then the first figure,
    // whose plot frame is a dark line across most of the image's width.
    let page = screenshot(&report.report_html, "shot.png");
    let title_ink = (0..90)
        .flat_map(|y| (0..page.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| dark(&page.get_pixel(x, y).0))
        .count();
    assert!(
        title_ink > 1500,
        "no title in the top band ({title_ink} dark pixels)"
    );
    let frame_rows = longest_run(&page, 300, 2400, &dark)
        .into_iter()
        .filter(|run| *run > 600)
        .count();
    assert!(
        frame_rows >= 2,
        "no figure drawn: no plot frame in the screenshot"
    );

    // The same page with its figures and paragraphs hidden, so the tables
    // come into the first screen: their cell borders (#999) draw rows of grey.
    let html = std::fs::read_to_string(&report.report_html).expect("report.html");
    let tables_only = dir.join("tables_only.html");
    std::fs::write(
        &tables_only,
        html.replacen("</style>", "img,p{display:none}</style>", 1),
    )
    .expect("write the tables-only page");
    let tables = screenshot(&tables_only, "tables.png");
    let grey = |p: &[u8; 3]| p.iter().all(|c| (130..=175).contains(c));
    let rules = longest_run(&tables, 0, 2400, &grey)
        .into_iter()
        .filter(|run| *run > 300)
        .count();
    assert!(
        rules >= 6,
        "no table drawn: {rules} long grey rules (cell borders)"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `magic paper --dpi D` is `--scale D/96`: at 300 dpi a 1000 × 700 figure
/// is 3125 × 2188 pixels (rounded) and its pHYs says 300 dpi (11 811 pixels a
/// metre); a resolution outside 96..=768 is refused before anything is made.
#[test]
fn paper_takes_the_print_scale_as_a_resolution() {
    let dir = common::scratch_path("paper", "dpi");
    let out = common::magic()
        .args(["paper", "--quiet", "--dpi", "50", "--out"])
        .arg(&dir)
        .output()
        .expect("magic runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.starts_with("error: --dpi 50: give 96 to 768"),
        "{stderr}"
    );
    assert!(!dir.exists(), "a refused --dpi made the output folder");
    let both = common::magic()
        .args(["paper", "--dpi", "192", "--scale", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("magic runs");
    assert!(!both.status.success(), "--dpi and --scale together");

    // More seeds than the limit: refused by the argument parser, naming
    // the flag, before anything is made.
    let many = common::magic()
        .args(["paper", "--quiet", "--seeds", "1001", "--out"])
        .arg(&dir)
        .output()
        .expect("magic runs");
    let stderr = String::from_utf8_lossy(&many.stderr);
    assert!(!many.status.success());
    assert!(
        stderr.contains("--seeds") && stderr.contains("1001"),
        "{stderr}"
    );
    assert!(!dir.exists(), "a refused --seeds made the output folder");

    // No seeds here: the print scale is what this test is about.
    let out = common::magic()
        .args(["paper", "--quiet", "--seeds", "0", "--dpi", "300", "--out"])
        .arg(&dir)
        .output()
        .expect("magic runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(dir.join("fig07.png")).unwrap();
    let at = png
        .windows(4)
        .position(|w| w == b"pHYs")
        .expect("a pHYs chunk");
    let ppm = u32::from_be_bytes(png[at + 4..at + 8].try_into().unwrap());
    assert_eq!(ppm, (300.0f64 / 0.0254).round() as u32);
    let img = image::load_from_memory(&png).unwrap();
    let (w, h) = (img.width(), img.height());
    assert!(
        (3124..=3126).contains(&w) && (2186..=2189).contains(&h),
        "{w} x {h} at 300 dpi"
    );
    std::fs::remove_dir_all(&dir).ok();
}
