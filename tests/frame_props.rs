//! Property tests: the frame commands of `magic::frames::Workspace` against
//! naive reference implementations written here from the rules in
//! `src/frames/mod.rs` and `docs/commands.md`, and the file readers against
//! their writers.
//!
//! The rules under test, as documented:
//! - a command reads and writes only the points of the range; the
//!   destination keeps its other points and is extended with zeros if it was
//!   shorter than the range's end (or did not exist);
//! - a source must exist and reach the end of the range;
//! - a result holding NaN or infinity is an error naming the first such
//!   point, and the destination is left unchanged.

mod common;

use magic::frames::{FrameError, Workspace, MAX_FRAMES, MAX_POINTS};
use proptest::prelude::*;
use proptest::test_runner::Config;

/// Frame numbers used: sources 1 and 2, destination 3 (or a source, in place).
const A: i64 = 1;
const B: i64 = 2;
const D: i64 = 3;

/// Values a trial frame might hold, with a rare huge one so that overflow to
/// infinity is exercised too.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        20 => -1.0e4..1.0e4f64,
        2 => Just(0.0),
        1 => prop_oneof![Just(1.0e300), Just(-1.0e300), Just(f64::MAX)],
    ]
}

/// A case: two source frames of one length, an optional old destination of
/// its own length, and a range inside the sources (or, rarely, past them).
#[derive(Debug, Clone)]
struct Case {
    a: Vec<f64>,
    b: Vec<f64>,
    old_dest: Option<Vec<f64>>,
    first: usize,
    last: usize,
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..40)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(value(), n),
                prop::collection::vec(value(), n),
                prop::option::of(prop::collection::vec(-100.0..100.0f64, 0..50)),
                1..=n,
                1..=n + 2, // sometimes past the sources' end
            )
        })
        .prop_map(|(a, b, old_dest, first, span)| {
            let last = (first + span - 1).max(first);
            Case {
                a,
                b,
                old_dest,
                first,
                last,
            }
        })
}

fn workspace(case: &Case) -> Workspace {
    let mut ws = Workspace::new();
    ws.set_frame("test", A, case.a.clone()).unwrap();
    ws.set_frame("test", B, case.b.clone()).unwrap();
    if let Some(old) = &case.old_dest {
        // An old frame of no points is "never written"; skip it.
        if !old.is_empty() {
            ws.set_frame("test", D, old.clone()).unwrap();
        }
    }
    ws.point(case.first as i64, case.last as i64).unwrap();
    ws
}

fn old_dest(case: &Case) -> Option<Vec<f64>> {
    case.old_dest.clone().filter(|v| !v.is_empty())
}

/// The documented store rule: only the range is written, a short or new
/// destination is zero-extended to the range's end.
fn stored(old: Option<&[f64]>, first: usize, result: &[f64]) -> Vec<f64> {
    let mut v = old.map(<[f64]>::to_vec).unwrap_or_default();
    let last = first + result.len() - 1;
    if v.len() < last {
        v.resize(last, 0.0);
    }
    v[first - 1..last].copy_from_slice(result);
    v
}

/// What the workspace must hold in `D` after a point-by-point command whose
/// reference result over the range is `result`, or the error it must give.
fn check_map(
    case: &Case,
    ws: &Workspace,
    outcome: Result<(), FrameError>,
    result: impl Fn(usize) -> f64,
) -> Result<(), TestCaseError> {
    let old = old_dest(case);
    let dest_now = ws.frame(D as usize).map(|f| f.values.clone());
    if case.last > case.a.len() {
        let err = outcome.expect_err("a source shorter than the range must fail");
        prop_assert!(
            matches!(err, FrameError::PastEnd { .. }),
            "wrong error: {err}"
        );
        prop_assert_eq!(dest_now, old, "a failed command wrote its destination");
        return Ok(());
    }
    let want: Vec<f64> = (case.first..=case.last).map(&result).collect();
    if let Some(i) = want.iter().position(|v| !v.is_finite()) {
        let err = outcome.expect_err("a non-finite result must fail");
        match err {
            FrameError::NotFiniteResult { point, frame, .. } => {
                prop_assert_eq!(point, case.first + i, "the error names the first bad point");
                prop_assert_eq!(frame, D as usize);
            }
            other => prop_assert!(false, "wrong error: {other}"),
        }
        prop_assert_eq!(dest_now, old, "a failed command wrote its destination");
        return Ok(());
    }
    prop_assert!(outcome.is_ok(), "{:?}", outcome);
    let expected = stored(old.as_deref(), case.first, &want);
    prop_assert_eq!(dest_now.unwrap(), expected);
    Ok(())
}

fn config() -> Config {
    Config {
        cases: 96,
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn frame_with_frame_arithmetic(case in case(), op in 0usize..4) {
        let mut ws = workspace(&case);
        let (a, b) = (&case.a, &case.b);
        let outcome = match op {
            0 => ws.add(A, B, D),
            1 => ws.sub(A, B, D),
            2 => ws.mult(A, B, D),
            _ => ws.div(A, B, D),
        };
        check_map(&case, &ws, outcome, |p| {
            let (x, y) = (a[p - 1], b[p - 1]);
            match op {
                0 => x + y,
                1 => x - y,
                2 => x * y,
                _ => x / y,
            }
        })?;
    }

    #[test]
    fn frame_with_constant_arithmetic(case in case(), c in value(), op in 0usize..2) {
        let mut ws = workspace(&case);
        let a = &case.a;
        let outcome = if op == 0 { ws.addc(A, c, D) } else { ws.multc(A, c, D) };
        check_map(&case, &ws, outcome, |p| if op == 0 { a[p - 1] + c } else { a[p - 1] * c })?;
    }

    #[test]
    fn non_finite_constants_are_refused_and_write_nothing(
        case in case(),
        c in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ) {
        let mut ws = workspace(&case);
        prop_assert!(ws.addc(A, c, D).is_err());
        prop_assert!(ws.multc(A, c, D).is_err());
        prop_assert_eq!(ws.frame(D as usize).map(|f| f.values.clone()), old_dest(&case));
    }

    #[test]
    fn sine_and_cosine_in_degrees_and_radians(case in case(), degrees: bool, cosine: bool) {
        let mut ws = workspace(&case);
        let outcome = if cosine { ws.cosfr(A, D, degrees) } else { ws.sinfr(A, D, degrees) };
        if case.last > case.a.len() {
            prop_assert!(matches!(outcome, Err(FrameError::PastEnd { .. })), "{:?}", outcome);
            return Ok(());
        }
        // Compared with a tolerance against std's own conversion (the engine
        // scales by π/180 itself), for arguments up to 10⁴ and beyond.
        let want: Vec<f64> = case.a[case.first - 1..case.last]
            .iter()
            .map(|&v| {
                let x = if degrees { v.to_radians() } else { v };
                if cosine { x.cos() } else { x.sin() }
            })
            .collect();
        prop_assert!(outcome.is_ok());
        let got = &ws.frame(D as usize).unwrap().values;
        let expected = stored(old_dest(&case).as_deref(), case.first, &want);
        prop_assert_eq!(got.len(), expected.len());
        for (p, (g, e)) in got.iter().zip(&expected).enumerate() {
            // sin/cos of |x| up to 1.8e308 lose all precision; the engine
            // and the reference agree to within the argument's rounding.
            let arg = case.a.get(p).copied().unwrap_or(0.0).abs();
            let tol = if arg < 1e5 { 1e-9 } else { 2.0 };
            prop_assert!((g - e).abs() <= tol, "point {}: {} against {}", p + 1, g, e);
        }
    }

    #[test]
    fn integer_shift_delays_inside_the_range(case in case(), n in -6i64..=6, in_place: bool) {
        let mut ws = workspace(&case);
        let dest = if in_place { A } else { D };
        let old: Option<Vec<f64>> = if in_place { Some(case.a.clone()) } else { old_dest(&case) };
        let outcome = ws.shift(A, n as f64, dest);
        if case.last > case.a.len() {
            prop_assert!(matches!(outcome, Err(FrameError::PastEnd { .. })), "{:?}", outcome);
            return Ok(());
        }
        prop_assert!(outcome.is_ok(), "{:?}", outcome);
        // D[p] = S[p − n] where p − n lies in the range, else D keeps its
        // value there (zero if it had none).
        let want: Vec<f64> = (case.first..=case.last)
            .map(|p| {
                let from = p as i64 - n;
                if from >= case.first as i64 && from <= case.last as i64 {
                    case.a[from as usize - 1]
                } else {
                    old.as_ref().and_then(|o| o.get(p - 1)).copied().unwrap_or(0.0)
                }
            })
            .collect();
        let expected = stored(old.as_deref(), case.first, &want);
        prop_assert_eq!(&ws.frame(dest as usize).unwrap().values, &expected);
    }

    #[test]
    fn derivative_is_exact_on_quartics(
        coeffs in prop::collection::vec(-3.0..3.0f64, 5),
        n in 5usize..40,
        first in 1usize..8,
        span in 0usize..40,
    ) {
        // p(k) = Σ c_j (k/10)^j, sampled at point numbers k; dp/dk is exact
        // for the five-point stencils (degree ≤ 4), at the range's ends too.
        let p = |k: f64| {
            let x = k / 10.0;
            coeffs.iter().rev().fold(0.0, |acc, c| acc * x + c)
        };
        let dp = |k: f64| {
            let x = k / 10.0;
            (1..5).map(|j| j as f64 * coeffs[j] * x.powi(j as i32 - 1)).sum::<f64>() / 10.0
        };
        let first = first.min(n);
        let last = (first + span).min(n);
        let mut ws = Workspace::new();
        ws.set_frame("test", A, (1..=n).map(|k| p(k as f64)).collect()).unwrap();
        ws.point(first as i64, last as i64).unwrap();
        let outcome = ws.derivx(A, D);
        let len = last - first + 1;
        if len < 3 {
            prop_assert!(outcome.is_err(), "a derivative needs three points");
            prop_assert!(ws.frame(D as usize).is_none());
            return Ok(());
        }
        prop_assert!(outcome.is_ok());
        let d = &ws.frame(D as usize).unwrap().values;
        prop_assert_eq!(d.len(), last);
        for k in 1..first {
            prop_assert_eq!(d[k - 1], 0.0, "point {} outside the range", k);
        }
        let scale = 1.0 + coeffs.iter().map(|c| c.abs()).sum::<f64>() * 16.0;
        for k in first..=last {
            let want = if len >= 5 {
                dp(k as f64)
            } else {
                // Fewer than five points: second-order differences, exact
                // only for quadratics, so compare with the reference stencil.
                let s: Vec<f64> = (first..=last).map(|j| p(j as f64)).collect();
                let i = k - first;
                match i {
                    0 => (-3.0 * s[0] + 4.0 * s[1] - s[2]) / 2.0,
                    i if i == len - 1 => (3.0 * s[i] - 4.0 * s[i - 1] + s[i - 2]) / 2.0,
                    i => (s[i + 1] - s[i - 1]) / 2.0,
                }
            };
            prop_assert!(
                (d[k - 1] - want).abs() <= 1e-11 * scale,
                "point {} of {}..{}: {} against {}", k, first, last, d[k - 1], want
            );
        }
    }

    #[test]
    fn integral_is_the_cumulative_trapezoid(case in case()) {
        let mut ws = workspace(&case);
        let outcome = ws.integx(A, D);
        if case.last > case.a.len() {
            prop_assert!(matches!(outcome, Err(FrameError::PastEnd { .. })), "{:?}", outcome);
            return Ok(());
        }
        let s = &case.a[case.first - 1..case.last];
        let mut want = vec![0.0];
        for i in 1..s.len() {
            // Re-summed from scratch at each point, not carried along.
            let area: f64 = (1..=i).map(|j| (s[j - 1] + s[j]) / 2.0).sum();
            want.push(area);
        }
        if want.iter().any(|v| !v.is_finite()) {
            prop_assert!(outcome.is_err());
            return Ok(());
        }
        prop_assert!(outcome.is_ok());
        let got = &ws.frame(D as usize).unwrap().values;
        let expected = stored(old_dest(&case).as_deref(), case.first, &want);
        let big = s.iter().map(|v| v.abs()).fold(0.0, f64::max) * s.len() as f64;
        for (p, (g, e)) in got.iter().zip(&expected).enumerate() {
            prop_assert!((g - e).abs() <= 1e-12 * big, "point {}: {} against {}", p + 1, g, e);
        }
    }

    #[test]
    fn integral_of_a_line_is_exact(slope in -5.0..5.0f64, offset in -5.0..5.0f64, n in 2usize..40, first in 1usize..10) {
        let first = first.min(n - 1);
        let mut ws = Workspace::new();
        ws.set_frame("test", A, (1..=n).map(|k| slope * k as f64 + offset).collect()).unwrap();
        ws.point(first as i64, n as i64).unwrap();
        ws.integx(A, D).unwrap();
        let d = &ws.frame(D as usize).unwrap().values;
        let antiderivative = |k: f64| slope * k * k / 2.0 + offset * k;
        for k in first..=n {
            let want = antiderivative(k as f64) - antiderivative(first as f64);
            prop_assert!((d[k - 1] - want).abs() < 1e-9, "point {}: {} against {}", k, d[k - 1], want);
        }
    }

    #[test]
    fn examine_clips_to_the_frame_and_agrees_with_naive_statistics(
        values in prop::collection::vec(-1.0e4..1.0e4f64, 1..40),
        first in 1usize..45,
        span in 0usize..50,
    ) {
        let mut ws = Workspace::new();
        ws.set_frame("test", A, values.clone()).unwrap();
        let last = first + span;
        ws.point(first as i64, last as i64).unwrap();
        let outcome = ws.examine(A);
        if first > values.len() {
            prop_assert!(matches!(outcome, Err(FrameError::PastEnd { .. })), "{:?}", outcome);
            return Ok(());
        }
        let v = &values[first - 1..last.min(values.len())];
        let stats = outcome.unwrap();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        // One-pass textbook variance, a different formula from the engine's.
        let sum_sq: f64 = v.iter().map(|x| x * x).sum();
        let var = if v.len() > 1 { ((sum_sq - n * mean * mean) / (n - 1.0)).max(0.0) } else { 0.0 };
        prop_assert_eq!(stats.n, v.len());
        prop_assert_eq!(stats.min, v.iter().copied().fold(f64::INFINITY, f64::min));
        prop_assert_eq!(stats.max, v.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        prop_assert!((stats.mean - mean).abs() <= 1e-9, "{} against {}", stats.mean, mean);
        prop_assert!((stats.std - var.sqrt()).abs() <= 1e-5, "{} against {}", stats.std, var.sqrt());
        prop_assert!(stats.min <= stats.mean && stats.mean <= stats.max);
    }

    #[test]
    fn point_accepts_exactly_the_documented_ranges(first in -3i64..40, last in -3i64..40, huge: bool) {
        let last = if huge { MAX_POINTS as i64 - 20 + last } else { last };
        let mut ws = Workspace::new();
        ws.point(2, 7).unwrap();
        let ok = first >= 1 && last >= first && last <= MAX_POINTS as i64;
        let outcome = ws.point(first, last);
        prop_assert_eq!(outcome.is_ok(), ok, "point({}, {}): {:?}", first, last, outcome);
        let range = ws.range();
        if ok {
            prop_assert_eq!((range.first as i64, range.last as i64), (first, last));
        } else {
            prop_assert_eq!((range.first, range.last), (2, 7), "a refused range changed the range");
        }
    }

    #[test]
    fn frame_numbers_are_1_to_256(n in -5i64..300) {
        let mut ws = Workspace::new();
        let outcome = ws.set_frame("test", n, vec![1.0]);
        prop_assert_eq!(outcome.is_ok(), (1..=MAX_FRAMES as i64).contains(&n));
        if let Err(e) = outcome {
            prop_assert!(e.to_string().contains(&format!("frame {n} does not exist")), "{}", e);
        }
    }
}

// ---- the readers ------------------------------------------------------------

/// A file in the temporary folder, removed when dropped (also when a
/// property fails and returns early).
struct TempFile(std::path::PathBuf);

impl std::ops::Deref for TempFile {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::path::Path> for TempFile {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn temp_file(name: &str) -> TempFile {
    TempFile(common::scratch_path("props", name))
}

/// Finite floats of every magnitude, subnormals included.
fn any_finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
        -1.0e6..1.0e6f64,
    ]
}

proptest! {
    #![proptest_config(Config { cases: 64, failure_persistence: None, ..Config::default() })]

    #[test]
    fn mg2_round_trips_every_count(counts in prop::collection::vec(any::<i16>(), 0..300), take in 0usize..400) {
        let path = temp_file(&format!("rt-{}.mg2", counts.len()));
        magic::io::mg2::write_i2(&path, &counts).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        prop_assert_eq!(bytes.len(), counts.len() * 2);
        // Little-endian, no header, byte for byte.
        for (i, c) in counts.iter().enumerate() {
            prop_assert_eq!([bytes[2 * i], bytes[2 * i + 1]], c.to_le_bytes());
        }
        prop_assert_eq!(magic::io::mg2::read_i2(&path).unwrap(), counts.clone());
        let prefix = magic::io::mg2::read_i2_prefix(&path, counts.len() as u64, take).unwrap();
        prop_assert_eq!(&prefix[..], &counts[..take.min(counts.len())]);
        if !counts.is_empty() {
            prop_assert!(magic::io::mg2::read_i2_prefix(&path, counts.len() as u64 - 1, take).is_err());
        }
    }

    #[test]
    fn ascii_numbers_round_trip_with_any_separators(
        values in prop::collection::vec(any_finite(), 1..60),
        seps in prop::collection::vec(prop_oneof![Just(" "), Just(","), Just("\n"), Just("\t"), Just(", "), Just("\r\n"), Just("  ,\n")], 60),
        exponent in prop::collection::vec(any::<bool>(), 60),
    ) {
        let mut text = String::new();
        for (i, v) in values.iter().enumerate() {
            if exponent[i] { text.push_str(&format!("{v:e}")) } else { text.push_str(&format!("{v}")) }
            text.push_str(seps[i]);
        }
        let path = std::path::Path::new("numbers");
        let parsed = magic::io::ascii::parse_numbers(path, &text).unwrap();
        prop_assert_eq!(&parsed, &values);
        // And through a file, as the writer writes it.
        let file = temp_file("numbers");
        magic::io::ascii::write_numbers(&file, &values).unwrap();
        prop_assert_eq!(magic::io::ascii::read_numbers(&file).unwrap(), values);
    }

    #[test]
    fn csv_columns_round_trip(
        rows in prop::collection::vec(prop::collection::vec(any_finite(), 3), 1..40),
        by_name: bool,
        column in 0usize..3,
    ) {
        use magic::io::csv::{CsvColumn, Table};
        let table = Table {
            header: vec!["t".into(), "yaw rate".into(), "f3".into()],
            rows: rows.clone(),
        };
        let file = temp_file("table.csv");
        magic::io::csv::write_table(&file, &table).unwrap();
        let which = if by_name {
            CsvColumn::Name(table.header[column].clone())
        } else {
            CsvColumn::Number(column + 1)
        };
        let want: Vec<f64> = rows.iter().map(|r| r[column]).collect();
        prop_assert_eq!(magic::io::csv::read_column(&file, &which).unwrap(), want.clone());
        let bytes = std::fs::read(&file).unwrap();
        prop_assert_eq!(magic::io::csv::parse_column(&file, &bytes, &which).unwrap(), want);
    }

    #[test]
    fn text_that_is_not_a_finite_number_is_an_error_naming_its_line(
        good in prop::collection::vec(-1.0e3..1.0e3f64, 0..10),
        bad in prop_oneof![Just("NaN".to_string()), Just("inf".to_string()), Just("-inf".to_string()), Just("1e999".to_string()), "[a-z]{1,8}".prop_map(String::from)],
    ) {
        let mut text: String = good.iter().map(|v| format!("{v}\n")).collect();
        text.push_str(&bad);
        text.push('\n');
        let err = magic::io::ascii::parse_numbers(std::path::Path::new("limfr"), &text).unwrap_err();
        let message = err.to_string();
        prop_assert!(message.contains(&format!("'limfr', line {}", good.len() + 1)), "{}", message);
    }
}
