//! A digital filter's zeros and poles as SciPy writes it out: polynomials
//! (`zpk2tf`, `numpy.poly`) and second-order sections (`zpk2sos` with its
//! "nearest" pairing, step for step, so the sections come out in SciPy's
//! order).

use super::zpk::{design_err, Section, Zpk, C64};
use super::DspError;

/// The coefficients of the monic polynomial with the given roots (highest
/// power first), as `numpy.poly`, real part (the roots come in conjugates).
pub fn poly(roots: &[C64]) -> Vec<f64> {
    let mut a = vec![C64::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![C64::new(0.0, 0.0); a.len() + 1];
        for (i, v) in a.iter().enumerate() {
            next[i] += v;
            next[i + 1] += -r * v;
        }
        a = next;
    }
    a.into_iter().map(|c| c.re).collect()
}

/// Numerator and denominator, as `zpk2tf`.
pub fn zpk2tf(f: &Zpk) -> (Vec<f64>, Vec<f64>) {
    let b = poly(&f.z).into_iter().map(|v| v * f.k).collect();
    (b, poly(&f.p))
}

/// SciPy's `_cplxreal`: one of each conjugate pair (upper half plane,
/// averaged with its partner), sorted by real part then |imag|, and the
/// reals, sorted.
fn cplxreal(z: &[C64]) -> Result<(Vec<C64>, Vec<f64>), DspError> {
    let tol = 100.0 * f64::EPSILON;
    let mut z = z.to_vec();
    z.sort_by(|a, b| {
        a.re.total_cmp(&b.re)
            .then(a.im.abs().total_cmp(&b.im.abs()))
    });
    let is_real = |v: &C64| v.im.abs() <= tol * v.norm();
    let zr: Vec<f64> = z.iter().filter(|v| is_real(v)).map(|v| v.re).collect();
    let rest: Vec<C64> = z.iter().copied().filter(|v| !is_real(v)).collect();
    let mut zp: Vec<C64> = rest.iter().copied().filter(|v| v.im > 0.0).collect();
    let mut zn: Vec<C64> = rest.iter().copied().filter(|v| v.im < 0.0).collect();
    if zp.len() != zn.len() {
        return Err(design_err("a complex root has no matching conjugate"));
    }
    // Runs of (nearly) the same real part, each sorted by |imag|.
    let mut start = 0;
    while start < zp.len() {
        let mut stop = start;
        while stop + 1 < zp.len() && zp[stop + 1].re - zp[stop].re <= tol * zp[stop].norm() {
            stop += 1;
        }
        if stop > start {
            zp[start..=stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
            zn[start..=stop].sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
        }
        start = stop + 1;
    }
    for (a, b) in zp.iter().zip(&zn) {
        if (a - b.conj()).norm() > tol * b.norm() {
            return Err(design_err("a complex root has no matching conjugate"));
        }
    }
    let zc = zp
        .iter()
        .zip(&zn)
        .map(|(a, b)| (a + b.conj()) / 2.0)
        .collect();
    Ok((zc, zr))
}

/// The index in `from` nearest `to`: any, or the nearest real, or complex.
fn nearest(from: &[C64], to: C64, which: Which) -> Option<usize> {
    let mut order: Vec<usize> = (0..from.len()).collect();
    order.sort_by(|&i, &j| (from[i] - to).norm().total_cmp(&(from[j] - to).norm()));
    order.into_iter().find(|&i| match which {
        Which::Any => true,
        Which::Real => from[i].im == 0.0,
        Which::Complex => from[i].im != 0.0,
    })
}

#[derive(Clone, Copy)]
enum Which {
    Any,
    Real,
    Complex,
}

/// One section from up to two zeros and poles, gain 1, each polynomial
/// right-aligned as SciPy's `_single_zpksos`.
fn single_section(z: &[C64], p: &[C64]) -> Section {
    let mut s = Section {
        b: [0.0; 3],
        a: [0.0; 3],
    };
    let b = poly(z);
    let a = poly(p);
    s.b[3 - b.len()..].copy_from_slice(&b);
    s.a[3 - a.len()..].copy_from_slice(&a);
    s
}

/// Second-order sections of a digital filter, as SciPy's `zpk2sos(z, p, k)`
/// with its default pairing "nearest": the poles closest to the unit
/// circle go last, each with its nearest zeros; the gain in the first.
pub fn zpk2sos(f: &Zpk) -> Result<Vec<Section>, DspError> {
    if f.z.is_empty() && f.p.is_empty() {
        return Ok(vec![Section {
            b: [f.k, 0.0, 0.0],
            a: [1.0, 0.0, 0.0],
        }]);
    }
    let zero = C64::new(0.0, 0.0);
    let mut p = f.p.clone();
    let mut z = f.z.clone();
    p.extend(std::iter::repeat_n(zero, z.len().saturating_sub(p.len())));
    z.extend(std::iter::repeat_n(zero, p.len().saturating_sub(z.len())));
    let n_sections = p.len().max(z.len()).div_ceil(2);
    if p.len() % 2 == 1 {
        p.push(zero);
        z.push(zero);
    }
    let join = |(c, r): (Vec<C64>, Vec<f64>)| -> Vec<C64> {
        let mut v = c;
        v.extend(r.into_iter().map(|x| C64::new(x, 0.0)));
        v
    };
    let mut z = join(cplxreal(&z)?);
    let mut p = join(cplxreal(&p)?);
    let worst = |p: &[C64]| -> usize {
        let mut best = 0;
        for i in 1..p.len() {
            if (1.0 - p[i].norm()).abs() < (1.0 - p[best].norm()).abs() {
                best = i;
            }
        }
        best
    };
    let is_real = |v: &C64| v.im == 0.0;
    let mut sos = vec![
        Section {
            b: [0.0; 3],
            a: [0.0; 3]
        };
        n_sections
    ];
    let missing = || design_err("the poles and zeros cannot be paired into sections");
    for si in (0..n_sections).rev() {
        if p.is_empty() {
            return Err(missing());
        }
        let p1 = p.remove(worst(&p));
        let real_poles_left = p.iter().filter(|v| is_real(v)).count();
        if is_real(&p1) && real_poles_left == 0 {
            // The last real pole, with the nearest real zero.
            let i = nearest(&z, p1, Which::Real).ok_or_else(missing)?;
            let z1 = z.remove(i);
            sos[si] = single_section(&[z1, zero], &[p1, zero]);
        } else if p.len() + 1 == z.len()
            && !is_real(&p1)
            && real_poles_left == 1
            && z.iter().filter(|v| is_real(v)).count() == 1
        {
            // One real pole and one real zero left, and as many poles as
            // zeros to pair: this pole must take a complex zero.
            let i = nearest(&z, p1, Which::Complex).ok_or_else(missing)?;
            let z1 = z.remove(i);
            sos[si] = single_section(&[z1, z1.conj()], &[p1, p1.conj()]);
        } else {
            let p2 = if is_real(&p1) {
                let reals: Vec<usize> = (0..p.len()).filter(|&i| is_real(&p[i])).collect();
                let sub: Vec<C64> = reals.iter().map(|&i| p[i]).collect();
                p.remove(reals[worst(&sub)])
            } else {
                p1.conj()
            };
            if !z.is_empty() {
                let i = nearest(&z, p1, Which::Any).ok_or_else(missing)?;
                let z1 = z.remove(i);
                if !is_real(&z1) {
                    sos[si] = single_section(&[z1, z1.conj()], &[p1, p2]);
                } else if !z.is_empty() {
                    let j = nearest(&z, p1, Which::Real).ok_or_else(missing)?;
                    let z2 = z.remove(j);
                    sos[si] = single_section(&[z1, z2], &[p1, p2]);
                } else {
                    sos[si] = single_section(&[z1], &[p1, p2]);
                }
            } else {
                sos[si] = single_section(&[], &[p1, p2]);
            }
        }
    }
    if !(p.is_empty() && z.is_empty()) {
        return Err(missing());
    }
    for b in &mut sos[0].b {
        *b *= f.k;
    }
    Ok(sos)
}
