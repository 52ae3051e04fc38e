//! Every number a command hands back is finite or an error (issue 20, item
//! 14), and CSV written by `writecsv` reads back as the table it is (item
//! 15): headers quote what needs quoting, and an x axis that overflows is
//! refused rather than written as `inf`.

mod common;

use common::SessionDirs as Dirs;

use magic::script::catalog::{Group, COMMANDS};
use rhai::Dynamic;

/// Every float in a result (maps and arrays walked), as (path, value).
fn floats(v: &Dynamic, at: &str, out: &mut Vec<(String, f64)>) {
    if let Ok(f) = v.as_float() {
        out.push((at.to_string(), f));
    } else if v.is_array() {
        for (i, e) in v.clone().into_array().unwrap().iter().enumerate() {
            floats(e, &format!("{at}[{i}]"), out);
        }
    } else if v.is_map() {
        for (k, e) in v.clone().cast::<rhai::Map>() {
            floats(&e, &format!("{at}.{k}"), out);
        }
    }
}

/// How each command that returns something is called on frames 1 and 2.
const CALLS: &[(&str, &str)] = &[
    ("welch", "welch(1, 9, 16)"),
    ("tfestimate", "tfestimate(1, 2, 9, 10, 16)"),
    ("coherence", "coherence(1, 2, 9, 16)"),
    ("resample", "resample(1, 9, 0.5)"),
    ("finddelay", "finddelay(1, 2)"),
    // spectra (issue 23)
    ("periodogram", "periodogram(1, 9)"),
    ("periodogram", "periodogram(1, 9, #{scaling: \"spectrum\", window: \"flattop\"})"),
    ("csd", "csd(1, 2, 9, 10, #{nperseg: 16})"),
    (
        "welch",
        "welch(1, 9, #{nperseg: 16, window: [\"kaiser\", 8.6], scaling: \"spectrum\", average: \"median\"})",
    ),
    ("coherence", "coherence(1, 2, 9, #{nperseg: 16, nfft: 32})"),
    ("tfestimate", "tfestimate(1, 2, 9, 10, 16, #{detrend: \"linear\"})"),
    ("finddelay", "finddelay(1, 2, #{integer: true, demean: false})"),
    ("finddelay", "finddelay(1, 2, #{integer: true, maxlag: 5})"),
    ("sinefit", "sinefit(1, 0.0)"),
    ("polyfit", "polyfit(1, 3)"),
    ("allan", "allan(1, 9, 10)"),
    ("adev", "adev(1, 9, 10, #{err: 11})"),
    ("oadev", "oadev(1, 9, 10, #{data_type: \"freq\", err: 11})"),
    ("mdev", "mdev(1, 9, 10, #{taus: \"all\", err: 11})"),
    ("tdev", "tdev(1, 9, 10, #{data_type: \"freq\", err: 11})"),
    ("hdev", "hdev(1, 9, 10, #{taus: \"decade\", err: 11})"),
    ("ohdev", "ohdev(1, 9, 10, #{data_type: \"freq\", err: 11})"),
    ("totdev", "totdev(1, 9, 10, #{err: 11})"),
    ("mtie", "mtie(1, 9, 10, #{data_type: \"freq\", err: 11})"),
    (
        "curvefit",
        "curvefit(|x, p| p[0] + p[1] * x, 1, [1.0, 1.0])",
    ),
    ("sinefit", "sinefit(1, 0.0, #{f0: 0.5})"),
    ("polyfit", "polyfit(1, 2, #{w: 2, cov: true})"),
    ("regress", "regress(1, 2)"),
    ("frlen", "frlen(1)"),
    // A design at the edges: order 100, a stop band from 1e-300 of the
    // rate, 200 dB: its polynomials overflow, which must be an error.
    (
        "iirfilter",
        "iirfilter(100, [1e-300, 0.4], \"stop\", 1.0, #{ftype: \"ellip\", rp: 0.1, rs: 200.0, output: \"ba\"})",
    ),
    (
        "iirfilter",
        "iirfilter(25, 1e-300, \"high\", 1.0, #{ftype: \"bessel\", output: \"zpk\"})",
    ),
    ("firwin", "firwin(1001, [1e-300, 0.25], 1.0, #{window: [\"kaiser\", 600.0]})"),
    ("xstep", "xstep(1)"),
    ("xstart", "xstart(1)"),
];

/// Frames 1 and 2 made hostile: steps and starts at the ends of the f64
/// range, values near overflow. Each is a different way for a result to
/// overflow or divide by zero.
const HOSTILE: &[&str] = &[
    // The case: a step of 1e-300 (a rate of 1e300 Hz).
    "ramp(1, 100); setscale(1, 0.0, 1e-300, \"s\"); ramp(2, 100); setscale(2, 0.0, 1e-300, \"s\");",
    // x far out: the axis's last point overflows to inf.
    "ramp(1, 100); setscale(1, -1e308, 1e307, \"s\"); ramp(2, 100); setscale(2, -1e308, 1e307, \"s\");",
    // A huge step: rates of 1e-300 Hz.
    "ramp(1, 100); setscale(1, 0.0, 1e300, \"s\"); ramp(2, 100); setscale(2, 0.0, 1e300, \"s\");",
    // Values near the top of the range: squares and sums overflow.
    "point(1, 100); ramp(1, 100); multc(1, 1.7e306, 1); setscale(1, 0.0, 0.01, \"s\"); \
     ramp(2, 100); multc(2, -1.7e306, 2); setscale(2, 0.0, 0.01, \"s\");",
    // setto over a span that overflows: every frame's step is inf.
    "ramp(1, 100); ramp(2, 100); point(1, 100); setto(-1.7e308, 1.7e308);",
];

#[test]
fn every_returned_number_is_finite_or_an_error() {
    // Each command of the signal group that returns a value has a call.
    for c in COMMANDS
        .iter()
        .filter(|c| c.group == Group::Signal && c.signature.contains("->"))
    {
        assert!(
            CALLS.iter().any(|(name, _)| *name == c.name),
            "`{}` returns a value: add its call to CALLS in tests/finite_out.rs",
            c.name
        );
    }
    let d = Dirs::new("finite-out", "returned");
    let mut bad = Vec::new();
    let mut refused = 0;
    for setup in HOSTILE {
        for (name, call) in CALLS {
            let mut s = d.session();
            let _ = s
                .run_source("setup.rhai", setup)
                .unwrap_or_else(|e| panic!("{setup}: {}", e.message));
            match s.run_source("call.rhai", call) {
                Ok(v) => {
                    let mut found = Vec::new();
                    floats(&v, name, &mut found);
                    for (at, f) in found.into_iter().filter(|(_, f)| !f.is_finite()) {
                        bad.push(format!("{setup} {call}: {at} = {f}"));
                    }
                }
                Err(e) => {
                    refused += 1;
                    // An error names its command, and is one line.
                    assert!(
                        e.message.starts_with(&format!("{name}: ")) && !e.message.contains('\n'),
                        "{call}: {}",
                        e.message
                    );
                }
            }
        }
    }
    assert!(bad.is_empty(), "non-finite results: {bad:#?}");
    assert!(refused > 0, "the hostile inputs never reached an overflow");
}

#[test]
fn polyfit_on_an_axis_that_overflows_is_an_error_not_a_hang() {
    // x(19) = -1e308 + 18·1e307: the product 1.8e308 overflows: the SVD of a NaN matrix would
    // never converge, so it must be refused before it.
    let d = Dirs::new("finite-out", "polyfit-inf");
    let mut s = d.session();
    let e = s
        .run_source(
            "p.rhai",
            "ramp(1, 100); setscale(1, -1e308, 1e307, \"s\"); polyfit(1, 3)",
        )
        .unwrap_err()
        .message;
    assert!(
        e.starts_with("polyfit: the x value of point 19 is inf: the x axis overflows"),
        "{e}"
    );
}

#[test]
fn polyfit_on_a_step_of_1e_300_is_an_ill_conditioned_error() {
    let d = Dirs::new("finite-out", "polyfit");
    let mut s = d.session();
    let e = s
        .run_source(
            "p.rhai",
            "ramp(1, 100); setscale(1, 0.0, 1e-300, \"s\"); polyfit(1, 3)",
        )
        .unwrap_err()
        .message;
    assert!(
        e.starts_with("polyfit: the fit is ill-conditioned: coefficient 0 (of x^3) would be"),
        "{e}"
    );
    // Numbers in the message are compact: 9.9e-299, not 300 zeros.
    assert!(e.contains("9.9e-299") && e.len() < 300, "{e}");
}

#[test]
fn a_tiny_resample_rate_is_shown_compactly() {
    let d = Dirs::new("finite-out", "resample");
    let mut s = d.session();
    let e = s
        .run_source(
            "r.rhai",
            "ramp(1, 100); setscale(1, 0.0, 1.0, \"s\"); resample(1, 2, 1e-300)",
        )
        .unwrap_err()
        .message;
    assert!(e.contains("1e-300 Hz") && e.len() < 200, "{e}");
}

/// The header and rows of a CSV file, by the csv crate.
fn parse(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn csv_headers_quote_commas_and_quotes_in_units() {
    let d = Dirs::new("finite-out", "csv");
    let mut s = d.session();
    for (unit, name) in [
        ("a,b", "x_a,b"),
        ("in\"", "x_in\""),
        ("m/s,\"x\"", "x_m/s,\"x\""),
    ] {
        let _ = s
            .run_source(
                "w.rhai",
                &format!("ramp(1, 3); setscale(1, 0.0, 1.0, {unit:?}); writecsv(\"t.csv\", [1]);"),
            )
            .unwrap_or_else(|e| panic!("{unit}: {}", e.message));
        let (header, rows) = parse(&d.out.join("t.csv"));
        assert_eq!(header, ["point", name, "f1"], "{unit}");
        assert_eq!(rows.len(), 3);
        assert!(rows.iter().all(|r| r.len() == 3), "{rows:?}");
        assert_eq!(rows[2], ["3", "2", "2"]);
    }
    // The project's own reader agrees, by name.
    let _ = s
        .run_source(
            "w.rhai",
            "ramp(1, 3); setscale(1, 0.0, 1.0, \"a,b\"); writecsv(\"t.csv\", [1]);",
        )
        .unwrap();
    std::fs::copy(d.out.join("t.csv"), d.data.join("t.csv")).unwrap();
    let n = s
        .run_source("r.rhai", "point(1, 3); readcsv(5, \"t.csv\", \"x_a,b\")")
        .unwrap();
    assert_eq!(n.as_int().unwrap(), 3);
    assert_eq!(s.workspace().frame(5).unwrap().values, [0.0, 1.0, 2.0]);
}

#[test]
fn an_x_axis_that_overflows_is_refused_not_written_as_inf() {
    let d = Dirs::new("finite-out", "csv-inf");
    let mut s = d.session();
    let e = s
        .run_source(
            "w.rhai",
            "ramp(1, 3); setscale(1, 1e308, 1e308, \"s\"); writecsv(\"inf.csv\", [1]);",
        )
        .unwrap_err()
        .message;
    assert!(
        e.starts_with("writecsv: the x value of point 3 of frame 1 would be inf:")
            && e.contains("setscale"),
        "{e}"
    );
    assert!(!d.out.join("inf.csv").exists());
    // At the edge of the range it is still written, and reads back.
    let _ = s
        .run_source(
            "w.rhai",
            "ramp(1, 2); setscale(1, 1e308, 7e307, \"s\"); writecsv(\"edge.csv\", [1]);",
        )
        .unwrap();
    let (_, rows) = parse(&d.out.join("edge.csv"));
    let x: f64 = rows[1][1].parse().unwrap();
    assert_eq!(x, 1e308 + 7e307);
}
