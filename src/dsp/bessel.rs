//! The analog Bessel prototype of SciPy's `besselap(N, norm="phase")`:
//! the zeros of the ordinary Bessel polynomial y_N, from Campos' starting
//! points by Aberth–Ehrlich iteration and Newton's polishing, as SciPy's
//! `_bessel_zeros`. SciPy evaluates y_N through `kve`; here it is the
//! recurrence in double-double up to order 25, and above it the polynomial
//! evaluated exactly in integers (the zeros' cancellation outruns any
//! fixed precision as the order grows).

use super::zpk::{c, design_err, ndiv, Zpk, C64};
use super::DspError;
use num_bigint::BigInt;

/// The highest Bessel order: `iirfilter`'s own limit (SciPy's tests go to
/// 72).
pub const MAX_BESSEL_ORDER: usize = 100;

/// Up to this order the double-double recurrence keeps the zeros to
/// SciPy's within 1e-12 (ten of its 32 digits cancel at 25, twenty at 50);
/// above it the exact evaluation takes over.
const DD_MAX_ORDER: usize = 25;

/// A double-double number (hi + lo, |lo| ≤ ulp(hi)/2): the Bessel
/// polynomial's three-term recurrence cancels many digits near its zeros
/// (ten at order 25, twenty at 50), so it is run at about 32 digits.
#[derive(Clone, Copy)]
struct Dd(f64, f64);

impl Dd {
    fn from(v: f64) -> Dd {
        Dd(v, 0.0)
    }
    fn quick(s: f64, e: f64) -> Dd {
        let h = s + e;
        Dd(h, e - (h - s))
    }
    fn add(self, o: Dd) -> Dd {
        let s = self.0 + o.0;
        let bb = s - self.0;
        let err = (self.0 - (s - bb)) + (o.0 - bb);
        Dd::quick(s, err + self.1 + o.1)
    }
    fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p) + (self.0 * o.1 + self.1 * o.0);
        Dd::quick(p, e)
    }
}

/// A complex double-double.
#[derive(Clone, Copy)]
struct Cdd(Dd, Dd);

impl Cdd {
    fn from(v: C64) -> Cdd {
        Cdd(Dd::from(v.re), Dd::from(v.im))
    }
    fn add(self, o: Cdd) -> Cdd {
        Cdd(self.0.add(o.0), self.1.add(o.1))
    }
    fn mul(self, o: Cdd) -> Cdd {
        Cdd(
            self.0.mul(o.0).add(self.1.mul(o.1).neg()),
            self.0.mul(o.1).add(self.1.mul(o.0)),
        )
    }
    fn scale(self, c: f64) -> Cdd {
        Cdd(self.0.mul(Dd::from(c)), self.1.mul(Dd::from(c)))
    }
    fn get(self) -> C64 {
        C64::new(self.0 .0 + self.0 .1, self.1 .0 + self.1 .1)
    }
}

/// The ordinary Bessel polynomial y_n and its derivative at `x`, by the
/// three-term recurrence y_k = (2k − 1) x y_{k−1} + y_{k−2}, in
/// double-double.
fn bessel_poly(n: usize, x: C64) -> (C64, C64) {
    let one = Cdd::from(C64::new(1.0, 0.0));
    let (mut y0, mut d0) = (one, Cdd::from(C64::new(0.0, 0.0)));
    if n == 0 {
        return (y0.get(), d0.get());
    }
    let xd = Cdd::from(x);
    let (mut y1, mut d1) = (one.add(xd), one);
    for k in 2..=n {
        let c = (2 * k - 1) as f64;
        let y2 = xd.mul(y1).scale(c).add(y0);
        let d2 = y1.add(xd.mul(d1)).scale(c).add(d0);
        (y0, d0, y1, d1) = (y1, d1, y2, d2);
    }
    (y1.get(), d1.get())
}

/// y_n with its integer coefficients, evaluated exactly: at a point whose
/// parts are binary fractions (every f64 is one) the value is a Gaussian
/// integer over a power of two, so the Newton ratio y/y' is rounded once,
/// whatever the cancellation near a zero.
struct ExactPoly {
    /// c_k = (n + k)! / ((n − k)! k! 2^k), k = 0 … n.
    coeffs: Vec<BigInt>,
}

/// The bits kept below a point's larger part: finer parts are rounded to
/// this grid (a change far below the point's own rounding), which bounds
/// the integers' size.
const GRID_BITS: i64 = 110;

impl ExactPoly {
    fn new(n: usize) -> ExactPoly {
        let mut coeffs = vec![BigInt::from(1)];
        for k in 0..n {
            // c_{k+1} = c_k (n + k + 1)(n − k) / (2 (k + 1)), exactly.
            let next = &coeffs[k] * BigInt::from((n + k + 1) * (n - k)) / BigInt::from(2 * (k + 1));
            coeffs.push(next);
        }
        ExactPoly { coeffs }
    }

    /// v = m · 2^e with m an integer.
    fn split(v: f64) -> Option<(i64, i64)> {
        if v == 0.0 {
            return None;
        }
        let bits = v.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i64;
        let frac = (bits & ((1u64 << 52) - 1)) as i64;
        let (m, e) = if exp == 0 {
            (frac, -1074)
        } else {
            (frac | (1i64 << 52), exp - 1075)
        };
        Some((if v < 0.0 { -m } else { m }, e))
    }

    /// A big integer as f · 2^e with f an f64.
    fn to_f64(v: &BigInt) -> (f64, i64) {
        let bits = v.bits() as i64;
        if bits <= 62 {
            return (i64::try_from(v).unwrap_or(0) as f64, 0);
        }
        let shift = bits - 62;
        let top: BigInt = v >> (shift as usize);
        (i64::try_from(&top).unwrap_or(0) as f64, shift)
    }

    fn to_c64(re: &BigInt, im: &BigInt) -> (C64, i64) {
        let ((fr, er), (fi, ei)) = (Self::to_f64(re), Self::to_f64(im));
        let e = er.max(ei);
        let scale = |f: f64, ef: i64| f * 2f64.powi((ef - e).max(-1100) as i32);
        (C64::new(scale(fr, er), scale(fi, ei)), e)
    }

    /// y_n(x) / y_n'(x).
    fn newton_ratio(&self, x: C64) -> C64 {
        let parts = [Self::split(x.re), Self::split(x.im)];
        let top = parts
            .iter()
            .flatten()
            .map(|&(m, e)| e + 64 - m.unsigned_abs().leading_zeros() as i64)
            .max();
        let Some(top) = top else {
            // y_n(0) = 1, y_n'(0) = c_1.
            return C64::new(1.0, 0.0)
                / C64::new(self.coeffs.get(1).map_or(1.0, |c| Self::to_f64(c).0), 0.0);
        };
        let low = parts.iter().flatten().map(|&(_, e)| e).min().unwrap_or(top);
        let grid = low.max(top - GRID_BITS);
        let on_grid = |p: Option<(i64, i64)>| match p {
            None => BigInt::from(0),
            Some((m, e)) if e >= grid => BigInt::from(m) << ((e - grid) as usize),
            Some((m, e)) => BigInt::from(m) >> ((grid - e) as usize),
        };
        let (a, b) = (on_grid(parts[0]), on_grid(parts[1]));
        // x = (a + ib) 2^grid. With s = −grid the sums below are 2^{s(n−k)}
        // times the partial Horner values (P) and 2^{s(n−k−1)} times their
        // derivatives (D); s ≥ 0 unless the point is huge.
        let s = -grid;
        let n = self.coeffs.len() - 1;
        let zero = BigInt::from(0);
        let (mut pr, mut pi) = (self.coeffs[n].clone(), zero.clone());
        let (mut dr, mut di) = (zero.clone(), zero.clone());
        for k in (0..n).rev() {
            let ndr = &dr * &a - &di * &b + &pr;
            let ndi = &dr * &b + &di * &a + &pi;
            let shift = s * (n - k) as i64;
            let ck = if shift >= 0 {
                &self.coeffs[k] << (shift as usize)
            } else {
                &self.coeffs[k] >> ((-shift) as usize)
            };
            let npr = &pr * &a - &pi * &b + ck;
            let npi = &pr * &b + &pi * &a;
            (pr, pi, dr, di) = (npr, npi, ndr, ndi);
        }
        let (p, ep) = Self::to_c64(&pr, &pi);
        let (d, ed) = Self::to_c64(&dr, &di);
        (p / d) * 2f64.powi((ep - ed - s).clamp(-1100, 1100) as i32)
    }
}

/// y_n / y_n' at `x`, by the evaluation the order needs.
fn newton_ratio(n: usize, exact: Option<&ExactPoly>, x: C64) -> C64 {
    match exact {
        Some(e) => e.newton_ratio(x),
        None => {
            let (f, fp) = bessel_poly(n, x);
            f / fp
        }
    }
}

/// SciPy's `_campos_zeros`: starting points for the zeros of y_n.
fn campos_zeros(n: usize) -> Vec<C64> {
    if n == 1 {
        return vec![C64::new(-1.0, 0.0)];
    }
    let nf = n as f64;
    let poly = |c: &[f64], x: f64| c.iter().rev().fold(0.0, |acc, &v| acc * x + v);
    let s = poly(&[0.0, 0.0, 2.0, 0.0, -3.0, 1.0], nf);
    let b3 = poly(&[16.0, -8.0], nf) / s;
    let b2 = poly(&[-24.0, -12.0, 12.0], nf) / s;
    let b1 = poly(&[8.0, 24.0, -12.0, -2.0], nf) / s;
    let b0 = poly(&[0.0, -6.0, 0.0, 5.0, -1.0], nf) / s;
    let r = poly(&[0.0, 0.0, 2.0, 1.0], nf);
    let a1 = poly(&[-6.0, -6.0], nf) / r;
    let a2 = 6.0 / r;
    (1..=n)
        .map(|k| {
            let k = k as f64;
            C64::new(poly(&[0.0, a1, a2], k), poly(&[b0, b1, b2, b3], k))
        })
        .collect()
}

/// The zeros of the Bessel polynomial y_n, as SciPy's `_bessel_zeros`:
/// Campos' starting points, Aberth–Ehrlich iteration, Newton polishing,
/// conjugates averaged to be exactly symmetric.
fn bessel_zeros(n: usize) -> Result<Vec<C64>, DspError> {
    let mut x = campos_zeros(n);
    let exact = (n > DD_MAX_ORDER).then(|| ExactPoly::new(n));
    let mut converged = false;
    let mut last_worst = f64::INFINITY;
    for _ in 0..200 {
        let alpha: Vec<C64> = x
            .iter()
            .map(|&xi| -newton_ratio(n, exact.as_ref(), xi))
            .collect();
        let mut next = x.clone();
        for k in 0..n {
            let beta: C64 = (0..n)
                .filter(|&j| j != k)
                .map(|j| 1.0 / (x[k] - x[j]))
                .sum();
            next[k] = x[k] + alpha[k] / (1.0 + alpha[k] * beta);
        }
        x = next;
        if x.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            break;
        }
        // Converged once every correction is at the rounding floor of the
        // polynomial's evaluation (relative to the zero itself).
        let worst = alpha
            .iter()
            .zip(&x)
            .map(|(a, xi)| a.norm() / xi.norm())
            .fold(0.0, f64::max);
        if worst <= 1e-14 {
            converged = true;
            break;
        }
        last_worst = worst;
    }
    if !converged && last_worst <= 1e-9 {
        // Stalled just above the floor: Newton's polishing below finishes.
        converged = true;
    }
    if !converged {
        return Err(design_err(format!(
            "the Bessel polynomial's zeros of order {n} did not converge"
        )));
    }
    // Newton polishing (the root-finder's last correction, each alone).
    for xi in x.iter_mut() {
        for _ in 0..8 {
            let step = newton_ratio(n, exact.as_ref(), *xi);
            *xi -= step;
            if step.norm() <= 1e-15 * xi.norm() {
                break;
            }
        }
    }
    let sym: Vec<C64> = (0..n).map(|i| (x[i] + x[n - 1 - i].conj()) / 2.0).collect();
    let sum: C64 = sym.iter().sum();
    if (sum + 1.0).norm() > 1e-10 {
        return Err(design_err(format!(
            "the Bessel polynomial's zeros of order {n} are inaccurate"
        )));
    }
    Ok(sym)
}

/// The analog Bessel prototype normalised for phase (SciPy's
/// `besselap(N, norm="phase")`): the poles are the reciprocals of the zeros
/// of y_N, scaled by a_last^(−1/N) with a_last = (2N)! / (N! 2^N).
pub fn besselap(n: usize) -> Result<Zpk, DspError> {
    if n > MAX_BESSEL_ORDER {
        return Err(design_err(format!(
            "a Bessel design of order {n} is beyond this root-finder's accuracy: the order \
             must lie in 1..={MAX_BESSEL_ORDER}"
        )));
    }
    if n == 0 {
        return Ok(Zpk {
            z: vec![],
            p: vec![],
            k: 1.0,
        });
    }
    let zeros = bessel_zeros(n)?;
    let log10_a_last: f64 =
        ((n + 1)..=(2 * n)).map(|k| (k as f64).log10()).sum::<f64>() - n as f64 * 2f64.log10();
    let scale = 10f64.powf(-log10_a_last / n as f64);
    let p = zeros.iter().map(|&z| ndiv(c(1.0), z) * c(scale)).collect();
    Ok(Zpk {
        z: vec![],
        p,
        k: 1.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_prototype_has_unit_sum_of_zeros_and_butterworth_asymptote() {
        for n in 1..=MAX_BESSEL_ORDER {
            let z = bessel_zeros(n).unwrap();
            let s: C64 = z.iter().sum();
            assert!((s + 1.0).norm() < 1e-12, "{n}: {s}");
            // norm "phase": the product of the poles' magnitudes is 1, as a
            // Butterworth's, so the asymptotes agree.
            let p = besselap(n).unwrap().p;
            let m: f64 = p.iter().map(|v| v.norm().ln()).sum();
            assert!(m.abs() < 1e-10, "{n}: {m}");
        }
    }
}
