//! Frame by frame, where two runs on one trial part: the tool that shows
//! where a port departs from the original macro.

use crate::frames::Workspace;

/// How one frame of run A compares with the same frame of run B.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameDiff {
    pub frame: usize,
    /// Points held by each run (`None`: the run never wrote the frame).
    pub len_a: Option<usize>,
    pub len_b: Option<usize>,
    /// The largest |A − B| over the points both hold, the point (from 1)
    /// where it occurs and the two values there.
    pub max_abs: f64,
    pub point: usize,
    pub a: f64,
    pub b: f64,
    /// The largest |A| over those points: what the difference is small against.
    pub scale: f64,
    /// The largest difference of the x labelling (`setto`) over those
    /// points, relative to the x span.
    pub x_diff: f64,
}

impl FrameDiff {
    /// Whether the two runs agree on this frame within `tolerance`,
    /// relative to the frame's scale (absolute below a scale of 1).
    pub fn agrees(&self, tolerance: f64) -> bool {
        self.len_a == self.len_b
            && self.max_abs <= tolerance * self.scale.max(1.0)
            && self.x_diff <= tolerance
    }
}

/// Compares the frames of two workspaces: `frames`, or every frame either wrote.
pub fn compare(a: &Workspace, b: &Workspace, frames: Option<&[i64]>) -> Vec<FrameDiff> {
    let numbers: Vec<usize> = match frames {
        Some(list) => list
            .iter()
            .filter(|&&n| n >= 1)
            .map(|&n| n as usize)
            .collect(),
        None => {
            let mut all: Vec<usize> = a.written_frames().chain(b.written_frames()).collect();
            all.sort_unstable();
            all.dedup();
            all
        }
    };
    numbers
        .into_iter()
        .map(|n| {
            let fa = a.frame(n).map(|f| f.values.as_slice());
            let fb = b.frame(n).map(|f| f.values.as_slice());
            let x_diff = match (a.frame(n), b.frame(n)) {
                (Some(x), Some(y)) => {
                    let last = x.values.len().min(y.values.len()).max(1);
                    let span = (x.x_axis.x(last) - x.x_axis.x(1)).abs().max(1e-300);
                    [1, last]
                        .iter()
                        .map(|&p| (x.x_axis.x(p) - y.x_axis.x(p)).abs() / span)
                        .fold(0.0, f64::max)
                }
                _ => 0.0,
            };
            let mut d = FrameDiff {
                frame: n,
                len_a: fa.map(<[f64]>::len),
                len_b: fb.map(<[f64]>::len),
                max_abs: 0.0,
                point: 0,
                a: 0.0,
                b: 0.0,
                scale: 0.0,
                x_diff,
            };
            if let (Some(fa), Some(fb)) = (fa, fb) {
                for (i, (&x, &y)) in fa.iter().zip(fb).enumerate() {
                    d.scale = d.scale.max(x.abs());
                    let diff = (x - y).abs();
                    if diff > d.max_abs || d.point == 0 {
                        d.max_abs = diff;
                        d.point = i + 1;
                        d.a = x;
                        d.b = y;
                    }
                }
            }
            d
        })
        .collect()
}

/// The report `magic compare` prints: one row a frame, departures marked.
pub fn report(label_a: &str, label_b: &str, diffs: &[FrameDiff], tolerance: f64) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(out, "A: {label_a}\nB: {label_b}");
    let _ = writeln!(
        out,
        "{:>5}  {:>7}  {:>7}  {:>11}  {:>6}  {:>14}  {:>14}  verdict",
        "frame", "pts A", "pts B", "max |A-B|", "point", "A there", "B there"
    );
    let show = |n: Option<usize>| n.map_or("-".to_string(), |n| n.to_string());
    let mut departures = 0;
    for d in diffs {
        let verdict = match (d.len_a, d.len_b) {
            (None, None) => "in neither".to_string(),
            (Some(_), None) => "only in A".to_string(),
            (None, Some(_)) => "only in B".to_string(),
            (Some(x), Some(y)) if x != y => "lengths differ".to_string(),
            _ if d.agrees(tolerance) => "same".to_string(),
            _ if d.max_abs <= tolerance * d.scale.max(1.0) => {
                format!("x axis departs ({:.3e} of its span)", d.x_diff)
            }
            _ => format!(
                "DEPARTS ({:.3e} of the frame's scale)",
                d.max_abs / d.scale.max(1e-300)
            ),
        };
        if verdict != "same" {
            departures += 1;
        }
        let both = d.len_a.is_some() && d.len_b.is_some() && d.point > 0;
        let num = |x: f64| {
            if both {
                format!("{x:.8e}")
            } else {
                "-".to_string()
            }
        };
        let _ = writeln!(
            out,
            "{:>5}  {:>7}  {:>7}  {:>11}  {:>6}  {:>14}  {:>14}  {verdict}",
            d.frame,
            show(d.len_a),
            show(d.len_b),
            if both {
                format!("{:.3e}", d.max_abs)
            } else {
                "-".into()
            },
            if both {
                d.point.to_string()
            } else {
                "-".into()
            },
            num(d.a),
            num(d.b),
        );
    }
    let _ = writeln!(
        out,
        "{departures} of {} frames depart (tolerance {tolerance:e} relative, absolute below 1)",
        diffs.len()
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ws(frames: &[(i64, &[f64])]) -> Workspace {
        let mut w = Workspace::new();
        for (n, v) in frames {
            w.set_frame("test", *n, v.to_vec()).unwrap();
        }
        w
    }

    #[test]
    fn the_largest_difference_and_its_point_are_found() {
        let a = ws(&[(1, &[1.0, 2.0, 3.0]), (2, &[5.0]), (3, &[1.0, 1.0])]);
        let b = ws(&[(1, &[1.0, 2.5, 2.9]), (3, &[1.0]), (4, &[0.0])]);
        let d = compare(&a, &b, None);
        assert_eq!(d.iter().map(|d| d.frame).collect::<Vec<_>>(), [1, 2, 3, 4]);
        assert_eq!(
            (d[0].max_abs, d[0].point, d[0].a, d[0].b),
            (0.5, 2, 2.0, 2.5)
        );
        assert_eq!(d[0].scale, 3.0);
        assert!(!d[0].agrees(1e-9));
        assert_eq!((d[1].len_a, d[1].len_b), (Some(1), None));
        assert!(!d[2].agrees(1.0), "lengths differ");
        let text = report("a", "b", &d, 1e-9);
        assert!(
            text.contains("only in A") && text.contains("only in B"),
            "{text}"
        );
        assert!(text.contains("4 of 4 frames depart"), "{text}");
        let same = compare(&a, &a, Some(&[1, 3]));
        assert!(same.iter().all(|d| d.agrees(0.0)));
        // The same values on another x labelling depart on the x axis.
        let mut c = ws(&[(1, &[1.0, 2.0, 3.0])]);
        c.point(1, 3).unwrap();
        c.setto(0.0, 1.0).unwrap();
        let d = compare(&a, &c, Some(&[1]));
        assert_eq!(d[0].max_abs, 0.0);
        // x(3) is 3 unlabelled, 1 after setto 0 1: off by the whole span of 2... relative 1.
        assert!((d[0].x_diff - 1.0).abs() < 1e-12, "{}", d[0].x_diff);
        assert!(report("a", "c", &d, 1e-9).contains("x axis departs (1.000e0 of its span)"));
    }
}
