//! Trigonometric commands. A trailing `degrees` flag of 1 means the angles
//! are in degrees, as in MAGIC's `sinfr 1 10 1`; 0 means radians.

use super::{FrameResult, Workspace};

const IMPOSSIBLE: &str = "the input was not finite";

fn to_radians(degrees: bool) -> f64 {
    if degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    }
}

/// Most harmonics `fourier` takes (the memo's series have 8).
pub const MAX_HARMONICS: usize = 64;

impl Workspace {
    /// `sinfr S D deg`: D = sin S.
    pub fn sinfr(&mut self, src: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        self.sin_or_cos("sinfr", src, dest, degrees, false)
    }

    /// `cosfr S D deg`: D = cos S.
    pub fn cosfr(&mut self, src: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        self.sin_or_cos("cosfr", src, dest, degrees, true)
    }

    fn sin_or_cos(
        &mut self,
        command: &'static str,
        src: i64,
        dest: i64,
        degrees: bool,
        cos: bool,
    ) -> FrameResult<()> {
        let dest = super::frame_number(command, dest)?;
        let (sines, cosines) = self.sines_and_cosines(command, src, degrees)?;
        let (keep, spare) = if cos {
            (cosines, sines)
        } else {
            (sines, cosines)
        };
        self.give_buffer(spare);
        self.store_buffer(command, src, dest, keep, false, IMPOSSIBLE)
    }

    /// sin S and cos S over the range, in two scratch buffers laid out as
    /// `store_buffer` takes them (the points before the range first).
    fn sines_and_cosines(
        &mut self,
        command: &'static str,
        src: i64,
        degrees: bool,
    ) -> FrameResult<(Vec<f64>, Vec<f64>)> {
        self.source(command, src)?;
        let (mut sines, mut cosines) = (self.take_buffer(), self.take_buffer());
        let before = sines.len();
        let values = self.values(command, src).expect("checked");
        sines.resize(before + values.len(), 0.0);
        cosines.resize(before + values.len(), 0.0);
        sin_cos(
            values,
            to_radians(degrees),
            &mut sines[before..],
            &mut cosines[before..],
        );
        Ok((sines, cosines))
    }

    /// `sincosfr S Ds Dc deg`: Ds = sin S and Dc = cos S in one pass (an
    /// engine optimisation: the values are bit for bit those of `sinfr S Ds
    /// deg` and `cosfr S Dc deg`, which share one range reduction here). Both
    /// are computed from S before either is stored, and neither is stored if
    /// the other cannot be; Ds = Dc keeps the cosine.
    pub fn sincosfr(&mut self, src: i64, dsin: i64, dcos: i64, degrees: bool) -> FrameResult<()> {
        let command = "sincosfr";
        let dsin = super::frame_number(command, dsin)?;
        let dcos = super::frame_number(command, dcos)?;
        let (sines, cosines) = self.sines_and_cosines(command, src, degrees)?;
        let before = self.range().first - 1;
        self.check_finite(command, dsin, &sines[before..], IMPOSSIBLE)?;
        self.check_finite(command, dcos, &cosines[before..], IMPOSSIBLE)?;
        self.check_growth(command, &[dsin, dcos])?;
        self.store_buffer(command, src, dsin, sines, true, IMPOSSIBLE)?;
        self.store_buffer(command, src, dcos, cosines, true, IMPOSSIBLE)
    }

    /// `fourier S D p q`: D = Σ p(n) sin(n S) + q(n) cos(n S) over n = 1 …
    /// len, S in degrees (the memo's series of Eqs. 6 and 8, which the
    /// `fseries` and `fnseries` macros evaluate harmonic by harmonic). One
    /// sine and cosine a point; the higher harmonics by the angle-addition
    /// recurrence sin((n+1)x) = sin nx cos x + cos nx sin x, cos((n+1)x) =
    /// cos nx cos x − sin nx sin x, which agrees with evaluating each
    /// harmonic directly to about 1e-15 for the 8 harmonics used (tested to
    /// 1e-13 for 64). Run 256 points at a time, harmonic by harmonic, so
    /// the loops vectorise.
    pub fn fourier(&mut self, src: i64, dest: i64, p: &[f64], q: &[f64]) -> FrameResult<()> {
        const CHUNK: usize = 256;
        let command = "fourier";
        let dest = super::frame_number(command, dest)?;
        if p.len() != q.len() || p.is_empty() || p.len() > MAX_HARMONICS {
            return Err(super::FrameError::Invalid {
                command,
                message: format!(
                    "the sine and cosine coefficients must be two lists of the same length, 1 to \
                     {MAX_HARMONICS}, found {} and {}",
                    p.len(),
                    q.len()
                ),
            });
        }
        for c in p.iter().chain(q) {
            super::finite(command, "a coefficient", *c)?;
        }
        self.source(command, src)?;
        let mut buf = self.take_buffer();
        let before = buf.len();
        let values = self.values(command, src).expect("checked");
        buf.resize(before + values.len(), 0.0);
        let (mut s1, mut c1) = ([0.0; CHUNK], [0.0; CHUNK]);
        let (mut s, mut c) = ([0.0; CHUNK], [0.0; CHUNK]);
        for (x, out) in values.chunks(CHUNK).zip(buf[before..].chunks_mut(CHUNK)) {
            let n = x.len();
            let (s1, c1) = (&mut s1[..n], &mut c1[..n]);
            let (s, c) = (&mut s[..n], &mut c[..n]);
            sin_cos(x, to_radians(true), s1, c1);
            s.copy_from_slice(s1);
            c.copy_from_slice(c1);
            let (p0, q0) = (p[0], q[0]);
            for i in 0..n {
                out[i] = p0 * s[i] + q0 * c[i];
            }
            for (&pn, &qn) in p.iter().zip(q).skip(1) {
                for i in 0..n {
                    let (sn, cn) = (s[i] * c1[i] + c[i] * s1[i], c[i] * c1[i] - s[i] * s1[i]);
                    s[i] = sn;
                    c[i] = cn;
                    out[i] += pn * sn + qn * cn;
                }
            }
        }
        self.store_buffer(command, src, dest, buf, false, "the series overflowed")
    }

    /// `atanfr S D deg`: D = atan S, in degrees when the flag is set.
    pub fn atanfr(&mut self, src: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        let k = to_radians(degrees);
        self.map1("atanfr", src, dest, IMPOSSIBLE, |v| v.atan() / k)
    }

    /// `atan2fr Y X D deg`: D = atan2(Y, X), in degrees when the flag is set.
    pub fn atan2fr(&mut self, y: i64, x: i64, dest: i64, degrees: bool) -> FrameResult<()> {
        let k = to_radians(degrees);
        self.map2("atan2fr", y, x, dest, IMPOSSIBLE, |y, x| y.atan2(x) / k)
    }
}

/// sin(x·k) and cos(x·k) of every value: the operations of `wide`'s
/// `f64x4::sin_cos` as this crate builds it (SSE2, no FMA: Agner Fog's VCL
/// reduction and polynomials), one lane at a time so that the compiler
/// vectorises the loop for the widest unit the CPU has (AVX2 when present,
/// chosen at run time). IEEE arithmetic without contraction gives the same
/// bits at any width, so this is `sinfr`/`cosfr` bit for bit (tested).
pub(crate) fn sin_cos(x: &[f64], k: f64, sines: &mut [f64], cosines: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            unsafe { sin_cos_avx2(x, k, sines, cosines) };
            return;
        }
    }
    sin_cos_lanes(x, k, sines, cosines);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sin_cos_avx2(x: &[f64], k: f64, sines: &mut [f64], cosines: &mut [f64]) {
    sin_cos_lanes(x, k, sines, cosines);
}

// The constants are wide's (VCL's) as written there, digits beyond f64 included.
#[allow(clippy::excessive_precision)]
#[inline(always)]
fn sin_cos_lanes(x: &[f64], k: f64, sines: &mut [f64], cosines: &mut [f64]) {
    const P0S: f64 = -1.66666666666666307295E-1;
    const P1S: f64 = 8.33333333332211858878E-3;
    const P2S: f64 = -1.98412698295895385996E-4;
    const P3S: f64 = 2.75573136213857245213E-6;
    const P4S: f64 = -2.50507477628578072866E-8;
    const P5S: f64 = 1.58962301576546568060E-10;
    const P0C: f64 = 4.16666666666665929218E-2;
    const P1C: f64 = -1.38888888888730564116E-3;
    const P2C: f64 = 2.48015872888517045348E-5;
    const P3C: f64 = -2.75573141792967388112E-7;
    const P4C: f64 = 2.08757008419747316778E-9;
    const P5C: f64 = -1.13585365213876817300E-11;
    const DP1: f64 = 7.853981554508209228515625E-1 * 2.;
    const DP2: f64 = 7.94662735614792836714E-9 * 2.;
    const DP3: f64 = 3.06161699786838294307E-17 * 2.;
    const TWO_OVER_PI: f64 = 2.0 / std::f64::consts::PI;
    // 2^52: adding and subtracting it rounds to an integer (wide's SSE2 round).
    const MAGIC: f64 = 4503599627370496.0;
    const SIGN: u64 = 1 << 63;
    let n = x.len().min(sines.len()).min(cosines.len());
    for i in 0..n {
        let v = x[i] * k;
        let xa = v.abs();
        let y = (xa * TWO_OVER_PI + MAGIC) - MAGIC;
        let q = y as i64;
        let r = ((xa - y * DP1) - y * DP2) - y * DP3;
        let x2 = r * r;
        let x4 = x2 * x2;
        let x8 = x4 * x4;
        // wide's polynomial_5: (c3 z + c2) z² + ((c5 z + c4) z⁴ + (c1 z + c0)), z = x².
        let ps = (P3S * x2 + P2S) * x4 + ((P5S * x2 + P4S) * x8 + (P1S * x2 + P0S));
        let pc = (P3C * x2 + P2C) * x4 + ((P5C * x2 + P4C) * x8 + (P1C * x2 + P0C));
        let mut s = (r * x2) * ps + r;
        let mut c = x4 * pc + (1.0 - x2 * 0.5);
        if q > 0x80000000000000 {
            s = 0.0;
            c = 1.0;
        }
        let swap = q & 1 != 0;
        let (sin1, cos1) = if swap { (c, s) } else { (s, c) };
        let sign_sin = ((q << 62) as u64 ^ v.to_bits()) & SIGN;
        let sign_cos = ((q.wrapping_add(1) & 2) << 62) as u64;
        sines[i] = f64::from_bits(sin1.to_bits() ^ sign_sin);
        cosines[i] = f64::from_bits(cos1.to_bits() ^ sign_cos);
    }
}

#[cfg(test)]
mod tests {
    use crate::frames::Workspace;

    #[test]
    fn vector_sin_and_cos_agree_with_libm_everywhere_in_a_frame() {
        // 4099 points: whole chunks and a tail of 3, degrees up to ±3000.
        let values: Vec<f64> = (0..4099).map(|i| i as f64 * 1.4637 - 3000.0).collect();
        let mut ws = Workspace::new();
        ws.point(1, values.len() as i64).unwrap();
        ws.set_frame("test", 1, values.clone()).unwrap();
        ws.sinfr(1, 2, true).unwrap();
        ws.cosfr(1, 3, false).unwrap();
        let s = ws.values("test", 2).unwrap();
        let c = ws.values("test", 3).unwrap();
        for (i, &v) in values.iter().enumerate() {
            assert!((s[i] - v.to_radians().sin()).abs() <= 4.5e-16, "sin at {v}");
            assert!(
                (c[i] - v.cos()).abs() <= 4.5e-16 * v.abs().max(1.0),
                "cos at {v}"
            );
        }
    }

    #[test]
    fn the_vectorised_sine_and_cosine_are_wides_bit_for_bit() {
        let mut x: Vec<f64> = (0..20_000).map(|i| (i as f64 - 10_000.0) * 0.731).collect();
        x.extend([
            0.0, -0.0, 90.0, 180.0, -270.0, 45.0, 1e-300, 5e-324, 1e6, -3.6e7, 1e15,
        ]);
        for k in [std::f64::consts::PI / 180.0, 1.0] {
            let mut s = vec![0.0; x.len()];
            let mut c = vec![0.0; x.len()];
            super::sin_cos(&x, k, &mut s, &mut c);
            let mut s2 = vec![0.0; x.len()];
            let mut c2 = vec![0.0; x.len()];
            super::sin_cos_lanes(&x, k, &mut s2, &mut c2);
            for (i, &v) in x.iter().enumerate() {
                let (ws, wc) = (wide::f64x4::splat(v) * wide::f64x4::splat(k)).sin_cos();
                assert_eq!(s[i].to_bits(), ws.to_array()[0].to_bits(), "sin {v}");
                assert_eq!(c[i].to_bits(), wc.to_array()[0].to_bits(), "cos {v}");
                assert_eq!(s2[i].to_bits(), s[i].to_bits(), "{v}");
                assert_eq!(c2[i].to_bits(), c[i].to_bits(), "{v}");
            }
        }
    }

    #[test]
    fn sincosfr_is_sinfr_and_cosfr_bit_for_bit() {
        let values: Vec<f64> = (0..1027).map(|i| i as f64 * 0.917 - 400.0).collect();
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, values.clone()).unwrap();
        ws.point(2, values.len() as i64).unwrap();
        ws.sinfr(1, 2, true).unwrap();
        ws.cosfr(1, 3, true).unwrap();
        // Into the source itself: both from S as it was.
        ws.set_frame("test", 4, values).unwrap();
        ws.sincosfr(4, 4, 5, true).unwrap();
        // Over the range (point 1 of frame 4 keeps its value).
        assert!(ws.values("t", 2).unwrap() == ws.values("t", 4).unwrap());
        assert!(ws.values("t", 3).unwrap() == ws.values("t", 5).unwrap());
        assert_eq!(ws.frame(4).unwrap().values[0], -400.0);
        assert_eq!(ws.frame(4).unwrap().written_by, "sincosfr");
        // A missing source leaves both destinations alone.
        assert!(ws.sincosfr(9, 6, 7, true).is_err());
        assert!(ws.frame(6).is_none() && ws.frame(7).is_none());
    }

    #[test]
    fn fourier_by_recurrence_agrees_with_each_harmonic_evaluated_directly() {
        let theta: Vec<f64> = (0..2051)
            .map(|i| (i as f64 * 7.31).rem_euclid(360.0))
            .collect();
        let mut ws = Workspace::new();
        ws.point(1, theta.len() as i64).unwrap();
        ws.set_frame("test", 1, theta.clone()).unwrap();
        // Each harmonic alone, up to the 64th, against libm's sin and cos.
        let mut worst: f64 = 0.0;
        for n in 1..=super::MAX_HARMONICS {
            let mut p = vec![0.0; n];
            let mut q = vec![0.0; n];
            p[n - 1] = 1.0;
            ws.fourier(1, 2, &p, &q).unwrap();
            p[n - 1] = 0.0;
            q[n - 1] = 1.0;
            ws.fourier(1, 3, &p, &q).unwrap();
            let (s, c) = (ws.values("t", 2).unwrap(), ws.values("t", 3).unwrap());
            for (i, &t) in theta.iter().enumerate() {
                let x = n as f64 * t.to_radians();
                worst = worst
                    .max((s[i] - x.sin()).abs())
                    .max((c[i] - x.cos()).abs());
            }
        }
        assert!(worst <= 1e-13, "worst {worst:e}");
        // The memo's series: 8 harmonics of both kinds, as fseries sums them.
        let a = [0.012, -0.004, 0.002, 0.0, 0.001, 0.0, 0.0, -0.0005];
        let b = [-0.008, 0.003, 0.0, 0.0015, 0.0, 0.0, 0.0007, 0.0];
        ws.fourier(1, 4, &a, &b).unwrap();
        for (i, &t) in theta.iter().enumerate() {
            let direct: f64 = (1..=8)
                .map(|n| {
                    let x = (n as f64 * t).to_radians();
                    a[n - 1] * x.sin() + b[n - 1] * x.cos()
                })
                .sum();
            let got = ws.values("t", 4).unwrap()[i];
            assert!(
                (got - direct).abs() <= 1e-15,
                "{got} against {direct} at {t}"
            );
        }
        assert!(ws.fourier(1, 5, &a, &b[..7]).is_err());
        assert!(ws.fourier(1, 5, &[], &[]).is_err());
        assert!(ws.fourier(1, 5, &[f64::NAN], &[0.0]).is_err());
        assert!(ws.frame(5).is_none());
    }

    #[test]
    fn degrees_and_radians() {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, vec![0.0, 30.0, 90.0]).unwrap();
        ws.set_frame("test", 2, vec![1.0, -1.0, 0.0]).unwrap();
        ws.point(1, 3).unwrap();
        ws.sinfr(1, 3, true).unwrap();
        let s = &ws.frame(3).unwrap().values;
        assert!(s[0].abs() < 1e-15 && (s[1] - 0.5).abs() < 1e-15 && (s[2] - 1.0).abs() < 1e-15);
        ws.cosfr(1, 4, true).unwrap();
        assert!((ws.frame(4).unwrap().values[1] - 3f64.sqrt() / 2.0).abs() < 1e-15);
        ws.sinfr(2, 5, false).unwrap();
        assert!((ws.frame(5).unwrap().values[0] - 1f64.sin()).abs() < 1e-15);
        ws.atanfr(2, 6, true).unwrap();
        assert!((ws.frame(6).unwrap().values[1] + 45.0).abs() < 1e-12);
        ws.atan2fr(2, 2, 7, false).unwrap(); // atan2(y, y)
        assert!((ws.frame(7).unwrap().values[1] + 3.0 * std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    }
}
