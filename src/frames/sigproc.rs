//! Signal-processing commands on whole frames: filters, spectra and
//! transfer functions, time base changes, correlation, fits, the Allan
//! deviation, and frames made from numbers.
//!
//! Rules (for users in `docs/commands.md`, "Signal processing"): these
//! commands ignore the point range. They read every point a source frame
//! holds, use its own x axis (the step is the sampling interval), and
//! replace the destination whole, giving it an x axis of its own: the
//! source's for filters, Hz from 0 for spectra, seconds of lag for `xcorr`.
//! Two sources must share one step. Results are checked finite before
//! anything is stored, so a failing command leaves every frame unchanged;
//! numbers returned to the script (a fit, a lag, a spectrum's summary) are
//! checked finite too ([`finite_out`]): a NaN or an infinity is an error.
//!
//! Every command works within the workspace's [`Budget`](crate::budget::Budget):
//! the `dsp` functions it calls are the `*_within` ones, which estimate
//! their allocations against the memory ceiling before making them and tick
//! the deadline in their loops; what a command allocates itself goes
//! through `Budget::collect` or `check_items` first.

use super::{frame_number, FrameError, FrameResult, Workspace, XAxis};
use crate::dsp::{self, num, DspError};
use std::path::Path;

/// What `welch` reports beside the spectrum it stores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchInfo {
    pub resolution_hz: f64,
    pub segments: usize,
    pub peak_hz: f64,
    pub total_power: f64,
}

impl WelchInfo {
    /// The bin spacing, segment count, highest bin above 0 Hz and total
    /// power of `w`'s first spectrum, each checked finite.
    pub(super) fn of(command: &'static str, w: &dsp::welch::Welch) -> FrameResult<WelchInfo> {
        let peak = (1..w.pxx.len())
            .max_by(|&i, &j| w.pxx[i].total_cmp(&w.pxx[j]))
            .unwrap_or(0);
        let why = "the spectrum overflowed (values or rate too large)";
        Ok(WelchInfo {
            resolution_hz: finite_out(command, "resolution_hz", w.df, why)?,
            segments: w.segments,
            peak_hz: finite_out(command, "peak_hz", peak as f64 * w.df, why)?,
            total_power: finite_out(
                command,
                "total_power",
                w.pxx.iter().sum::<f64>() * w.df,
                why,
            )?,
        })
    }
}

pub(super) fn dsp_err(command: &'static str, e: DspError) -> FrameError {
    match e {
        DspError::Design(message) | DspError::Argument(message) => {
            FrameError::Invalid { command, message }
        }
        DspError::Budget(source) => FrameError::Budget { command, source },
    }
}

pub(super) fn budget_err(
    command: &'static str,
) -> impl Fn(crate::budget::BudgetError) -> FrameError {
    move |source| FrameError::Budget { command, source }
}

/// A number a command returns to the script, if finite; else the error
/// saying which number and why (the one check every returned number passes).
pub(crate) fn finite_out(
    command: &'static str,
    what: &str,
    value: f64,
    why: &'static str,
) -> FrameResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FrameError::NotFiniteOutput {
            command,
            what: what.to_string(),
            value,
            why,
        })
    }
}

impl Workspace {
    /// A frame's values, whole; it must have been written.
    pub fn whole(&self, command: &'static str, number: i64) -> FrameResult<&[f64]> {
        let n = frame_number(command, number)?;
        let frame = self.frames[n]
            .as_ref()
            .ok_or(FrameError::NeverWritten { command, frame: n })?;
        Ok(&frame.values)
    }

    /// A frame's x axis (the frame must have been written).
    pub fn axis_of(&self, command: &'static str, number: i64) -> FrameResult<XAxis> {
        let n = frame_number(command, number)?;
        self.frames[n]
            .as_ref()
            .map(|f| f.x_axis)
            .ok_or(FrameError::NeverWritten { command, frame: n })
    }

    /// The sampling interval of a frame: its x step, which must be positive.
    pub fn sample_step(&self, command: &'static str, number: i64) -> FrameResult<f64> {
        let dx = self.axis_of(command, number)?.step();
        if !(dx.is_finite() && dx > 0.0) {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "frame {number} has an x step of {}: a sampled signal needs a positive \
                     step (set it with setscale or setto)",
                    num(dx)
                ),
            });
        }
        Ok(dx)
    }

    /// The common step of two frames, or an error naming both.
    pub(super) fn common_step(&self, command: &'static str, a: i64, b: i64) -> FrameResult<f64> {
        let (da, db) = (self.sample_step(command, a)?, self.sample_step(command, b)?);
        if !same_step(da, db) {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "frames {a} and {b} have different x steps, {} and {}: resample one first",
                    num(da),
                    num(db)
                ),
            });
        }
        Ok(da)
    }

    /// Replaces frame `number` whole with `values` on `axis`, after checking
    /// every value is finite and the frame-memory limit.
    pub fn put(
        &mut self,
        command: &'static str,
        number: i64,
        values: Vec<f64>,
        axis: XAxis,
    ) -> FrameResult<()> {
        let n = frame_number(command, number)?;
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(FrameError::NotFiniteResult {
                command,
                frame: n,
                point: i + 1,
                value: values[i],
                why: "the computation overflowed or divided by zero",
            });
        }
        if values.is_empty() {
            return Err(FrameError::Invalid {
                command,
                message: format!("the result for frame {n} would hold no points"),
            });
        }
        let old = self.frames[n].as_ref().map_or(0, |f| f.values.len());
        self.check_memory(command, n, values.len(), old)?;
        self.frames[n] = Some(super::Frame {
            values,
            x_axis: axis,
            written_by: command,
            unit: None,
        });
        Ok(())
    }

    /// `butter`/`filtfilt`: a Butterworth filter at the frame's own rate,
    /// causal (`zero_phase` false, as `sosfilt`) or forward-backward.
    pub fn butter(
        &mut self,
        command: &'static str,
        src: i64,
        dest: i64,
        order: i64,
        band: dsp::filter::Band,
        zero_phase: bool,
    ) -> FrameResult<()> {
        frame_number(command, dest)?;
        let dx = self.sample_step(command, src)?;
        if !(1..=dsp::filter::MAX_ORDER as i64).contains(&order) {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "the order is {order}: it must lie in 1..={}",
                    dsp::filter::MAX_ORDER
                ),
            });
        }
        let sos =
            dsp::filter::butter(order as usize, band, 1.0 / dx).map_err(|e| dsp_err(command, e))?;
        let x = self.whole(command, src)?;
        let y = if zero_phase {
            dsp::filter::sosfiltfilt_within(&sos, x, &self.budget)
        } else {
            dsp::filter::sosfilt_within(&sos, x, None, &self.budget)
        }
        .map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        self.put(command, dest, y, axis)
    }

    /// `lfilter(S, D, b, a)`: a direct-form filter from rest.
    pub fn lfilter(&mut self, src: i64, dest: i64, b: &[f64], a: &[f64]) -> FrameResult<()> {
        let command = "lfilter";
        frame_number(command, dest)?;
        let y = dsp::filter::lfilter_within(b, a, self.whole(command, src)?, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        self.put(command, dest, y, axis)
    }

    /// `movmean`/`movmedian(S, D, n)`.
    pub fn moving(
        &mut self,
        command: &'static str,
        src: i64,
        dest: i64,
        n: i64,
    ) -> FrameResult<()> {
        frame_number(command, dest)?;
        let x = self.whole(command, src)?;
        let n = usize::try_from(n).unwrap_or(0);
        let y = if command == "movmedian" {
            dsp::filter::movmedian_within(x, n, &self.budget)
        } else {
            dsp::filter::movmean_within(x, n, &self.budget)
        }
        .map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        self.put(command, dest, y, axis)
    }

    fn nperseg(command: &'static str, n: i64) -> FrameResult<usize> {
        usize::try_from(n).map_err(|_| FrameError::Invalid {
            command,
            message: format!("nperseg is {n}: it must be a positive number of points"),
        })
    }

    /// `welch(S, D, nperseg)`: the averaged PSD into D, x in Hz from 0.
    pub fn welch(&mut self, src: i64, dest: i64, nperseg: i64) -> FrameResult<WelchInfo> {
        let command = "welch";
        frame_number(command, dest)?;
        let dx = self.sample_step(command, src)?;
        let w = dsp::welch::welch_within(
            self.whole(command, src)?,
            None,
            1.0 / dx,
            Self::nperseg(command, nperseg)?,
            &self.budget,
        )
        .map_err(|e| dsp_err(command, e))?;
        let info = WelchInfo::of(command, &w)?;
        self.put(command, dest, w.pxx, XAxis::hz(w.df))?;
        Ok(info)
    }

    fn two_spectra(
        &self,
        command: &'static str,
        input: i64,
        output: i64,
        nperseg: i64,
    ) -> FrameResult<dsp::welch::Welch> {
        let dx = self.common_step(command, input, output)?;
        let (x, y) = (self.whole(command, input)?, self.whole(command, output)?);
        if x.len() != y.len() {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "frames {input} and {output} hold {} and {} points: they must be as long",
                    x.len(),
                    y.len()
                ),
            });
        }
        let w = dsp::welch::welch_within(
            x,
            Some(y),
            1.0 / dx,
            Self::nperseg(command, nperseg)?,
            &self.budget,
        )
        .map_err(|e| dsp_err(command, e))?;
        finite_out(command, "the resolution (Hz)", w.df, "the rate is too high")?;
        Ok(w)
    }

    /// `tfestimate(In, Out, Dgain, Dphase, nperseg)`: the H1 estimate.
    pub fn tfestimate(
        &mut self,
        input: i64,
        output: i64,
        dgain: i64,
        dphase: i64,
        nperseg: i64,
    ) -> FrameResult<f64> {
        let command = "tfestimate";
        frame_number(command, dgain)?;
        frame_number(command, dphase)?;
        if dgain == dphase {
            return Err(FrameError::Invalid {
                command,
                message: format!("the gain and phase frames are both {dgain}: give two frames"),
            });
        }
        let w = self.two_spectra(command, input, output, nperseg)?;
        let (gain, phase) = dsp::welch::tfestimate(&w).map_err(|e| dsp_err(command, e))?;
        let axis = XAxis::hz(w.df);
        // Check both before storing either.
        for (frame, values) in [(dgain, &gain), (dphase, &phase)] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(FrameError::NotFiniteResult {
                    command,
                    frame: frame as usize,
                    point: i + 1,
                    value: values[i],
                    why: "the input spectrum vanishes there",
                });
            }
        }
        self.put(command, dgain, gain, axis)?;
        self.put(command, dphase, phase, axis)?;
        Ok(w.df)
    }

    /// `coherence(In, Out, D, nperseg)`.
    pub fn coherence(
        &mut self,
        input: i64,
        output: i64,
        dest: i64,
        nperseg: i64,
    ) -> FrameResult<f64> {
        let command = "coherence";
        frame_number(command, dest)?;
        let w = self.two_spectra(command, input, output, nperseg)?;
        let c = dsp::welch::coherence(&w).map_err(|e| dsp_err(command, e))?;
        self.put(command, dest, c, XAxis::hz(w.df))?;
        Ok(w.df)
    }

    /// `decimate(S, D, q)`: every q-th point after a zero-phase FIR.
    pub fn decimate(&mut self, src: i64, dest: i64, q: i64) -> FrameResult<()> {
        let command = "decimate";
        frame_number(command, dest)?;
        let dx = self.sample_step(command, src)?;
        let q = usize::try_from(q).unwrap_or(0);
        let x = self.whole(command, src)?;
        // The output and the filter are estimated, and the filter loop
        // metered, inside `decimate_within`.
        let y =
            dsp::resample::decimate_within(x, q, &self.budget).map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        self.put(command, dest, y, axis.restep(dx * q as f64))
    }

    /// `interp(S, T, D)`: S at the x values of frame T.
    pub fn interp(&mut self, src: i64, at: i64, dest: i64, cubic: bool) -> FrameResult<()> {
        let command = "interp";
        frame_number(command, dest)?;
        let dx = self.sample_step(command, src)?;
        let axis_s = self.axis_of(command, src)?;
        let axis_t = self.axis_of(command, at)?;
        let n_t = self.whole(command, at)?.len();
        let n_s = self.whole(command, src)?.len();
        // The x values and the result (n_t each), the spline's second
        // derivatives and their solve (4·n_s): `dsp::resample` takes no
        // budget, so all are estimated here.
        self.budget
            .check_items::<f64>(
                "the interpolation",
                2 * n_t as u64 + if cubic { 4 * n_s as u64 } else { 0 },
            )
            .map_err(budget_err(command))?;
        let xs: Vec<f64> = self
            .budget
            .collect("the x values", n_t, 1, |i| axis_t.x(i + 1))
            .map_err(budget_err(command))?;
        let kind = if cubic {
            dsp::resample::Interp::Cubic
        } else {
            dsp::resample::Interp::Linear
        };
        let y = dsp::resample::interp_within(
            self.whole(command, src)?,
            axis_s.x(1),
            dx,
            &xs,
            kind,
            &self.budget,
        )
        .map_err(|e| match e {
            DspError::Design(m) | DspError::Argument(m) => FrameError::Invalid {
                command,
                message: format!("frame {at}'s {m} of frame {src}"),
            },
            DspError::Budget(source) => FrameError::Budget { command, source },
        })?;
        self.put(command, dest, y, axis_t)
    }

    /// `finddelay(A, B)`: the lag of B behind A in x units, and r.
    pub fn finddelay(&self, a: i64, b: i64) -> FrameResult<(f64, f64)> {
        let command = "finddelay";
        let dx = self.common_step(command, a, b)?;
        let d = dsp::correlate::finddelay_within(
            self.whole(command, a)?,
            self.whole(command, b)?,
            &self.budget,
        )
        .map_err(|e| dsp_err(command, e))?;
        // Frames may start at different x: B(x) = A(x − lag), so the lag
        // in x is the index lag plus how much later B's first point is.
        let offset = self.axis_of(command, b)?.x(1) - self.axis_of(command, a)?.x(1);
        let why = "the signals or their x axes are too large to correlate";
        Ok((
            finite_out(command, "lag_s", d.lag * dx + offset, why)?,
            finite_out(command, "r", d.r, why)?,
        ))
    }

    /// `xcorr(A, B, D)`: the full cross-correlation, x in lag units.
    pub fn xcorr(&mut self, a: i64, b: i64, dest: i64) -> FrameResult<()> {
        let command = "xcorr";
        frame_number(command, dest)?;
        let dx = self.common_step(command, a, b)?;
        let (va, vb) = (self.whole(command, a)?, self.whole(command, b)?);
        let first_lag = -((va.len() - 1) as f64) * dx;
        let c =
            dsp::correlate::xcorr_within(va, vb, &self.budget).map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, a)?;
        self.put(command, dest, c, XAxis::uniform(first_lag, dx, axis.unit))
    }

    /// `sinefit(S, f_hz)`: offset + amplitude · sin(2π f x + phase).
    pub fn sinefit(&self, src: i64, f_hz: f64) -> FrameResult<(dsp::sine_fit::SineFit, f64)> {
        let command = "sinefit";
        super::finite(command, "the frequency", f_hz)?;
        let dx = self.sample_step(command, src)?;
        let x0 = self.axis_of(command, src)?.x(1);
        let (fit, f) =
            dsp::fit::sinefit_within(self.whole(command, src)?, 1.0 / dx, x0, f_hz, &self.budget)
                .map_err(|e| dsp_err(command, e))?;
        let why = "the fit overflowed (values, rate or x axis too large)";
        for (what, v) in [
            ("offset", fit.offset),
            ("amplitude", fit.amplitude),
            ("phase_deg", fit.phase_rad),
            ("residual_rms", fit.rms_residual),
            ("f_hz", f),
        ] {
            finite_out(command, what, v, why)?;
        }
        Ok((fit, f))
    }

    /// `polyfit(S, degree)`: coefficients, highest power first, x from
    /// the frame's axis.
    pub fn polyfit(&self, src: i64, degree: i64) -> FrameResult<Vec<f64>> {
        let command = "polyfit";
        let y = self.whole(command, src)?;
        let axis = self.axis_of(command, src)?;
        let degree = usize::try_from(degree).map_err(|_| FrameError::Invalid {
            command,
            message: format!("the degree is {degree}: it must be 0 or more"),
        })?;
        let x: Vec<f64> = self
            .budget
            .collect("the x values", y.len(), 1, |i| axis.x(i + 1))
            .map_err(budget_err(command))?;
        let c = dsp::fit::polyfit_within(&x, y, degree, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        for (i, &v) in c.iter().enumerate() {
            finite_out(
                command,
                &format!("coefficient {i}"),
                v,
                "the fit is ill-conditioned",
            )?;
        }
        Ok(c)
    }

    /// `detrend(S, D)`.
    pub fn detrend(&mut self, src: i64, dest: i64) -> FrameResult<()> {
        let command = "detrend";
        frame_number(command, dest)?;
        let y = dsp::fit::detrend_within(self.whole(command, src)?, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        self.put(command, dest, y, axis)
    }

    /// `allan(S, Dadev, Dtau)`.
    pub fn allan(&mut self, src: i64, dadev: i64, dtau: i64) -> FrameResult<usize> {
        let command = "allan";
        frame_number(command, dadev)?;
        frame_number(command, dtau)?;
        if dadev == dtau {
            return Err(FrameError::Invalid {
                command,
                message: format!("the deviation and τ frames are both {dadev}: give two frames"),
            });
        }
        let dx = self.sample_step(command, src)?;
        let a = dsp::allan::allan_within(self.whole(command, src)?, dx, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        let n = a.tau.len();
        let axis = XAxis::uniform(1.0, 1.0, "point");
        self.put(command, dadev, a.adev, axis)?;
        self.put(command, dtau, a.tau, axis)?;
        Ok(n)
    }

    /// `frame(D, values)`, `ramp`, `noise`: a frame made from numbers, on
    /// the current x axis.
    pub fn frame_from(
        &mut self,
        command: &'static str,
        dest: i64,
        values: Vec<f64>,
    ) -> FrameResult<()> {
        let axis = self.x_axis;
        self.put(command, dest, values, axis)
    }

    fn count(command: &'static str, n: i64, max: usize) -> FrameResult<usize> {
        match usize::try_from(n) {
            Ok(n) if (1..=max).contains(&n) => Ok(n),
            _ => Err(FrameError::Invalid {
                command,
                message: format!("the length is {n}: it must lie in 1..={max}"),
            }),
        }
    }

    /// `ramp(D, n)`: 0, 1, …, n − 1.
    pub fn ramp(&mut self, dest: i64, n: i64) -> FrameResult<()> {
        let command = "ramp";
        let n = Self::count(command, n, self.max_values)?;
        let values = self
            .budget
            .collect("the ramp", n, 1, |i| i as f64)
            .map_err(budget_err(command))?;
        self.frame_from(command, dest, values)
    }

    /// `noise(D, n, sigma, seed)`: normal deviates (Box-Muller on ChaCha8).
    pub fn noise(&mut self, dest: i64, n: i64, sigma: f64, seed: i64) -> FrameResult<()> {
        use rand::{Rng, SeedableRng};
        let command = "noise";
        let n = Self::count(command, n, self.max_values)?;
        super::finite(command, "sigma", sigma)?;
        if sigma < 0.0 {
            return Err(FrameError::Invalid {
                command,
                message: format!("sigma is {}: it must not be negative", num(sigma)),
            });
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed as u64);
        let values = self
            .budget
            .collect("the noise", n, 16, |_| {
                let u1: f64 = 1.0 - rng.gen::<f64>();
                let u2: f64 = rng.gen::<f64>();
                sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            })
            .map_err(budget_err(command))?;
        self.frame_from(command, dest, values)
    }

    /// `frlen(F)`: the points frame F holds.
    pub fn frlen(&self, number: i64) -> FrameResult<usize> {
        Ok(self.whole("frlen", number)?.len())
    }

    /// `writenpy(F, file)`: the whole frame as float64 `.npy`.
    pub fn writenpy(&self, number: i64, path: &Path) -> FrameResult<()> {
        let command = "writenpy";
        crate::io::npy::write_within(path, self.whole(command, number)?, &self.budget)
            .map_err(|source| FrameError::Io { command, source })
    }

    /// `readnpy(F, file)`: a one-dimensional `.npy` array into frame F,
    /// whole, on the current x axis.
    pub fn readnpy(&mut self, number: i64, path: &Path) -> FrameResult<usize> {
        let command = "readnpy";
        frame_number(command, number)?;
        let values = crate::io::npy::read_within(path, self.max_values as u64, &self.budget)
            .map_err(|source| FrameError::Io { command, source })?;
        if values.is_empty() {
            return Err(FrameError::Io {
                command,
                source: crate::io::IoError::Empty {
                    path: path.to_path_buf(),
                },
            });
        }
        let n = values.len();
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "'{}' holds {} at index {i} (point {}): NaN and infinities are not values",
                    path.display(),
                    values[i],
                    i + 1
                ),
            });
        }
        self.frame_from(command, number, values)?;
        Ok(n)
    }
}

/// Two steps are the same when they agree to 1e-9 of their size.
pub(crate) fn same_step(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_keep_the_axis_and_spectra_get_hz() {
        let mut ws = Workspace::new();
        ws.put(
            "test",
            1,
            (0..1000).map(|i| (i as f64 * 0.3).sin()).collect(),
            XAxis::uniform(2.0, 0.01, "s"),
        )
        .unwrap();
        ws.butter("butter", 1, 2, 4, dsp::filter::Band::Low(5.0), false)
            .unwrap();
        assert_eq!(ws.frame(2).unwrap().x_axis, XAxis::uniform(2.0, 0.01, "s"));
        let info = ws.welch(1, 3, 256).unwrap();
        assert!((info.resolution_hz - 100.0 / 256.0).abs() < 1e-12);
        assert_eq!(ws.frame(3).unwrap().values.len(), 129);
        assert_eq!(ws.frame(3).unwrap().x_axis.unit, "Hz");
        ws.resample(1, 4, 3.0).unwrap();
        assert_eq!(ws.frame(4).unwrap().values.len(), 30);
        assert!((ws.frame(4).unwrap().x_axis.step() - 1.0 / 3.0).abs() < 1e-12);
        // Different steps are refused, naming both frames.
        let err = ws.finddelay(1, 4).unwrap_err().to_string();
        assert!(
            err.contains("frames 1 and 4") && err.contains("0.01"),
            "{err}"
        );
        // A failing command leaves the destination alone.
        assert!(ws
            .butter("butter", 1, 2, 4, dsp::filter::Band::Low(80.0), false)
            .is_err());
        assert_eq!(ws.frame(2).unwrap().written_by, "butter");
        assert!(ws.moving("movmean", 1, 5, 0).is_err());
        assert!(ws.frame(5).is_none());
    }
}
