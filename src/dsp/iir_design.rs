//! IIR filter design as `scipy.signal.iirfilter`: the analog low-pass
//! prototypes (`buttap`, `cheb1ap`, `cheb2ap` here, `ellipap` in
//! `elliptic`, `besselap` with norm "phase" in `bessel`), the frequency
//! transforms in zero-pole-gain form (`lp2lp_zpk`, `lp2hp_zpk`,
//! `lp2bp_zpk`, `lp2bs_zpk`), the bilinear transform (`bilinear_zpk`), and
//! the design itself (`iirfilter`), written out by `sections` (`zpk2sos`,
//! `zpk2tf`, re-exported here). Also the notch and peak designs of
//! `iirnotch`/`iirpeak`.
//!
//! Each step is SciPy's own arithmetic, in SciPy's order (the corner
//! normalised to Nyquist, pre-warped with fs = 2), so designs agree with
//! SciPy to rounding: `tests/sigproc_filters.rs` checks 1e-10 against
//! recorded SciPy designs.

pub use super::bessel::{besselap, MAX_BESSEL_ORDER};
pub use super::elliptic::{ellipap, ellipj, ellipk, ellipkm1};
pub use super::sections::{poly, zpk2sos, zpk2tf};
use super::zpk::{c, design_err, ndiv, prod, C64};
pub use super::zpk::{Section, Zpk};
use super::DspError;
use std::f64::consts::PI;

/// The highest order `iirfilter` designs: beyond SciPy's own tests (Bessel
/// 72, the others 28), with the sections still stable.
pub const MAX_ORDER: usize = 100;

/// The prototype family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FilterKind {
    Butter,
    /// Pass-band ripple (dB).
    Cheby1(f64),
    /// Stop-band attenuation (dB).
    Cheby2(f64),
    /// Pass-band ripple and stop-band attenuation (dB).
    Ellip(f64, f64),
    /// Bessel, normalised as SciPy's norm="phase".
    Bessel,
}

/// The band type, with SciPy's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BandType {
    Low,
    High,
    Pass,
    Stop,
}

impl BandType {
    /// SciPy's `band_dict` names.
    pub fn parse(s: &str) -> Option<BandType> {
        Some(match s.to_ascii_lowercase().as_str() {
            "low" | "lowpass" | "l" | "lp" => BandType::Low,
            "high" | "highpass" | "h" | "hp" => BandType::High,
            "band" | "bandpass" | "pass" | "bp" => BandType::Pass,
            "stop" | "bandstop" | "bands" | "bs" => BandType::Stop,
            _ => return None,
        })
    }

    pub fn is_band(self) -> bool {
        matches!(self, BandType::Pass | BandType::Stop)
    }
}

/// The analog Butterworth prototype, as `buttap(N)`.
pub fn buttap(n: usize) -> Zpk {
    let nn = n as f64;
    let p = (0..n)
        .map(|i| {
            let m = -nn + 1.0 + 2.0 * i as f64;
            -(C64::new(0.0, PI * m / (2.0 * nn))).exp()
        })
        .collect();
    Zpk {
        z: vec![],
        p,
        k: 1.0,
    }
}

/// The analog Chebyshev type I prototype, as `cheb1ap(N, rp)`.
pub fn cheb1ap(n: usize, rp: f64) -> Zpk {
    if n == 0 {
        return Zpk {
            z: vec![],
            p: vec![],
            k: 10f64.powf(-rp / 20.0),
        };
    }
    let nn = n as f64;
    let eps = (10f64.powf(0.1 * rp) - 1.0).sqrt();
    let mu = 1.0 / nn * (1.0 / eps).asinh();
    let p: Vec<C64> = (0..n)
        .map(|i| {
            let m = -nn + 1.0 + 2.0 * i as f64;
            let theta = PI * m / (2.0 * nn);
            -(C64::new(mu, theta)).sinh()
        })
        .collect();
    let neg: Vec<C64> = p.iter().map(|v| -v).collect();
    let mut k = prod(&neg).re;
    if n.is_multiple_of(2) {
        k /= (1.0 + eps * eps).sqrt();
    }
    Zpk { z: vec![], p, k }
}

/// The analog Chebyshev type II prototype, as `cheb2ap(N, rs)`.
pub fn cheb2ap(n: usize, rs: f64) -> Zpk {
    if n == 0 {
        return Zpk {
            z: vec![],
            p: vec![],
            k: 1.0,
        };
    }
    let nn = n as f64;
    let de = 1.0 / (10f64.powf(0.1 * rs) - 1.0).sqrt();
    let mu = (1.0 / de).asinh() / nn;
    let m: Vec<f64> = if n % 2 == 1 {
        let mut m: Vec<f64> = (0..)
            .map(|i| -nn + 1.0 + 2.0 * i as f64)
            .take_while(|&v| v < 0.0)
            .collect();
        m.extend((0..).map(|i| 2.0 + 2.0 * i as f64).take_while(|&v| v < nn));
        m
    } else {
        (0..n).map(|i| -nn + 1.0 + 2.0 * i as f64).collect()
    };
    let z: Vec<C64> = m
        .iter()
        .map(|&m| ndiv(C64::new(0.0, 1.0), c((m * PI / (2.0 * nn)).sin())))
        .collect();
    let p: Vec<C64> = (0..n)
        .map(|i| {
            let m1 = -nn + 1.0 + 2.0 * i as f64;
            let theta1 = PI * m1 / (2.0 * nn);
            ndiv(c(-1.0), C64::new(mu, theta1).sinh())
        })
        .collect();
    let np: Vec<C64> = p.iter().map(|v| -v).collect();
    let nz: Vec<C64> = z.iter().map(|v| -v).collect();
    let k = ndiv(prod(&np), prod(&nz)).re;
    Zpk { z, p, k }
}

fn relative_degree(z: &Zpk) -> Result<usize, DspError> {
    z.p.len()
        .checked_sub(z.z.len())
        .ok_or_else(|| design_err("the filter has more zeros than poles"))
}

/// Low-pass to low-pass at `wo` (rad/s).
pub fn lp2lp_zpk(f: &Zpk, wo: f64) -> Result<Zpk, DspError> {
    let degree = relative_degree(f)?;
    Ok(Zpk {
        z: f.z.iter().map(|&z| c(wo) * z).collect(),
        p: f.p.iter().map(|&p| c(wo) * p).collect(),
        k: f.k * wo.powi(degree as i32),
    })
}

/// Low-pass to high-pass at `wo`.
pub fn lp2hp_zpk(f: &Zpk, wo: f64) -> Result<Zpk, DspError> {
    let degree = relative_degree(f)?;
    let mut z: Vec<C64> = f.z.iter().map(|&z| ndiv(c(wo), z)).collect();
    z.extend(std::iter::repeat_n(C64::new(0.0, 0.0), degree));
    let nz: Vec<C64> = f.z.iter().map(|v| -v).collect();
    let np: Vec<C64> = f.p.iter().map(|v| -v).collect();
    Ok(Zpk {
        z,
        p: f.p.iter().map(|&p| ndiv(c(wo), p)).collect(),
        k: f.k * ndiv(prod(&nz), prod(&np)).re,
    })
}

fn shift_pair(v: &[C64], wo: f64) -> Vec<C64> {
    let w2 = c(wo * wo);
    let mut out: Vec<C64> = v.iter().map(|&x| x + (x * x - w2).sqrt()).collect();
    out.extend(v.iter().map(|&x| x - (x * x - w2).sqrt()));
    out
}

/// Low-pass to band-pass of centre `wo` and width `bw`.
pub fn lp2bp_zpk(f: &Zpk, wo: f64, bw: f64) -> Result<Zpk, DspError> {
    let degree = relative_degree(f)?;
    let zl: Vec<C64> = f.z.iter().map(|&z| ndiv(z * c(bw), c(2.0))).collect();
    let pl: Vec<C64> = f.p.iter().map(|&p| ndiv(p * c(bw), c(2.0))).collect();
    let mut z = shift_pair(&zl, wo);
    z.extend(std::iter::repeat_n(C64::new(0.0, 0.0), degree));
    Ok(Zpk {
        z,
        p: shift_pair(&pl, wo),
        k: f.k * bw.powi(degree as i32),
    })
}

/// Low-pass to band-stop of centre `wo` and width `bw`.
pub fn lp2bs_zpk(f: &Zpk, wo: f64, bw: f64) -> Result<Zpk, DspError> {
    let degree = relative_degree(f)?;
    let zh: Vec<C64> = f.z.iter().map(|&z| ndiv(c(bw / 2.0), z)).collect();
    let ph: Vec<C64> = f.p.iter().map(|&p| ndiv(c(bw / 2.0), p)).collect();
    let mut z = shift_pair(&zh, wo);
    z.extend(std::iter::repeat_n(C64::new(0.0, wo), degree));
    z.extend(std::iter::repeat_n(C64::new(0.0, -wo), degree));
    let nz: Vec<C64> = f.z.iter().map(|v| -v).collect();
    let np: Vec<C64> = f.p.iter().map(|v| -v).collect();
    Ok(Zpk {
        z,
        p: shift_pair(&ph, wo),
        k: f.k * ndiv(prod(&nz), prod(&np)).re,
    })
}

/// The bilinear transform at sample rate `fs`.
pub fn bilinear_zpk(f: &Zpk, fs: f64) -> Result<Zpk, DspError> {
    let degree = relative_degree(f)?;
    let fs2 = 2.0 * fs;
    let mut z: Vec<C64> = f.z.iter().map(|&z| ndiv(c(fs2) + z, c(fs2) - z)).collect();
    z.extend(std::iter::repeat_n(C64::new(-1.0, 0.0), degree));
    let dz: Vec<C64> = f.z.iter().map(|&z| c(fs2) - z).collect();
    let dp: Vec<C64> = f.p.iter().map(|&p| c(fs2) - p).collect();
    Ok(Zpk {
        z,
        p: f.p.iter().map(|&p| ndiv(c(fs2) + p, c(fs2) - p)).collect(),
        k: f.k * ndiv(prod(&dz), prod(&dp)).re,
    })
}

/// The digital filter of SciPy's `iirfilter(N, Wn, rp, rs, btype,
/// ftype=…, fs=fs)`, in zero-pole-gain form; `wn` holds one corner (Hz)
/// or, for band types, two.
pub fn iirfilter(
    order: usize,
    wn_hz: &[f64],
    band: BandType,
    kind: FilterKind,
    fs: f64,
) -> Result<Zpk, DspError> {
    if order == 0 || order > MAX_ORDER {
        return Err(design_err(format!(
            "the order is {order}: it must lie in 1..={MAX_ORDER}"
        )));
    }
    if !(fs.is_finite() && fs > 0.0) {
        return Err(design_err(format!(
            "the sample rate is {} Hz: it must be a positive number",
            super::num(fs)
        )));
    }
    let want = if band.is_band() { 2 } else { 1 };
    if wn_hz.len() != want {
        return Err(design_err(if band.is_band() {
            format!(
                "a band or stop filter takes its two edges as [f1, f2], found {} numbers",
                wn_hz.len()
            )
        } else {
            format!(
                "a low or high filter takes one corner frequency, found {} numbers",
                wn_hz.len()
            )
        }));
    }
    let nyq = fs / 2.0;
    let wn: Vec<f64> = wn_hz.iter().map(|f| f / nyq).collect();
    for (&w, &f) in wn.iter().zip(wn_hz) {
        if !(w.is_finite() && w > 0.0 && w < 1.0) {
            return Err(design_err(format!(
                "corner {} Hz must lie strictly between 0 and half the sample rate, {} Hz",
                super::num(f),
                super::num(nyq)
            )));
        }
    }
    if wn.len() == 2 && wn[0] >= wn[1] {
        return Err(design_err(format!(
            "the band's lower edge {} Hz must be below its upper edge {} Hz",
            super::num(wn_hz[0]),
            super::num(wn_hz[1])
        )));
    }
    let check_db = |what: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(design_err(format!(
                "{what} is {} dB: it must be a positive number",
                super::num(v)
            )))
        }
    };
    let proto = match kind {
        FilterKind::Butter => buttap(order),
        FilterKind::Cheby1(rp) => {
            check_db("the pass-band ripple rp", rp)?;
            cheb1ap(order, rp)
        }
        FilterKind::Cheby2(rs) => {
            check_db("the stop-band attenuation rs", rs)?;
            cheb2ap(order, rs)
        }
        FilterKind::Ellip(rp, rs) => {
            check_db("the pass-band ripple rp", rp)?;
            check_db("the stop-band attenuation rs", rs)?;
            ellipap(order, rp, rs)?
        }
        FilterKind::Bessel => besselap(order)?,
    };
    let fs_norm = 2.0;
    let warped: Vec<f64> = wn
        .iter()
        .map(|w| 2.0 * fs_norm * (PI * w / fs_norm).tan())
        .collect();
    let analog = match band {
        BandType::Low => lp2lp_zpk(&proto, warped[0])?,
        BandType::High => lp2hp_zpk(&proto, warped[0])?,
        BandType::Pass | BandType::Stop => {
            let bw = warped[1] - warped[0];
            let wo = (warped[0] * warped[1]).sqrt();
            if band == BandType::Pass {
                lp2bp_zpk(&proto, wo, bw)?
            } else {
                lp2bs_zpk(&proto, wo, bw)?
            }
        }
    };
    let digital = bilinear_zpk(&analog, fs_norm)?;
    if !digital.k.is_finite()
        || digital
            .p
            .iter()
            .chain(&digital.z)
            .any(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(design_err(
            "the design overflowed: the order or the ripple is too large",
        ));
    }
    Ok(digital)
}

/// The second-order notch (`peak` false) or peak filter of SciPy's
/// `iirnotch(w0, Q, fs)` / `iirpeak(w0, Q, fs)`: (b, a).
pub fn notch_peak(f0: f64, q: f64, fs: f64, peak: bool) -> Result<([f64; 3], [f64; 3]), DspError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(design_err(format!(
            "the sample rate is {} Hz: it must be a positive number",
            super::num(fs)
        )));
    }
    if !(q.is_finite() && q > 0.0) {
        return Err(design_err(format!(
            "the quality factor Q is {}: it must be a positive number",
            super::num(q)
        )));
    }
    let w0 = 2.0 * f0 / fs;
    if !(w0 > 0.0 && w0 < 1.0) {
        return Err(design_err(format!(
            "the centre {} Hz must lie strictly between 0 and half the sample rate, {} Hz",
            super::num(f0),
            super::num(fs / 2.0)
        )));
    }
    let bw = w0 / q * PI;
    let w0 = w0 * PI;
    let beta = (bw / 2.0).tan();
    let gain = 1.0 / (1.0 + beta);
    let b = if peak {
        let g = 1.0 - gain;
        [g, 0.0, -g]
    } else {
        [gain, gain * (-2.0 * w0.cos()), gain]
    };
    let a = [1.0, -2.0 * gain * w0.cos(), 2.0 * gain - 1.0];
    Ok((b, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notch_has_zero_gain_at_its_centre() {
        let (b, a) = notch_peak(10.0, 30.0, 100.0, false).unwrap();
        let z = C64::from_polar(1.0, 2.0 * PI * 10.0 / 100.0);
        let zi = z.inv();
        let h = (b[0] + zi * (b[1] + zi * b[2])) / (a[0] + zi * (a[1] + zi * a[2]));
        // The numerator cancels to a few ulp of 1; the denominator there is
        // about the notch's bandwidth (2π·f0/Q/fs ≈ 0.02), so |H| is ~1e-14.
        assert!(h.norm() < 1e-13, "{h} from b {b:?}, a {a:?}");
        assert!(notch_peak(60.0, 30.0, 100.0, true).is_err());
    }
}
