//! The spectra, correlation, smoothing and interpolation commands with the
//! peers' options (issue 23): `welch`, `periodogram`, `csd`, `tfestimate`,
//! `coherence`, `xcorr`, `finddelay`, `detrend`, `movmean`, `movmedian`,
//! `interp`, `interp_xy`. Rules as `sigproc.rs`'s: whole frames, each
//! frame's own axis, results checked finite before anything is stored (a
//! failing command leaves every destination as it was), the `dsp`
//! functions run within the workspace's budget.

use super::sigproc::{finite_out, WelchInfo};
use super::{frame_number, FrameError, FrameResult, Workspace, XAxis};
use crate::dsp::interp1d::{Kind, Outside};
use crate::dsp::lags::{Mode, Normalize};
use crate::dsp::periodogram::SpectralOptions;
use crate::dsp::smooth::{Endpoints, Trend};
use crate::dsp::{self, DspError};

fn dsp_err(command: &'static str, e: DspError) -> FrameError {
    match e {
        DspError::Design(message) | DspError::Argument(message) => {
            FrameError::Invalid { command, message }
        }
        DspError::Budget(source) => FrameError::Budget { command, source },
    }
}

fn budget_err(command: &'static str) -> impl Fn(crate::budget::BudgetError) -> FrameError {
    move |source| FrameError::Budget { command, source }
}

/// `finddelay`'s options (MATLAB's integer answer when `integer` and not
/// `demean`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DelayOptions {
    pub maxlag: Option<usize>,
    /// The largest |correlation|'s whole lag, MATLAB's tie rule; else the
    /// largest correlation refined below a sample.
    pub integer: bool,
    pub demean: bool,
}

/// What `finddelay` returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delay {
    /// In x units, the frames' first x values counted.
    pub lag_s: f64,
    /// In samples (a whole number with `integer`).
    pub lag: f64,
    pub r: f64,
}

impl Workspace {
    /// Stores `values` into each frame after checking all are finite, so a
    /// failure stores none.
    fn put_all(
        &mut self,
        command: &'static str,
        frames: &[(i64, Vec<f64>)],
        axis: XAxis,
        why: &'static str,
    ) -> FrameResult<()> {
        for (i, (f, _)) in frames.iter().enumerate() {
            frame_number(command, *f)?;
            if frames[..i].iter().any(|(g, _)| g == f) {
                return Err(FrameError::Invalid {
                    command,
                    message: format!("the destination frames are both {f}: give two frames"),
                });
            }
        }
        for (f, values) in frames {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(FrameError::NotFiniteResult {
                    command,
                    frame: *f as usize,
                    point: i + 1,
                    value: values[i],
                    why,
                });
            }
        }
        for (f, values) in frames {
            self.put(command, *f, values.clone(), axis)?;
        }
        Ok(())
    }

    fn spectra_of(
        &self,
        command: &'static str,
        a: i64,
        b: Option<i64>,
        o: &SpectralOptions,
    ) -> FrameResult<dsp::welch::Welch> {
        let dx = match b {
            Some(b) => self.common_step(command, a, b)?,
            None => self.sample_step(command, a)?,
        };
        let x = self.whole(command, a)?;
        let y = match b {
            Some(b) => {
                let y = self.whole(command, b)?;
                if x.len() != y.len() {
                    return Err(FrameError::Invalid {
                        command,
                        message: format!(
                            "frames {a} and {b} hold {} and {} points: they must be as long",
                            x.len(),
                            y.len()
                        ),
                    });
                }
                Some(y)
            }
            None => None,
        };
        let w = dsp::periodogram::spectra_within(x, y, 1.0 / dx, o, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        finite_out(command, "the resolution (Hz)", w.df, "the rate is too high")?;
        Ok(w)
    }

    /// `welch(S, D, #{…})` and `periodogram(S, D, #{…})`: the PSD (or
    /// power spectrum) into D, x in Hz from 0.
    pub fn welch_with(
        &mut self,
        command: &'static str,
        src: i64,
        dest: i64,
        o: &SpectralOptions,
    ) -> FrameResult<WelchInfo> {
        frame_number(command, dest)?;
        let o = if command == "periodogram" {
            let len = self.whole(command, src)?.len();
            dsp::periodogram::periodogram_options(len, o.clone())
        } else {
            o.clone()
        };
        let w = self.spectra_of(command, src, None, &o)?;
        let info = WelchInfo::of(command, &w)?;
        let why = "the spectrum overflowed (values or rate too large)";
        self.put_all(command, &[(dest, w.pxx)], XAxis::hz(w.df), why)?;
        Ok(info)
    }

    /// `csd(A, B, Dre, Dim, #{…})`: the cross spectral density conj(A)·B,
    /// real and imaginary parts, x in Hz. Returns the resolution (Hz).
    pub fn csd(
        &mut self,
        a: i64,
        b: i64,
        dre: i64,
        dim: i64,
        o: &SpectralOptions,
    ) -> FrameResult<f64> {
        let command = "csd";
        frame_number(command, dre)?;
        frame_number(command, dim)?;
        let w = self.spectra_of(command, a, Some(b), o)?;
        let re = w.pxy.iter().map(|c| c.re).collect();
        let im = w.pxy.iter().map(|c| c.im).collect();
        self.put_all(
            command,
            &[(dre, re), (dim, im)],
            XAxis::hz(w.df),
            "the spectrum overflowed (values or rate too large)",
        )?;
        Ok(w.df)
    }

    /// `tfestimate(In, Out, Dgain, Dphase, nperseg | #{…})`.
    pub fn tfestimate_with(
        &mut self,
        input: i64,
        output: i64,
        dgain: i64,
        dphase: i64,
        o: &SpectralOptions,
    ) -> FrameResult<f64> {
        let command = "tfestimate";
        frame_number(command, dgain)?;
        frame_number(command, dphase)?;
        let w = self.spectra_of(command, input, Some(output), o)?;
        let (gain, phase) = dsp::welch::tfestimate(&w).map_err(|e| dsp_err(command, e))?;
        self.put_all(
            command,
            &[(dgain, gain), (dphase, phase)],
            XAxis::hz(w.df),
            "the input spectrum vanishes there",
        )?;
        Ok(w.df)
    }

    /// `coherence(In, Out, D, nperseg | #{…})`.
    pub fn coherence_with(
        &mut self,
        input: i64,
        output: i64,
        dest: i64,
        o: &SpectralOptions,
    ) -> FrameResult<f64> {
        let command = "coherence";
        frame_number(command, dest)?;
        let w = self.spectra_of(command, input, Some(output), o)?;
        let c = dsp::welch::coherence(&w).map_err(|e| dsp_err(command, e))?;
        self.put_all(
            command,
            &[(dest, c)],
            XAxis::hz(w.df),
            "the spectra overflowed",
        )?;
        Ok(w.df)
    }

    /// `xcorr(A, B, D, #{mode, normalize, maxlag})`: x in lag units.
    pub fn xcorr_with(
        &mut self,
        a: i64,
        b: i64,
        dest: i64,
        mode: Mode,
        normalize: Normalize,
        maxlag: Option<usize>,
    ) -> FrameResult<()> {
        let command = "xcorr";
        frame_number(command, dest)?;
        let dx = self.common_step(command, a, b)?;
        let (va, vb) = (self.whole(command, a)?, self.whole(command, b)?);
        let c = dsp::lags::xcorr_with(va, vb, mode, normalize, maxlag, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        let unit = self.axis_of(command, a)?.unit;
        let first = finite_out(
            command,
            "the first lag",
            c.first_lag as f64 * dx,
            "the x step is too large",
        )?;
        self.put_all(
            command,
            &[(dest, c.values)],
            XAxis::uniform(first, dx, unit),
            "the correlation overflowed (values too large)",
        )
    }

    /// `finddelay(A, B, #{maxlag, integer, demean})`.
    pub fn finddelay_with(&self, a: i64, b: i64, o: DelayOptions) -> FrameResult<Delay> {
        let command = "finddelay";
        let dx = self.common_step(command, a, b)?;
        let (va, vb) = (self.whole(command, a)?, self.whole(command, b)?);
        let (lag, r) = if o.integer {
            let (lag, r) = dsp::lags::finddelay_integer(va, vb, o.maxlag, o.demean, &self.budget)
                .map_err(|e| dsp_err(command, e))?;
            (lag as f64, r)
        } else {
            if !o.demean {
                return Err(FrameError::Invalid {
                    command,
                    message: "the sub-sample refinement works on mean-removed signals: give \
                              demean: false with integer: true (MATLAB's finddelay)"
                        .into(),
                });
            }
            if o.maxlag.is_some() {
                return Err(FrameError::Invalid {
                    command,
                    message: "maxlag needs integer: true (MATLAB's finddelay)".into(),
                });
            }
            let d = dsp::correlate::finddelay_within(va, vb, &self.budget)
                .map_err(|e| dsp_err(command, e))?;
            (d.lag, d.r)
        };
        // B(x) = A(x − lag): the lag in x is the index lag plus how much
        // later B's first point is.
        let offset = self.axis_of(command, b)?.x(1) - self.axis_of(command, a)?.x(1);
        let why = "the signals or their x axes are too large to correlate";
        Ok(Delay {
            lag_s: finite_out(command, "lag_s", lag * dx + offset, why)?,
            lag: finite_out(command, "lag", lag, why)?,
            r: finite_out(command, "r", r, why)?,
        })
    }

    /// `detrend(S, D, #{type, bp})`.
    pub fn detrend_with(
        &mut self,
        src: i64,
        dest: i64,
        trend: Trend,
        bp: &[usize],
    ) -> FrameResult<()> {
        let command = "detrend";
        frame_number(command, dest)?;
        let y = dsp::smooth::detrend_within(self.whole(command, src)?, trend, bp, &self.budget)
            .map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        self.put_all(command, &[(dest, y)], axis, "the values overflowed")
    }

    /// `movmean`/`movmedian(S, D, n | [kb, kf], #{endpoints})`. With
    /// "discard" D starts at S's point kb + 1.
    pub fn moving_with(
        &mut self,
        command: &'static str,
        src: i64,
        dest: i64,
        kb: usize,
        kf: usize,
        endpoints: Endpoints,
    ) -> FrameResult<()> {
        frame_number(command, dest)?;
        let x = self.whole(command, src)?;
        let y =
            dsp::smooth::moving_within(x, kb, kf, endpoints, command == "movmedian", &self.budget)
                .map_err(|e| dsp_err(command, e))?;
        let axis = self.axis_of(command, src)?;
        let axis = if endpoints == Endpoints::Discard {
            XAxis::uniform(axis.x(kb + 1), axis.step(), axis.unit)
        } else {
            axis
        };
        self.put_all(command, &[(dest, y)], axis, "the values overflowed")
    }

    /// `interp(S, T, D[, kind | #{…}])`: S (knots on its own even axis) at
    /// the x values of T's axis.
    pub fn interp_with(
        &mut self,
        src: i64,
        at: i64,
        dest: i64,
        kind: Kind,
        outside: Outside,
    ) -> FrameResult<()> {
        let command = "interp";
        frame_number(command, dest)?;
        let dx = self.sample_step(command, src)?;
        let axis_s = self.axis_of(command, src)?;
        let axis_t = self.axis_of(command, at)?;
        let n_t = self.whole(command, at)?.len();
        let n_s = self.whole(command, src)?.len();
        self.budget
            .check_items::<f64>("the interpolation", n_t as u64 + n_s as u64)
            .map_err(budget_err(command))?;
        let xs: Vec<f64> = self
            .budget
            .collect("the knots", n_s, 1, |i| axis_s.x(i + 1))
            .map_err(budget_err(command))?;
        let targets: Vec<f64> = self
            .budget
            .collect("the x values", n_t, 1, |i| axis_t.x(i + 1))
            .map_err(budget_err(command))?;
        if let Some(i) = xs.iter().chain(&targets).position(|v| !v.is_finite()) {
            let (f, p) = if i < n_s { (src, i) } else { (at, i - n_s) };
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "frame {f}'s x axis overflows at point {}: label it again with setscale",
                    p + 1
                ),
            });
        }
        let y = dsp::interp1d::interp1d_within(
            &xs,
            self.whole(command, src)?,
            &targets,
            kind,
            outside,
            Some((axis_s.x(1), dx)),
            &self.budget,
        )
        .map_err(|e| match e {
            DspError::Design(m) | DspError::Argument(m) => FrameError::Invalid {
                command,
                message: format!(
                    "frame {at}'s {} (frame {src})",
                    m.replace("the knots' x range", "the source's x range")
                ),
            },
            DspError::Budget(source) => FrameError::Budget { command, source },
        })?;
        self.put_all(command, &[(dest, y)], axis_t, "the spline overflowed")
    }

    /// `interp_xy(X, Y, T, D)`: the curve through the knots (x from frame
    /// X's values, y from Y's), linearly interpolated at the x values held
    /// in frame T, into D; a target outside the knots is an error. D's x
    /// axis is the targets' when they are evenly spaced (point 1 at T's
    /// first value, in seconds), else T's own. The script's form without
    /// options.
    pub fn interp_xy(&mut self, x: i64, y: i64, at: i64, dest: i64) -> FrameResult<()> {
        self.interp_xy_with(x, y, at, dest, Kind::Linear, Outside::default())
    }

    /// `interp_xy(X, Y, T, D[, #{…}])`: through irregular knots, of any
    /// kind, with `interp1d`'s fill or extrapolation outside them.
    pub fn interp_xy_with(
        &mut self,
        x: i64,
        y: i64,
        at: i64,
        dest: i64,
        kind: Kind,
        outside: Outside,
    ) -> FrameResult<()> {
        let command = "interp_xy";
        frame_number(command, dest)?;
        let xs = self.whole(command, x)?;
        let ys = self.whole(command, y)?;
        let targets = self.whole(command, at)?;
        if xs.len() != ys.len() {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "frames {x} and {y} hold {} and {} points: each knot needs an x and a value",
                    xs.len(),
                    ys.len()
                ),
            });
        }
        let out =
            dsp::interp1d::interp1d_within(xs, ys, targets, kind, outside, None, &self.budget)
                .map_err(|e| match e {
                    DspError::Design(m) | DspError::Argument(m) => FrameError::Invalid {
                        command,
                        message: format!("frame {at}'s {m} (frames {x}, {y})"),
                    },
                    DspError::Budget(source) => FrameError::Budget { command, source },
                })?;
        let axis = self.targets_axis(command, at, targets)?;
        self.put_all(command, &[(dest, out)], axis, "the spline overflowed")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knots() -> Workspace {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, vec![0.0, 1.0, 3.0]).unwrap();
        ws.set_frame("test", 2, vec![0.0, 2.0, 6.0]).unwrap();
        ws
    }

    /// The form without options is the linear kind: y = 2x through the
    /// knots (0, 0), (1, 2), (3, 6), evenly spaced targets give the axis.
    #[test]
    fn interp_xy_without_options_is_the_linear_kind() {
        let mut ws = knots();
        ws.set_frame("test", 3, vec![0.5, 1.5, 2.5]).unwrap();
        ws.interp_xy(1, 2, 3, 9).unwrap();
        let got = ws.frame(9).unwrap();
        assert_eq!(got.values, [1.0, 3.0, 5.0]);
        assert!(got.x_axis.same_as(&XAxis::uniform(0.5, 1.0, "s")));
        let mut with = knots();
        with.set_frame("test", 3, vec![0.5, 1.5, 2.5]).unwrap();
        with.interp_xy_with(1, 2, 3, 9, Kind::Linear, Outside::default())
            .unwrap();
        assert_eq!(with.frame(9).unwrap().values, got.values);
        // A target past the last knot is refused, and D is left alone.
        ws.set_frame("test", 4, vec![4.0]).unwrap();
        let e = ws.interp_xy(1, 2, 4, 9).unwrap_err().to_string();
        assert!(e.starts_with("interp_xy: frame 4's"), "{e}");
        assert_eq!(ws.frame(9).unwrap().values, [1.0, 3.0, 5.0]);
    }
}
