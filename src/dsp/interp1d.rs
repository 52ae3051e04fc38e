//! Interpolation through knots, even or irregular, with the peers' kinds
//! and end rules: `scipy.interpolate.interp1d` (linear, nearest, previous,
//! next, quadratic), `CubicSpline` (bc_type not-a-knot, natural, clamped,
//! periodic) and `numpy.interp`'s left/right fill values.
//!
//! A point outside the knots takes `left`/`right` when given (numpy.interp,
//! exact comparisons); else, with `extrapolate`, the end piece continued
//! (interp1d's fill_value="extrapolate", CubicSpline's extrapolate=True;
//! periodic splines wrap by the period, and "previous"/"next" take the end
//! value where they have one); else it is an error naming the point.

use super::DspError;
use crate::budget::{Budget, Meter};

/// CubicSpline's `bc_type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bc {
    NotAKnot,
    /// Second derivative 0 at both ends.
    Natural,
    /// First derivative 0 at both ends.
    Clamped,
    /// Value, first and second derivative the same at both ends; the first
    /// and last values must be equal.
    Periodic,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Linear,
    Nearest,
    Previous,
    Next,
    Quadratic,
    Cubic(Bc),
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Linear => "linear",
            Kind::Nearest => "nearest",
            Kind::Previous => "previous",
            Kind::Next => "next",
            Kind::Quadratic => "quadratic",
            Kind::Cubic(_) => "cubic",
        }
    }
}

/// What a point outside the knots gets.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outside {
    pub left: Option<f64>,
    pub right: Option<f64>,
    pub extrapolate: bool,
}

/// The knots' interval of each point: `xs[i] ≤ x < xs[i+1]`, `i` clamped
/// to `0 ..= n − 2`. Even knots are found by division, others by bisection
/// after a look at the previous point's interval (targets in order cost
/// O(1) each, as numpy.interp's).
struct Locator<'a> {
    xs: &'a [f64],
    uniform: Option<(f64, f64)>,
    last: usize,
}

impl Locator<'_> {
    fn find(&mut self, x: f64) -> usize {
        let xs = self.xs;
        let n = xs.len();
        let top = n - 2;
        let fits = |i: usize| (i == 0 || xs[i] <= x) && (i == top || x < xs[i + 1]);
        let mut i = match self.uniform {
            Some((x0, dx)) => ((x - x0) / dx).floor().clamp(0.0, top as f64) as usize,
            None => self.last,
        };
        if !fits(i) {
            if i < top && fits(i + 1) {
                i += 1;
            } else if i > 0 && fits(i - 1) {
                i -= 1;
            } else {
                i = xs.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
            }
        }
        self.last = i;
        i
    }
}

/// A dense solve with partial pivoting, for the tiny special systems.
fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .expect("rows");
        a.swap(col, p);
        b.swap(col, p);
        for r in col + 1..n {
            let f = a[r][col] / a[col][col];
            let pivot = a[col].clone();
            for (x, p) in a[r].iter_mut().zip(&pivot).skip(col) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// Thomas's algorithm: `a` below the diagonal (a[0] unused), `b` on it,
/// `c` above (c[last] unused).
fn thomas(
    a: &[f64],
    b: &[f64],
    c: &[f64],
    r: &[f64],
    meter: &mut Meter,
) -> Result<Vec<f64>, DspError> {
    let n = b.len();
    let mut cp = vec![0.0; n];
    let mut x = vec![0.0; n];
    cp[0] = c[0] / b[0];
    x[0] = r[0] / b[0];
    for i in 1..n {
        meter.tick(8)?;
        let den = b[i] - a[i] * cp[i - 1];
        cp[i] = if i + 1 < n { c[i] / den } else { 0.0 };
        x[i] = (r[i] - a[i] * x[i - 1]) / den;
    }
    for i in (0..n - 1).rev() {
        x[i] -= cp[i] * x[i + 1];
    }
    Ok(x)
}

/// The spline's slopes at the knots, as SciPy's CubicSpline solves them.
fn cubic_slopes(xs: &[f64], ys: &[f64], bc: Bc, meter: &mut Meter) -> Result<Vec<f64>, DspError> {
    let n = xs.len();
    let dx: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (ys[i + 1] - ys[i]) / dx[i]).collect();
    if n == 2 {
        return Ok(match bc {
            Bc::NotAKnot | Bc::Periodic => vec![slope[0]; 2],
            // 2 s0 + s1 = 3 δ and s0 + 2 s1 = 3 δ: both δ; clamped: 0.
            Bc::Natural => vec![slope[0]; 2],
            Bc::Clamped => vec![0.0; 2],
        });
    }
    if n == 3 && bc == Bc::NotAKnot {
        // SciPy: the parabola through the three points.
        let a = vec![
            vec![1.0, 1.0, 0.0],
            vec![dx[1], 2.0 * (dx[0] + dx[1]), dx[0]],
            vec![0.0, 1.0, 1.0],
        ];
        let b = vec![
            2.0 * slope[0],
            3.0 * (dx[0] * slope[1] + dx[1] * slope[0]),
            2.0 * slope[1],
        ];
        return Ok(dense_solve(a, b));
    }
    if bc == Bc::Periodic {
        let m = n - 1;
        let prev = |i: usize| (i + m - 1) % m;
        let row = |i: usize| {
            let (hp, h) = (dx[prev(i)], dx[i]);
            (
                h,
                2.0 * (hp + h),
                hp,
                3.0 * (h * slope[prev(i)] + hp * slope[i]),
            )
        };
        let mut s = if m == 2 {
            // s_{i−1} and s_{i+1} are the same unknown.
            let (a0, b0, c0, r0) = row(0);
            let (a1, b1, c1, r1) = row(1);
            dense_solve(vec![vec![b0, a0 + c0], vec![a1 + c1, b1]], vec![r0, r1])
        } else {
            // Cyclic tridiagonal by Sherman–Morrison.
            let mut a = vec![0.0; m];
            let mut b = vec![0.0; m];
            let mut c = vec![0.0; m];
            let mut r = vec![0.0; m];
            for i in 0..m {
                (a[i], b[i], c[i], r[i]) = row(i);
            }
            let alpha = c[m - 1];
            let beta = a[0];
            let gamma = -b[0];
            let mut bb = b.clone();
            bb[0] -= gamma;
            bb[m - 1] -= alpha * beta / gamma;
            let x = thomas(&a, &bb, &c, &r, meter)?;
            let mut u = vec![0.0; m];
            u[0] = gamma;
            u[m - 1] = alpha;
            let z = thomas(&a, &bb, &c, &u, meter)?;
            let fact = (x[0] + beta * x[m - 1] / gamma) / (1.0 + z[0] + beta * z[m - 1] / gamma);
            x.iter().zip(&z).map(|(xi, zi)| xi - fact * zi).collect()
        };
        s.push(s[0]);
        return Ok(s);
    }
    let mut a = vec![0.0; n];
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut r = vec![0.0; n];
    for i in 1..n - 1 {
        a[i] = dx[i];
        b[i] = 2.0 * (dx[i - 1] + dx[i]);
        c[i] = dx[i - 1];
        r[i] = 3.0 * (dx[i] * slope[i - 1] + dx[i - 1] * slope[i]);
    }
    match bc {
        Bc::NotAKnot => {
            let d = xs[2] - xs[0];
            b[0] = dx[1];
            c[0] = d;
            r[0] = ((dx[0] + 2.0 * d) * dx[1] * slope[0] + dx[0] * dx[0] * slope[1]) / d;
            let d = xs[n - 1] - xs[n - 3];
            b[n - 1] = dx[n - 3];
            a[n - 1] = d;
            r[n - 1] = (dx[n - 2] * dx[n - 2] * slope[n - 3]
                + (2.0 * d + dx[n - 2]) * dx[n - 3] * slope[n - 2])
                / d;
        }
        Bc::Clamped => {
            b[0] = 1.0;
            b[n - 1] = 1.0;
        }
        Bc::Natural => {
            b[0] = 2.0 * dx[0];
            c[0] = dx[0];
            r[0] = 3.0 * (ys[1] - ys[0]);
            b[n - 1] = 2.0 * dx[n - 2];
            a[n - 1] = dx[n - 2];
            r[n - 1] = 3.0 * (ys[n - 1] - ys[n - 2]);
        }
        Bc::Periodic => unreachable!("handled above"),
    }
    thomas(&a, &b, &c, &r, meter)
}

/// The quadratic interpolating B-spline of interp1d(kind="quadratic")
/// (make_interp_spline k=2): knots at the ends (triple) and at the
/// midpoints of the inner intervals; returns knots and coefficients.
fn quadratic_spline(
    xs: &[f64],
    ys: &[f64],
    meter: &mut Meter,
) -> Result<(Vec<f64>, Vec<f64>), DspError> {
    let n = xs.len();
    let mut t = vec![xs[0]; 3];
    t.extend((1..n - 2).map(|i| 0.5 * (xs[i] + xs[i + 1])));
    t.extend([xs[n - 1]; 3]);
    // Collocation: row j has B_{l−2..=l}(x_j), l the knot interval of x_j;
    // columns stay within j − 2 ..= j + 2. Banded elimination without
    // pivoting (a B-spline collocation matrix is totally positive).
    const W: usize = 5;
    let mut band = vec![[0.0f64; W]; n]; // band[j][k] is column j + k − 2
    let mut l = 2;
    for (j, row) in band.iter_mut().enumerate() {
        meter.tick(16)?;
        l = interval_near(&t, 2, n, xs[j], l);
        let basis = basis_funs::<3>(&t, l, xs[j]);
        for (r, v) in basis.iter().enumerate() {
            let col = l - 2 + r;
            let k = (col + 2) as i64 - j as i64;
            if !(0..W as i64).contains(&k) {
                return Err(DspError::Argument(
                    "the quadratic spline's system is not banded: knots too uneven".into(),
                ));
            }
            row[k as usize] = *v;
        }
    }
    let mut rhs = ys.to_vec();
    for j in 0..n {
        meter.tick(8)?;
        let p = band[j][2];
        if p == 0.0 {
            return Err(DspError::Argument(
                "the quadratic spline's system is singular".into(),
            ));
        }
        for r in j + 1..(j + 3).min(n) {
            let kr = j + 2 - r; // column j in row r
            let f = band[r][kr] / p;
            if f == 0.0 {
                continue;
            }
            for k in 2..W {
                let col = j + k - 2;
                if col + 2 < r || col + 2 - r >= W {
                    continue;
                }
                let v = band[j][k];
                band[r][col + 2 - r] -= f * v;
            }
            rhs[r] -= f * rhs[j];
        }
    }
    let mut c = vec![0.0; n];
    for j in (0..n).rev() {
        let mut s = rhs[j];
        for (k, v) in band[j].iter().enumerate().skip(3) {
            let col = j + k - 2;
            if col < n {
                s -= v * c[col];
            }
        }
        c[j] = s / band[j][2];
    }
    Ok((t, c))
}

/// The knot interval `l` (k ≤ l ≤ ncoef − 1) with t[l] ≤ x < t[l+1],
/// clamped at the ends (so that x past them continues the end piece).
fn interval(t: &[f64], k: usize, ncoef: usize, x: f64) -> usize {
    let l = t[k..=ncoef].partition_point(|&v| v <= x) + k;
    l.saturating_sub(1).clamp(k, ncoef - 1)
}

/// [`interval`], looking first at `hint` and the interval after it (points
/// in order cost O(1) each instead of a bisection of every knot).
fn interval_near(t: &[f64], k: usize, ncoef: usize, x: f64, hint: usize) -> usize {
    let fits = |l: usize| (l == k || t[l] <= x) && (l == ncoef - 1 || x < t[l + 1]);
    let h = hint.clamp(k, ncoef - 1);
    if fits(h) {
        h
    } else if h < ncoef - 1 && fits(h + 1) {
        h + 1
    } else {
        interval(t, k, ncoef, x)
    }
}

/// The K B-splines of degree K − 1 nonzero on interval l, at x (Cox–de
/// Boor; The NURBS Book A2.2), in arrays (no allocation per point).
fn basis_funs<const K: usize>(t: &[f64], l: usize, x: f64) -> [f64; K] {
    let mut n = [0.0; K];
    let mut left = [0.0; K];
    let mut right = [0.0; K];
    n[0] = 1.0;
    for j in 1..K {
        left[j] = x - t[l + 1 - j];
        right[j] = t[l + j] - x;
        let mut saved = 0.0;
        for r in 0..j {
            let temp = n[r] / (right[r + 1] + left[j - r]);
            n[r] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        n[j] = saved;
    }
    n
}

/// The values of the curve through (`xs`, `ys`) at the points `at`.
/// `uniform` is `Some((x0, dx))` when the knots are `x0 + i·dx`, which
/// finds intervals by division.
pub fn interp1d_within(
    xs: &[f64],
    ys: &[f64],
    at: &[f64],
    kind: Kind,
    outside: Outside,
    uniform: Option<(f64, f64)>,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let n = xs.len();
    let min = match kind {
        Kind::Quadratic => 3,
        _ => 2,
    };
    if n < min || ys.len() != n {
        return Err(DspError::Argument(format!(
            "{} interpolation needs at least {min} knots, each with a value; found {} x and {} \
             values",
            kind.name(),
            n,
            ys.len()
        )));
    }
    if let Some(i) =
        (1..n).find(|&i| xs[i].partial_cmp(&xs[i - 1]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(DspError::Argument(format!(
            "the knot x values must increase: point {} (x = {}) does not follow point {} (x = {})",
            i + 1,
            super::num(xs[i]),
            i,
            super::num(xs[i - 1])
        )));
    }
    if let Kind::Cubic(Bc::Periodic) = kind {
        if ys[0] != ys[n - 1] && (ys[0] - ys[n - 1]).abs() > 1e-15 * (1.0 + ys[0].abs()) {
            return Err(DspError::Argument(format!(
                "a periodic spline needs its first and last values equal, found {} and {}",
                super::num(ys[0]),
                super::num(ys[n - 1])
            )));
        }
    }
    // The spline's work arrays (about 10 per knot) and the result.
    budget.check_items::<f64>(
        "the interpolation",
        (at.len() as u64).saturating_add(match kind {
            Kind::Cubic(_) => 10 * n as u64,
            Kind::Quadratic => 10 * n as u64,
            _ => 0,
        }),
    )?;
    let mut meter = budget.meter();
    let slopes = match kind {
        Kind::Cubic(bc) => cubic_slopes(xs, ys, bc, &mut meter)?,
        _ => Vec::new(),
    };
    let quad = match kind {
        Kind::Quadratic => Some(quadratic_spline(xs, ys, &mut meter)?),
        _ => None,
    };
    let (first, last) = (xs[0], xs[n - 1]);
    let slack = 1e-9 * (last - first);
    let periodic = kind == Kind::Cubic(Bc::Periodic);
    let mut loc = Locator {
        xs,
        uniform,
        last: 0,
    };
    let mut out = Vec::with_capacity(at.len());
    let mut quad_hint = 2;
    for (k, &x0) in at.iter().enumerate() {
        meter.tick(8)?;
        let below = x0 < first;
        let above = x0 > last;
        if below {
            if let Some(v) = outside.left {
                out.push(v);
                continue;
            }
        }
        if above {
            if let Some(v) = outside.right {
                out.push(v);
                continue;
            }
        }
        let mut x = x0;
        if (below || above) && !outside.extrapolate {
            if x0 >= first - slack && x0 <= last + slack {
                x = x0.clamp(first, last);
            } else {
                return Err(DspError::Argument(format!(
                    "point {} (x = {}) lies outside the knots' x range {} … {} (give \
                     extrapolate: true, or left and right values)",
                    k + 1,
                    super::num(x0),
                    super::num(first),
                    super::num(last)
                )));
            }
        }
        if periodic && (x < first || x > last) {
            x = first + (x - first).rem_euclid(last - first);
        }
        let v = match kind {
            Kind::Previous if x < first => {
                return Err(DspError::Argument(format!(
                    "point {} (x = {}) lies before the first knot, where \"previous\" has no \
                     value: give left",
                    k + 1,
                    super::num(x0)
                )))
            }
            Kind::Next if x > last => {
                return Err(DspError::Argument(format!(
                    "point {} (x = {}) lies past the last knot, where \"next\" has no value: \
                     give right",
                    k + 1,
                    super::num(x0)
                )))
            }
            Kind::Previous => {
                if x >= last {
                    ys[n - 1]
                } else {
                    ys[loc.find(x)]
                }
            }
            Kind::Next => {
                if x <= first {
                    ys[0]
                } else {
                    let i = loc.find(x);
                    if x == xs[i] {
                        ys[i]
                    } else {
                        ys[i + 1]
                    }
                }
            }
            Kind::Nearest => {
                // interp1d rounds half-way points down.
                let i = loc.find(x);
                if x <= 0.5 * (xs[i] + xs[i + 1]) {
                    ys[i]
                } else {
                    ys[i + 1]
                }
            }
            Kind::Linear => {
                let i = loc.find(x);
                let t = (x - xs[i]) / (xs[i + 1] - xs[i]);
                ys[i] + t * (ys[i + 1] - ys[i])
            }
            Kind::Cubic(_) => {
                let i = loc.find(x);
                let h = xs[i + 1] - xs[i];
                let m = (ys[i + 1] - ys[i]) / h;
                let (s0, s1) = (slopes[i], slopes[i + 1]);
                let c3 = (s0 + s1 - 2.0 * m) / (h * h);
                let c2 = (3.0 * m - 2.0 * s0 - s1) / h;
                let d = x - xs[i];
                ((c3 * d + c2) * d + s0) * d + ys[i]
            }
            Kind::Quadratic => {
                let (t, c) = quad.as_ref().expect("made above");
                let l = interval_near(t, 2, n, x, quad_hint);
                quad_hint = l;
                let b = basis_funs::<3>(t, l, x);
                (0..3).map(|r| c[l - 2 + r] * b[r]).sum()
            }
        };
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_on_small_knots() {
        let u = Budget::unlimited();
        let xs = [0.0, 1.0, 3.0, 4.0, 7.0];
        let ys = [1.0, 2.0, 0.0, 5.0, 4.0];
        let at = [0.5, 1.0, 2.0, 3.5];
        let o = Outside::default();
        let get = |k| interp1d_within(&xs, &ys, &at, k, o, None, &u).unwrap();
        assert_eq!(get(Kind::Previous), vec![1.0, 2.0, 2.0, 0.0]);
        assert_eq!(get(Kind::Next), vec![2.0, 2.0, 0.0, 5.0]);
        assert_eq!(get(Kind::Nearest), vec![1.0, 2.0, 2.0, 0.0]);
        // Every spline passes through its knots, and reproduces a parabola
        // (quadratic) and a cubic (not-a-knot).
        let q: Vec<f64> = xs.iter().map(|x| 2.0 * x * x - x + 1.0).collect();
        let v = interp1d_within(&xs, &q, &[2.5, 5.0, 6.9], Kind::Quadratic, o, None, &u).unwrap();
        for (x, v) in [2.5, 5.0, 6.9].iter().zip(v) {
            assert!((v - (2.0 * x * x - x + 1.0)).abs() < 1e-10, "{x}: {v}");
        }
        let c: Vec<f64> = xs.iter().map(|x| x * x * x - 2.0 * x).collect();
        let v =
            interp1d_within(&xs, &c, &[2.5, 5.0], Kind::Cubic(Bc::NotAKnot), o, None, &u).unwrap();
        for (x, v) in [2.5, 5.0].iter().zip(v) {
            assert!((v - (x * x * x - 2.0 * x)).abs() < 1e-10, "{x}: {v}");
        }
        assert!(interp1d_within(&xs, &ys, &[8.0], Kind::Linear, o, None, &u).is_err());
        let e = Outside {
            extrapolate: true,
            ..o
        };
        let v = interp1d_within(&xs, &ys, &[8.0], Kind::Linear, e, None, &u).unwrap();
        assert!((v[0] - (4.0 - 1.0 / 3.0)).abs() < 1e-12);
    }
}
