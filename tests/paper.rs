//! `magic paper` end to end: every figure is a PNG and both reports show it.

use magic::paper::{generate, PaperOptions};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

#[test]
fn paper_writes_every_figure_and_both_reports() {
    let dir = std::env::temp_dir().join(format!("magic-paper-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let report = generate(&PaperOptions {
        out_dir: dir.clone(),
        progress: false,
        threads: 0,
    })
    .expect("paper generation succeeds");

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
        assert!(
            html.contains(&format!("<!-- {name} -->")),
            "report.html lacks {name}"
        );
        assert!(
            html.contains(&format!("Figure {n}.")),
            "report.html lacks Figure {n}"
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
    let dir = std::env::temp_dir().join(format!("magic-plotcmd-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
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
           let g = figure("PSD"); spectrum(g, 51, "line", "psd", 0.132, 1000.0); save(g, "psd.png");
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
