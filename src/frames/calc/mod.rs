//! Frame expressions: `calc D "f24*cosd(f5) + f20*sind(f5)"` evaluates a
//! formula over frames in one pass (as NumPy's numexpr does), with the rules
//! of the other commands: every frame the formula names must exist, cover
//! the point range and share one x step; the result is checked finite before
//! anything is stored; on any error the destination is unchanged.
//!
//! The formula is parsed by recursive descent into a tape of stack
//! operations, then run over the range a chunk of [`CHUNK`] points at a time,
//! so the intermediate values stay in the cache. Syntax: numbers (`2`,
//! `0.5`, `1e-3`), frames `fN`, `+ - * / ^` (`^` binds tightest and to the
//! right, `-x^2` is `-(x^2)`), unary minus, parentheses, the functions
//! `sin cos tan asin acos atan sqrt abs exp ln log10`, `sind cosd tand` (of
//! degrees), `atan2(y, x)` (radians) and `atan2d(y, x)` (degrees), and the
//! constants `pi` (also `pie`, the memo's spelling) and `g` (the memo's
//! 9.8062 m/s²). `sind(x)` is bit for bit `sinfr`'s sine of degrees, and
//! `atan2d` is `atan2fr`'s.
//!
//! One file a job: `tape.rs` (what a compiled formula is), `parse.rs`
//! (text to tape), `run.rs` (the tape over the range, and `calc`).

mod parse;
mod run;
mod tape;

pub use self::parse::compile;
pub use self::tape::{Program, CHUNK, MAX_DEPTH, MAX_FORMULA_CHARS, MAX_TAPE};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Workspace;

    fn ws(frames: &[(i64, Vec<f64>)]) -> Workspace {
        let mut ws = Workspace::new();
        let n = frames[0].1.len();
        for (f, v) in frames {
            ws.set_frame("test", *f, v.clone()).unwrap();
        }
        ws.point(1, n as i64).unwrap();
        ws
    }

    fn eval(formula: &str) -> f64 {
        let mut w = ws(&[(1, vec![2.0]), (2, vec![-3.0])]);
        w.calc(9, formula).unwrap();
        w.frame(9).unwrap().values[0]
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(eval("1 + 2 * 3"), 7.0);
        assert_eq!(eval("(1 + 2) * 3"), 9.0);
        assert_eq!(eval("2 ^ 3 ^ 2"), 512.0);
        assert_eq!(eval("-f1 ^ 2"), -4.0);
        assert_eq!(eval("2 ^ -1"), 0.5);
        assert_eq!(eval("8 / 4 / 2"), 1.0);
        assert_eq!(eval("10 - 4 - 3"), 3.0);
        assert_eq!(eval("f1 * f2 - -f2"), -9.0);
        assert_eq!(eval("1e-3 * 2E3 + .5"), 2.5);
        assert_eq!(eval("atan2d(1, -1)"), 135.0);
        assert_eq!(eval("sqrt(abs(f2) + 1) + ln(exp(0)) + log10(100)"), 4.0);
        assert_eq!(eval("g"), crate::memo::GRAVITY_M_S2);
        assert_eq!(eval("pi"), std::f64::consts::PI);
        assert!((eval("sind(30) + cosd(60) + tand(45)") - 2.0).abs() < 1e-15);
        assert!((eval("asin(1) + acos(1) + atan(1) - 3*pi/4")).abs() < 1e-15);
        assert!((eval("sin(pi/2) * cos(0) + tan(0) + atan2(0, 1)") - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_formula_over_frames_matches_the_commands_bit_for_bit() {
        let n = 1000; // three chunks and a tail, not a multiple of 4
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() * 3.0).collect();
        let d: Vec<f64> = (0..n).map(|i| i as f64 * 0.71 - 300.0).collect();
        let mut w = ws(&[(1, a), (2, d)]);
        w.point(3, n as i64 - 2).unwrap();
        w.calc(10, "f1*cosd(f2) - f1*sind(f2)").unwrap();
        w.cosfr(2, 11, true).unwrap();
        w.mult(1, 11, 11).unwrap();
        w.sinfr(2, 12, true).unwrap();
        w.mult(1, 12, 12).unwrap();
        w.sub(11, 12, 12).unwrap();
        assert!(w.values("t", 10).unwrap() == w.values("t", 12).unwrap());
        // The shared slot: one per frame and unit, whatever the use.
        let p = compile("sind(f2)*cosd(f2) + sin(f2) - cosd(f1) + sind(f2 + 0)").unwrap();
        assert_eq!(p.trig, [(0, true), (0, false), (1, true)]);
        w.calc(13, "sind(f2)*cosd(f2) + sin(f2) + cosd(f2 + 0) - cos(f1)")
            .unwrap();
        w.sinfr(2, 14, true).unwrap();
        w.cosfr(2, 15, true).unwrap();
        w.mult(14, 15, 14).unwrap();
        w.sinfr(2, 15, false).unwrap();
        w.add(14, 15, 14).unwrap();
        w.cosfr(2, 15, true).unwrap();
        w.add(14, 15, 14).unwrap();
        w.cosfr(1, 15, false).unwrap();
        w.sub(14, 15, 14).unwrap();
        assert!(w.values("t", 13).unwrap() == w.values("t", 14).unwrap());
        // Points outside the range are zero in a new destination.
        assert_eq!(w.frame(10).unwrap().values[..2], [0.0, 0.0]);
        assert_eq!(w.frame(10).unwrap().values.len(), n - 2);
    }

    #[test]
    fn errors_name_the_column_and_leave_the_destination_alone() {
        let mut w = ws(&[(1, vec![1.0, 0.0, 4.0]), (2, vec![5.0; 3])]);
        w.set_frame("test", 5, vec![7.0; 3]).unwrap();
        w.set_frame("test", 6, vec![1.0; 2]).unwrap();
        let cases = [
            ("f1 + ", "column 6 of the formula: expected a number"),
            ("f1 + (f2", "column 9 of the formula: expected ')'"),
            ("f1 $ 2", "column 4 of the formula: '$' is not part"),
            ("2 * foo(f1)", "column 5 of the formula: unknown name 'foo'"),
            (
                "f300 + 1",
                "column 1 of the formula: frame f300 does not exist",
            ),
            ("atan2(f1)", "column 9 of the formula: expected ','"),
            ("f1 f2", "column 4 of the formula: unexpected frame f2"),
            ("", "column 1 of the formula: the formula is empty"),
            ("pi(2)", "'pi' is a constant"),
            ("f3 + 1", "calc: frame 3 has never been written"),
            ("f6 * 2", "runs past the end of frame 6"),
            (
                "1 / f1 + 2",
                "point 2 of frame 5 would be inf: the operation at column 3",
            ),
            (
                "sqrt(f1 - 2)",
                "point 1 of frame 5 would be NaN: the operation at column 1",
            ),
        ];
        for (formula, expected) in cases {
            let err = w.calc(5, formula).unwrap_err().to_string();
            assert!(err.contains(expected), "{formula}: {err}");
            assert_eq!(w.frame(5).unwrap().values, [7.0; 3], "{formula}");
        }
        let long = "1+".repeat(MAX_FORMULA_CHARS / 2) + "1";
        assert!(w
            .calc(5, &long)
            .unwrap_err()
            .to_string()
            .contains("characters"));
        let ops = "+1".repeat(MAX_TAPE / 2 + 1);
        let err = w.calc(5, &format!("1{ops}")).unwrap_err().to_string();
        assert!(err.contains("operations"), "{err}");
        let deep = format!("{}f1{}", "f1+(".repeat(40), ")".repeat(40));
        let err = w.calc(5, &deep).unwrap_err().to_string();
        assert!(err.contains("deeper"), "{err}");
        // Frames of different steps are refused, as by add.
        w.setscale(2, 0.0, 0.5, "s").unwrap();
        let err = w.calc(5, "f1 + f2").unwrap_err().to_string();
        assert!(err.contains("different x steps"), "{err}");
        assert_eq!(w.frame(5).unwrap().values, [7.0; 3]);
    }
}
