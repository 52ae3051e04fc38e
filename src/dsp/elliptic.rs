//! The elliptic functions of the elliptic design, as SciPy computes them:
//! Cephes' `ellipj` (the descending Landen / AGM scale, as
//! `scipy.special.ellipj`), K by the AGM, the inverse `sn` by Landen's
//! transformation as SciPy's `_arc_jac_sn`, the modulus from the degree
//! equation by nomes; and the analog elliptic prototype `ellipap` on them.

use super::zpk::{c, design_err, ndiv, pow10m1, prod, Zpk, C64};
use super::DspError;
use std::f64::consts::PI;

/// The arithmetic-geometric mean of `a` and `b`.
fn agm(mut a: f64, mut b: f64) -> f64 {
    for _ in 0..64 {
        if (a - b).abs() <= 1e-16 * a.abs() {
            break;
        }
        let an = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = an;
    }
    0.5 * (a + b)
}

/// The complete elliptic integral K(m) (parameter m = k²), by the AGM.
pub fn ellipk(m: f64) -> f64 {
    PI / (2.0 * agm(1.0, (1.0 - m).sqrt()))
}

/// K(1 − p), accurate for small p (as `scipy.special.ellipkm1`).
pub fn ellipkm1(p: f64) -> f64 {
    PI / (2.0 * agm(1.0, p.sqrt()))
}

/// Jacobi's elliptic functions (sn, cn, dn, ph) of `u` at parameter `m`,
/// as Cephes' `ellpj` (`scipy.special.ellipj`).
pub fn ellipj(u: f64, m: f64) -> (f64, f64, f64, f64) {
    const MACHEP: f64 = 1.110_223_024_625_156_5e-16;
    if m < 1e-9 {
        let t = u.sin();
        let b = u.cos();
        let ai = 0.25 * m * (u - t * b);
        return (t - ai * b, b + ai * t, 1.0 - 0.5 * m * t * t, u - ai);
    }
    if m >= 0.999_999_999_9 {
        let mut ai = 0.25 * (1.0 - m);
        let b = u.cosh();
        let t = u.tanh();
        let phi = 1.0 / b;
        let twon = b * u.sinh();
        let sn = t + ai * (twon - u) / (b * b);
        let ph = 2.0 * u.exp().atan() - PI / 2.0 + ai * (twon - u) / b;
        ai *= t * phi;
        let cn = phi - ai * (twon - u);
        let dn = phi + ai * (twon + u);
        return (sn, cn, dn, ph);
    }
    let mut a = [0.0f64; 9];
    let mut c = [0.0f64; 9];
    a[0] = 1.0;
    let mut b = (1.0 - m).sqrt();
    c[0] = m.sqrt();
    let mut twon = 1.0;
    let mut i = 0;
    while (c[i] / a[i]).abs() > MACHEP {
        if i > 7 {
            break;
        }
        let ai = a[i];
        i += 1;
        c[i] = (ai - b) / 2.0;
        let t = (ai * b).sqrt();
        a[i] = (ai + b) / 2.0;
        b = t;
        twon *= 2.0;
    }
    let mut phi = twon * a[i] * u;
    let mut last;
    loop {
        let t = c[i] * phi.sin() / a[i];
        last = phi;
        phi = (t.asin() + phi) / 2.0;
        i -= 1;
        if i == 0 {
            break;
        }
    }
    let t = phi.cos();
    (phi.sin(), t, t / (phi - last).cos(), phi)
}

/// The modulus (parameter) of the degree equation, as SciPy's `_ellipdeg`.
fn ellipdeg(n: usize, m1: f64) -> f64 {
    let k1 = ellipk(m1);
    let k1p = ellipkm1(m1);
    let q1 = (-PI * k1p / k1).exp();
    let q = q1.powf(1.0 / n as f64);
    let num: f64 = (0..=7).map(|m: i32| q.powi(m * (m + 1))).sum();
    let den = 1.0 + 2.0 * (1..=8).map(|m: i32| q.powi(m * m)).sum::<f64>();
    16.0 * q * (num / den).powi(4)
}

/// The inverse of Jacobi's sn for complex `w`, by Landen's transformation
/// (SciPy's `_arc_jac_sn`).
fn arc_jac_sn(w: C64, m: f64) -> Result<C64, DspError> {
    let complement = |kx: C64| ((1.0 - kx) * (1.0 + kx)).sqrt();
    let k = m.sqrt();
    if k > 1.0 {
        return Err(design_err("the elliptic modulus exceeds 1"));
    }
    if k == 1.0 {
        return Ok(w.atanh());
    }
    let mut ks = vec![k];
    while *ks.last().expect("not empty") != 0.0 {
        let kk = *ks.last().expect("not empty");
        let kp = ((1.0 - kk) * (1.0 + kk)).sqrt();
        ks.push((1.0 - kp) / (1.0 + kp));
        if ks.len() > 11 {
            return Err(design_err("the Landen transformation does not converge"));
        }
    }
    let big_k = ks[1..].iter().map(|v| 1.0 + v).product::<f64>() * PI / 2.0;
    let mut wn = w;
    for pair in ks.windows(2) {
        let (kn, knext) = (pair[0], pair[1]);
        wn = 2.0 * wn / ((1.0 + knext) * (1.0 + complement(kn * wn)));
    }
    let u = 2.0 / PI * wn.asin();
    Ok(big_k * u)
}

/// The real inverse of Jacobi's sc (SciPy's `_arc_jac_sc1`).
fn arc_jac_sc1(w: f64, m: f64) -> Result<f64, DspError> {
    let z = arc_jac_sn(C64::new(0.0, w), m)?;
    if z.re.abs() > 1e-14 {
        return Err(design_err(
            "the elliptic design's inverse sc is not real: rp and rs are out of reach",
        ));
    }
    Ok(z.im)
}

/// The analog elliptic prototype, as `ellipap(N, rp, rs)`.
pub fn ellipap(n: usize, rp: f64, rs: f64) -> Result<Zpk, DspError> {
    const EPSILON: f64 = 2e-16;
    if n == 0 {
        return Ok(Zpk {
            z: vec![],
            p: vec![],
            k: 10f64.powf(-rp / 20.0),
        });
    }
    if n == 1 {
        let p = -(1.0 / pow10m1(0.1 * rp)).sqrt();
        return Ok(Zpk {
            z: vec![],
            p: vec![C64::new(p, 0.0)],
            k: -p,
        });
    }
    let eps_sq = pow10m1(0.1 * rp);
    let eps = eps_sq.sqrt();
    let ck1_sq = eps_sq / pow10m1(0.1 * rs);
    if ck1_sq == 0.0 || !ck1_sq.is_finite() {
        return Err(design_err(
            "cannot design an elliptic filter with the given rp and rs",
        ));
    }
    let val0 = ellipk(ck1_sq);
    let m = ellipdeg(n, ck1_sq);
    let capk = ellipk(m);
    let js: Vec<f64> = ((1 - n % 2)..n).step_by(2).map(|j| j as f64).collect();
    let scd: Vec<(f64, f64, f64)> = js
        .iter()
        .map(|&j| {
            let (s, c, d, _) = ellipj(j * capk / n as f64, m);
            (s, c, d)
        })
        .collect();
    let mut z: Vec<C64> = scd
        .iter()
        .filter(|(s, _, _)| s.abs() > EPSILON)
        .map(|(s, _, _)| C64::new(0.0, 1.0 / (m.sqrt() * s)))
        .collect();
    let conj: Vec<C64> = z.iter().map(|v| v.conj()).collect();
    z.extend(conj);
    let r = arc_jac_sc1(1.0 / eps, ck1_sq)?;
    let v0 = capk * r / (n as f64 * val0);
    let (sv, cv, dv, _) = ellipj(v0, 1.0 - m);
    let mut p: Vec<C64> = scd
        .iter()
        .map(|&(s, cc, d)| {
            ndiv(
                -C64::new(cc * d * sv * cv, s * dv),
                c(1.0 - (d * sv).powi(2)),
            )
        })
        .collect();
    if n % 2 == 1 {
        let norm = p.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        let newp: Vec<C64> = p
            .iter()
            .filter(|v| v.im.abs() > EPSILON * norm)
            .map(|v| v.conj())
            .collect();
        p.extend(newp);
    } else {
        let c: Vec<C64> = p.iter().map(|v| v.conj()).collect();
        p.extend(c);
    }
    let np: Vec<C64> = p.iter().map(|v| -v).collect();
    let nz: Vec<C64> = z.iter().map(|v| -v).collect();
    let mut k = ndiv(prod(&np), prod(&nz)).re;
    if n.is_multiple_of(2) {
        k /= (1.0 + eps_sq).sqrt();
    }
    Ok(Zpk { z, p, k })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_functions_meet_their_identities() {
        for &m in &[0.0, 1e-12, 0.1, 0.5, 0.9, 0.999] {
            for &u in &[0.0, 0.3, 1.0, 2.5] {
                let (sn, cn, dn, _) = ellipj(u, m);
                assert!((sn * sn + cn * cn - 1.0).abs() < 1e-14, "{u} {m}");
                assert!((dn * dn + m * sn * sn - 1.0).abs() < 1e-14, "{u} {m}");
            }
        }
        // sn(K) = 1; K(0) = π/2.
        let m = 0.7;
        assert!((ellipj(ellipk(m), m).0 - 1.0).abs() < 1e-14);
        assert!((ellipk(0.0) - PI / 2.0).abs() < 1e-15);
        // K(1 − p) ~ ln(4/√p) as p → 0.
        let p = 1e-20;
        assert!((ellipkm1(p) - (4.0 / p.sqrt()).ln()).abs() < 1e-12);
    }
}
