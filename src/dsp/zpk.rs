//! The zero-pole-gain form the IIR design steps pass along (`Zpk`), the
//! second-order section they end in (`Section`), and NumPy's complex
//! arithmetic they share (its division keeps SciPy's branch choices), so
//! the prototypes, the transforms and the pairing agree with SciPy to
//! rounding.

use super::DspError;
use rustfft::num_complex::Complex;

pub type C64 = Complex<f64>;

/// One second-order section: `(b0 + b1 z⁻¹ + b2 z⁻²) / (a0 + a1 z⁻¹ + a2 z⁻²)`,
/// a0 = 1 in every design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub b: [f64; 3],
    pub a: [f64; 3],
}

/// A filter as zeros, poles and gain.
#[derive(Debug, Clone, PartialEq)]
pub struct Zpk {
    pub z: Vec<C64>,
    pub p: Vec<C64>,
    pub k: f64,
}

pub(super) fn design_err(m: impl Into<String>) -> DspError {
    DspError::Design(m.into())
}

/// `10^x − 1` without cancellation, as SciPy's `_pow10m1`.
pub(super) fn pow10m1(x: f64) -> f64 {
    (std::f64::consts::LN_10 * x).exp_m1()
}

pub(super) fn prod(v: &[C64]) -> C64 {
    v.iter().fold(C64::new(1.0, 0.0), |a, b| a * b)
}

/// A real number as NumPy promotes it to complex.
pub(super) fn c(r: f64) -> C64 {
    C64::new(r, 0.0)
}

/// NumPy's complex division (Smith's method, as its ufunc loop): it keeps
/// the sign of a zero imaginary part as NumPy does, which decides the
/// branch of a later square root on the negative real axis (a real
/// prototype pole's band-pass images), so poles come out in SciPy's order.
pub(super) fn ndiv(a: C64, b: C64) -> C64 {
    let (br, bi) = (b.re.abs(), b.im.abs());
    if br >= bi {
        if br == 0.0 && bi == 0.0 {
            return C64::new(a.re / br, a.im / br);
        }
        let rat = b.im / b.re;
        let scl = 1.0 / (b.re + b.im * rat);
        C64::new((a.re + a.im * rat) * scl, (a.im - a.re * rat) * scl)
    } else {
        let rat = b.re / b.im;
        let scl = 1.0 / (b.im + b.re * rat);
        C64::new((a.re * rat + a.im) * scl, (a.im * rat - a.re) * scl)
    }
}
