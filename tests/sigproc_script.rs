//! Every signal-processing command from a script, on a simulated trial and
//! on frames the script makes: results checked against closed forms, bad
//! input against its error message.

mod common;

use common::SessionDirs as Dirs;

use magic::rig::{SensorKind, TableKind};
use magic::script::Session;

fn float(s: &mut Session, expr: &str) -> f64 {
    let v = s
        .run_source("probe.rhai", expr)
        .unwrap_or_else(|e| panic!("{expr}: {}", e.message));
    v.as_float()
        .or_else(|_| v.as_int().map(|i| i as f64))
        .unwrap_or_else(|_| panic!("{expr}: not a number"))
}

fn error(s: &mut Session, script: &str) -> String {
    match s.run_source("bad.rhai", script) {
        Ok(v) => panic!("{script}: no error, gave {v}"),
        Err(e) => e.message,
    }
}

#[test]
fn every_signal_command_runs_from_a_script() {
    let d = Dirs::with_trial("sigproc", "all", SensorKind::Watson, TableKind::Horiz, 600);
    let mut s = d.session();
    let script = r#"
        // A 100 Hz test signal: 2 Hz sine of amplitude 3 plus noise.
        noise(1, 4000, 0.1, 42);
        setscale(1, 0.0, 0.01, "s");
        ramp(2, 4000);
        setscale(2, 0.0, 0.01, "s");
        multc(2, 0.02 * 2.0 * pie, 3);   // needs a range over the frames
        0
    "#;
    // multc works over the point range, like every MAGIC command.
    let _ = s.run_source("a.rhai", "point(1, 4000);").unwrap();
    let _ = s.run_source("b.rhai", script).unwrap();
    let _ = s
        .run_source(
            "c.rhai",
            r#"
        sinfr(3, 3, 0); multc(3, 3.0, 3); add(3, 1, 4); addc(4, 1.5, 4);
        butter(4, 5, 4, 10.0, "low");
        filtfilt(4, 6, 4, 10.0, "low");
        butter(4, 7, 2, [1.0, 4.0], "band");
        filtfilt(4, 8, 3, 0.5, "high");
        lfilter(4, 9, [0.5, 0.5], [1.0]);
        movmean(4, 10, 5);
        movmedian(4, 11, 5);
        detrend(4, 12);
        "#,
        )
        .unwrap();
    assert_eq!(float(&mut s, "frlen(5)"), 4000.0);
    assert_eq!(float(&mut s, "xstep(6)"), 0.01);
    // A sine fit of the zero-phase filtered signal: 2 Hz, amplitude 3
    // times |H|² of a 4-pole 10 Hz low-pass, phase 0 (sin at x = 0).
    let amp = float(&mut s, "sinefit(6, 2.0).amplitude");
    let r: f64 =
        (std::f64::consts::PI * 2.0 / 100.0).tan() / (std::f64::consts::PI * 10.0 / 100.0).tan();
    let g2 = 1.0 / (1.0 + r.powi(8));
    assert!((amp - 3.0 * g2).abs() < 0.01, "{amp} vs {}", 3.0 * g2);
    assert!(float(&mut s, "sinefit(6, 2.0).phase_deg").abs() < 0.3);
    assert!((float(&mut s, "sinefit(4, 0).f_hz") - 2.0).abs() < 1e-3);
    assert!((float(&mut s, "sinefit(4, 2.0).offset") - 1.5).abs() < 0.01);
    // Welch: the sine's power (A²/2 = 4.5) plus the noise's (0.01).
    let _ = s
        .run_source("w.rhai", "let w = welch(4, 13, 1024);")
        .unwrap();
    let total = float(&mut s, "w.total_power");
    assert!((total - 4.51).abs() < 0.05, "{total}");
    assert!((float(&mut s, "w.peak_hz") - 2.0).abs() < 0.1);
    assert_eq!(float(&mut s, "frlen(13)"), 513.0);
    assert_eq!(float(&mut s, "xstart(13)"), 0.0);
    assert!((float(&mut s, "xstep(13)") - 100.0 / 1024.0).abs() < 1e-12);
    // A transfer function and coherence of the 10 Hz low-pass.
    let _ = s.run_source(
        "t.rhai",
        "noise(20, 20000, 1.0, 7); setscale(20, 0, 0.01, \"s\"); butter(20, 21, 4, 10.0, \"low\");\
         tfestimate(20, 21, 22, 23, 512); coherence(20, 21, 24, 512);",
    )
    .unwrap();
    let k = (10.0 / (100.0 / 512.0)) as i64; // bin nearest 10 Hz
    let gain = float(
        &mut s,
        &format!("{{ point(1, 257); let a = frar(22); a[{k}] }}"),
    );
    assert!((gain - 0.707).abs() < 0.03, "{gain}");
    // Resample, decimate, interp, finddelay, xcorr.
    let _ = s.run_source(
        "r.rhai",
        "resample(4, 30, 3.0); decimate(4, 31, 4); interp(4, 31, 32); interp(4, 31, 33, \"cubic\");",
    )
    .unwrap();
    assert_eq!(float(&mut s, "frlen(30)"), 120.0);
    assert!((float(&mut s, "xstep(30)") - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(float(&mut s, "frlen(31)"), 1000.0);
    assert_eq!(float(&mut s, "frlen(33)"), 1000.0);
    // Frame 5 is the causal 10 Hz filter of 4: it lags.
    let lag = float(&mut s, "finddelay(6, 5).lag_s");
    assert!(lag > 0.01 && lag < 0.1, "{lag}");
    // A copy of frame 6 labelled 2.5 s later lags it by 2.5 s more.
    let _ = s
        .run_source(
            "o.rhai",
            "interp(6, 6, 35); setscale(35, 2.5, 0.01, \"s\");",
        )
        .unwrap();
    let lag2 = float(&mut s, "finddelay(6, 35).lag_s");
    assert!((lag2 - 2.5).abs() < 1e-6, "{lag2}");
    let lag3 = float(&mut s, "finddelay(35, 5).lag_s");
    assert!((lag3 - (lag - 2.5)).abs() < 1e-6, "{lag3} vs {lag}");
    let _ = s.run_source("x.rhai", "xcorr(4, 5, 34);").unwrap();
    assert_eq!(float(&mut s, "frlen(34)"), 7999.0);
    assert!((float(&mut s, "xstart(34)") + 39.99).abs() < 1e-9);
    // polyfit of a ramp on its axis: 0.02 per 0.01 s... x = 0.01 i, y = i.
    let slope = float(&mut s, "polyfit(2, 1)[0]");
    assert!((slope - 100.0).abs() < 1e-9, "{slope}");
    // Allan deviation of white noise: σ/√m at τ = m·0.01.
    assert_eq!(float(&mut s, "allan(1, 40, 41)"), 9.0);
    let a1 = float(&mut s, "{ point(1, 9); let a = frar(40); a[0] }");
    assert!((a1 - 0.1).abs() < 0.005, "{a1}");
    // frame(), fmt, npy round trip.
    s.run_source(
        "f.rhai",
        "frame(50, [1.5, -2, 3]); writenpy(50, \"f.npy\"); readnpy(51, \"../out/f.npy\");",
    )
    .map(|_| ())
    .unwrap_or_else(|e| assert!(e.message.contains("readnpy"), "{}", e.message));
    let bytes = std::fs::read(d.out.join("f.npy")).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    std::fs::copy(d.out.join("f.npy"), d.data.join("g.npy")).unwrap();
    assert_eq!(float(&mut s, "readnpy(51, \"g.npy\")"), 3.0);
    assert_eq!(float(&mut s, "{ point(1, 3); frar(51)[1] }"), -2.0);
    // noise is reproducible from its seed and differs between seeds.
    let _ = s
        .run_source(
            "n.rhai",
            "noise(52, 100, 2.0, 9); noise(53, 100, 2.0, 9); noise(54, 100, 2.0, 10);",
        )
        .unwrap();
    {
        let ws = s.workspace();
        let (a, b, c) = (
            ws.frame(52).unwrap(),
            ws.frame(53).unwrap(),
            ws.frame(54).unwrap(),
        );
        assert_eq!(a.values, b.values);
        assert_ne!(a.values, c.values);
    }
    // frame() and frar() are inverses over a range covering the frame.
    assert_eq!(
        float(
            &mut s,
            "{ frame(55, [4.0, 5.5, -1]); point(1, 3); frar(55)[2] }"
        ),
        -1.0
    );
    // A spectrum is written whole with its x in Hz.
    let _ = s
        .run_source("csv.rhai", "writecsv(\"psd.csv\", [13]);")
        .unwrap();
    let text = std::fs::read_to_string(d.out.join("psd.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("point,x_Hz,f13"));
    assert!(lines.next().unwrap().starts_with("1,0,"));
    assert_eq!(text.lines().count(), 514);
    let err = error(&mut s, "writecsv(\"bad.csv\", [13, 30]);");
    assert!(err.contains("must share length and step"), "{err}");
    let v = s.run_source("p.rhai", "fmt(2.0 / 3.0, 3)").unwrap();
    assert_eq!(v.into_string().unwrap(), "0.667");
    // A real trial channel works too, once labelled at 3 Hz.
    let _ = s.run_source(
        "trial.rhai",
        "point(1, 2048); readi2(60, \"phi.mg2\"); setscale(60, 0, 1.0 / 3, \"s\"); welch(60, 61, 128); butter(60, 62, 2, 0.5, \"low\");",
    )
    .unwrap();
    assert_eq!(float(&mut s, "frlen(61)"), 65.0);
    // Before any setto, readi2 labels a trial channel with the trial clock:
    // 3 Hz, sample k (point k + 1) at k/3 s, point 1 at 0 as truth.csv's t.
    let _ = s.run_source("r2.rhai", "readi2(63, \"phi.mg2\");").unwrap();
    assert!((float(&mut s, "xstep(63)") - 1.0 / 3.0).abs() < 1e-15);
    assert_eq!(float(&mut s, "xstart(63)"), 0.0);
}

#[test]
fn bad_input_gives_clear_errors_naming_the_command() {
    let d = Dirs::with_trial("sigproc", "bad", SensorKind::Watson, TableKind::Horiz, 600);
    let mut s = d.session();
    let _ = s
        .run_source(
            "a.rhai",
            "noise(1, 1000, 1.0, 1); setscale(1, 0, 0.01, \"s\"); ramp(2, 10);",
        )
        .unwrap();
    std::fs::write(
        d.data.join("irr.csv"),
        "# logger v2\nt,gx\n0.00,1\n0.01,2\n# a comment\n0.02,3\n0.05,4\n0.06,5\n",
    )
    .unwrap();
    std::fs::write(
        d.data.join("ok.csv"),
        "# logger\nt,gx\n10.00,1\n10.01,2\n10.02,3\n",
    )
    .unwrap();
    assert_eq!(float(&mut s, "readcsv(7, \"ok.csv\", \"gx\", \"t\")"), 3.0);
    assert_eq!(float(&mut s, "xstart(7)"), 10.0);
    assert!((float(&mut s, "xstep(7)") - 0.01).abs() < 1e-12);
    let mut wrong = Vec::new();
    for (script, want) in [
        (
            "butter(1, 3, 4, 60.0, \"low\");",
            "butter: corner 60 Hz must lie strictly between 0 and half the sample rate, 50 Hz",
        ),
        (
            "butter(1, 3, 4, 10.0, \"notch\");",
            "\"low\", \"high\", \"band\" or \"stop\"",
        ),
        (
            "butter(1, 3, 4, 10.0, \"band\");",
            "takes its two edges as [f1, f2], found 1 numbers",
        ),
        ("butter(1, 3, 0, 10.0, \"low\");", "order is 0"),
        ("filtfilt(2, 3, 6, 0.1, \"low\");", "needs more than"),
        (
            "butter(9, 3, 4, 10.0, \"low\");",
            "frame 9 has never been written",
        ),
        ("lfilter(1, 3, [1.0], [0.0]);", "a[0] must not be 0"),
        (
            "lfilter(1, 3, [1.0, \"x\"], [1.0]);",
            "b[1] must be a number",
        ),
        ("movmean(1, 3, 0);", "window of 0 points"),
        ("welch(1, 3, 5000);", "longer than the signal"),
        (
            "resample(1, 3, 1e-300);",
            "1e-300 Hz would leave 1 of frame 1's 1000 points",
        ),
        ("decimate(1, 3, 0);", "factor 0"),
        ("finddelay(1, 2);", "frames 1 and 2 have different x steps"),
        (
            "{ point(1, 10); add(1, 2, 3) }",
            "frames 1 and 2 have different x steps, 0.01 and 1",
        ),
        ("tfestimate(1, 1, 5, 5, 64);", "both 5"),
        (
            "{ frame(6, [1, 2, 3]); setscale(6, 0, 1, \"s\"); allan(6, 3, 4) }",
            "at least 10 samples",
        ),
        ("noise(3, 0, 1.0, 1);", "length is 0"),
        ("noise(3, 10, -1.0, 1);", "sigma is -1"),
        ("frame(3, [1.0, 1e400]);", "not a finite number"),
        ("setscale(1, 0, 0, \"s\");", "dx is 0"),
        (
            "setscale(1, 0, 0.1, \"a very long unit name\");",
            "at most 16",
        ),
        ("polyfit(1, 20);", "degree 20"),
        ("sinefit(1, 70.0);", "not below half the sample rate"),
        (
            "{ setscale(2, 100, 1, \"s\"); interp(1, 2, 3) }",
            "outside the source's x range",
        ),
        ("readnpy(3, \"phi.mg2\");", "not a NumPy .npy file"),
        ("writenpy(1, \"/etc/x.npy\");", "writenpy"),
        ("fmt(1.0, 40);", "digits must lie in 0..=17"),
        (
            "readcsv(3, \"irr.csv\", \"gx\", \"t\");",
            "irr.csv', line 7: the time column 't' is not at a steady rate: the interval from \
             the line before is 30 ms, where the first interval (line 3 to line 4) is 10 ms; \
             give readcsv the option rate",
        ),
        (
            "readcsv(3, \"irr.csv\", \"gx\", \"time\");",
            "no column named 'time'",
        ),
    ] {
        let message = error(&mut s, script);
        if !message.contains(want) || message.contains("NaN") {
            wrong.push(format!("{script}: {message}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // Failed commands left frame 3 unwritten.
    assert!(s.workspace().frame(3).is_none());
}
