//! Clipping to the plotted rectangle in plot space. plotters would otherwise
//! squash out-of-range points onto the frame, drawing false flat lines along
//! it (a spectrum's deep leakage floor under a fixed log range, Fig. 20).

/// The visible rectangle, in plot space (log10 for log axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x_lo: f64,
    pub x_hi: f64,
    pub y_lo: f64,
    pub y_hi: f64,
}

impl Rect {
    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x_lo && x <= self.x_hi && y >= self.y_lo && y <= self.y_hi
    }
}

/// Series longer than this are thinned before drawing (a figure is at most a
/// few thousand pixels wide; plotters takes about 0.1 ms a point).
pub(crate) const THIN_ABOVE: usize = 8192;

/// Columns per plot width the thinning keeps: two per pixel of the widest
/// figure, so the drawn envelope is unchanged to the pixel.
const THIN_COLUMNS: f64 = 8192.0;

/// Thins a long series for drawing: consecutive points that fall in one
/// narrow x column (1/8192 of the visible width) are replaced by the first,
/// the lowest, the highest and the last of them, in their order. A line
/// through the kept points covers the same pixels as one through all of
/// them, and a series of any length costs at most a few thousand points.
pub(crate) fn thin(points: Vec<(f64, f64)>, rect: Rect) -> Vec<(f64, f64)> {
    if points.len() <= THIN_ABOVE || rect.x_hi <= rect.x_lo {
        return points;
    }
    let column = |x: f64| ((x - rect.x_lo) / (rect.x_hi - rect.x_lo) * THIN_COLUMNS).floor() as i64;
    let mut kept = Vec::with_capacity(4 * THIN_COLUMNS as usize + 8);
    let mut start = 0;
    while start < points.len() {
        let c = column(points[start].0);
        let mut end = start + 1;
        while end < points.len() && column(points[end].0) == c {
            end += 1;
        }
        let run = &points[start..end];
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in run.iter().enumerate() {
            if p.1 < run[lo].1 {
                lo = i;
            }
            if p.1 > run[hi].1 {
                hi = i;
            }
        }
        let mut picks = [0, lo.min(hi), lo.max(hi), run.len() - 1];
        picks.sort_unstable();
        let mut last = usize::MAX;
        for i in picks {
            if i != last {
                kept.push(run[i]);
                last = i;
            }
        }
        start = end;
    }
    kept
}

/// Splits a polyline into the pieces inside `rect`, cutting segments at its edges.
pub(crate) fn clip_polyline(points: &[(f64, f64)], rect: Rect) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    if points.len() == 1 && rect.contains(points[0]) {
        return vec![points.to_vec()];
    }
    for pair in points.windows(2) {
        match clip_segment(pair[0], pair[1], rect) {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if current.len() > 1 {
                    pieces.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// Liang-Barsky: the part of segment p0-p1 inside `rect`, if any.
fn clip_segment(p0: (f64, f64), p1: (f64, f64), rect: Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, p0.0 - rect.x_lo),
        (dx, rect.x_hi - p0.0),
        (-dy, p0.1 - rect.y_lo),
        (dy, rect.y_hi - p0.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p0
        } else if t == 1.0 {
            p1
        } else {
            (p0.0 + t * dx, p0.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_every_extreme_and_the_ends() {
        let rect = Rect {
            x_lo: 0.0,
            x_hi: 1.0,
            y_lo: -2.0,
            y_hi: 2.0,
        };
        let n = 1_000_000;
        let points: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let x = i as f64 / (n - 1) as f64;
                (
                    x,
                    (2.0 * std::f64::consts::PI * 50.0 * x).sin()
                        + if i == 123_457 { 1.5 } else { 0.0 },
                )
            })
            .collect();
        let kept = thin(points.clone(), rect);
        assert!(kept.len() <= 4 * 8192 + 8, "{}", kept.len());
        assert_eq!(kept.first(), points.first());
        assert_eq!(kept.last(), points.last());
        // The spike survives, and so do the sine's extremes.
        assert!(kept.contains(&points[123_457]));
        let max = kept.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert_eq!(max, points.iter().map(|p| p.1).fold(f64::MIN, f64::max));
        // Short series are untouched.
        assert_eq!(thin(points[..100].to_vec(), rect), points[..100].to_vec());
    }

    const UNIT: Rect = Rect {
        x_lo: 0.0,
        x_hi: 10.0,
        y_lo: 0.0,
        y_hi: 1.0,
    };

    #[test]
    fn inside_polyline_is_kept_whole() {
        let line = vec![(0.0, 0.5), (5.0, 0.6), (10.0, 0.5)];
        assert_eq!(clip_polyline(&line, UNIT), vec![line]);
    }

    #[test]
    fn excursion_below_splits_the_line_at_the_edge() {
        let line = vec![(0.0, 0.5), (2.0, -1.5), (4.0, 0.5)];
        let pieces = clip_polyline(&line, UNIT);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.5), (0.5, 0.0)]);
        assert_eq!(pieces[1], vec![(3.5, 0.0), (4.0, 0.5)]);
    }

    #[test]
    fn fully_outside_gives_nothing() {
        assert!(clip_polyline(&[(0.0, 2.0), (5.0, 3.0)], UNIT).is_empty());
        assert!(clip_polyline(&[(20.0, 0.5)], UNIT).is_empty());
    }
}
