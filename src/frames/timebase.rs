//! Time bases from outside the rig: CSV logs read as they come (a separator
//! of their own, time stamps in ms or ISO 8601, jitter and dropped samples
//! put on a uniform grid), the x axis an interpolation's targets give its
//! result (`targets_axis`, for `interp_xy` in `spectra.rs`), and `resample`
//! to any rate.
//!
//! Rules (for users in `docs/commands.md`): these readers and commands work
//! on whole frames, as `sigproc.rs`'s do; a timed read stores every frame it
//! was given or none (the memory for all is checked first); what a command
//! did that is not an error (the grid a log was put on, its jitter and gaps,
//! a resampling at an exact ratio) is queued with [`Workspace::notice`] for
//! the script layer to print on stderr.

use super::{frame_number, FrameError, FrameResult, Workspace, XAxis};
use crate::dsp::{self, resample::short, DspError};
use crate::io::csv::{CellKind, CsvColumn, CsvFormat};
use std::path::Path;

/// The unit of a CSV time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeUnit {
    #[default]
    S,
    Ms,
    Us,
    Ns,
    /// ISO 8601 date-times (`2026-03-01T12:00:00.005Z`): seconds since
    /// 1970-01-01T00:00:00Z, UTC when no zone is given.
    Iso,
}

impl TimeUnit {
    /// The unit named by `s`, `ms`, `us` (or `µs`), `ns` or `iso`.
    pub fn parse(text: &str) -> Option<TimeUnit> {
        match text {
            "s" => Some(TimeUnit::S),
            "ms" => Some(TimeUnit::Ms),
            "us" | "µs" | "μs" => Some(TimeUnit::Us),
            "ns" => Some(TimeUnit::Ns),
            "iso" => Some(TimeUnit::Iso),
            _ => None,
        }
    }

    fn seconds(self) -> f64 {
        match self {
            TimeUnit::S | TimeUnit::Iso => 1.0,
            TimeUnit::Ms => 1e-3,
            TimeUnit::Us => 1e-6,
            TimeUnit::Ns => 1e-9,
        }
    }
}

/// `readcsv`'s options (its map argument).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CsvReadOptions {
    /// Separator and decimal sign.
    pub format: CsvFormat,
    /// The time column's unit.
    pub time_unit: TimeUnit,
    /// Put the stamps on a uniform grid of this rate (Hz) by linear
    /// interpolation.
    pub rate_hz: Option<f64>,
    /// With `rate_hz`: the longest interval between two stamps allowed, in
    /// seconds (default three grid steps).
    pub max_gap_s: Option<f64>,
    /// Without a time column: place the values over the point range, as
    /// `readi2` does, instead of reading the whole column.
    pub range: bool,
}

/// What `resample` did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResampleInfo {
    /// `"polyphase"`, `"sinc"` or `"copy"`.
    pub method: &'static str,
    /// The polyphase factors (0 for the other methods).
    pub up: u64,
    pub down: u64,
    /// The rate the new frame has, 1 / its step.
    pub rate_hz: f64,
    /// (rate_hz − the rate asked) / the rate asked; below 1e-9.
    pub rate_error: f64,
}

fn dsp_err(command: &'static str, e: DspError) -> FrameError {
    match e {
        DspError::Design(message) | DspError::Argument(message) => {
            FrameError::Invalid { command, message }
        }
        DspError::Budget(source) => FrameError::Budget { command, source },
    }
}

/// A duration for a message: in ms below a second.
fn secs(v: f64) -> String {
    if v.abs() < 1.0 && v != 0.0 {
        format!("{} ms", short(v * 1e3))
    } else {
        format!("{} s", short(v))
    }
}

impl Workspace {
    /// Checks the frame-memory limit for replacing each of `dests` (distinct)
    /// by `len` values, before any is written.
    fn check_replace(&self, command: &'static str, dests: &[usize], len: usize) -> FrameResult<()> {
        let held: usize = self.frames.iter().flatten().map(|f| f.values.len()).sum();
        let old: usize = dests
            .iter()
            .map(|&d| self.frames[d].as_ref().map_or(0, |f| f.values.len()))
            .sum();
        let needed = (held - old).saturating_add(len.saturating_mul(dests.len()));
        if needed > self.max_values {
            return Err(FrameError::MemoryLimit {
                command,
                frame: *dests.last().expect("one"),
                needed,
                limit: self.max_values,
            });
        }
        Ok(())
    }

    /// `readcsv(F, file, column[, time_column][, options])`, and with arrays
    /// of frames and columns: reads the columns of one CSV file, each into
    /// its frame, whole. With a time column the frames' x axis comes from
    /// it: steady stamps give the axis directly; with `rate_hz` irregular
    /// stamps are put on a uniform grid from the first stamp to the last by
    /// linear interpolation, and the largest jitter and every gap are
    /// reported. Without one the frames take the current x axis (or, with
    /// `range`, are placed over the point range as by `readi2`). Returns
    /// the points each frame holds.
    pub fn readcsv_with(
        &mut self,
        frames: &[i64],
        path: &Path,
        columns: &[CsvColumn],
        time: Option<&CsvColumn>,
        options: &CsvReadOptions,
    ) -> FrameResult<usize> {
        let command = "readcsv";
        let invalid = |message: String| FrameError::Invalid { command, message };
        if frames.is_empty() || frames.len() != columns.len() {
            return Err(invalid(format!(
                "{} frames for {} columns: give one frame per column",
                frames.len(),
                columns.len()
            )));
        }
        let mut dests = Vec::with_capacity(frames.len());
        for &f in frames {
            let n = frame_number(command, f)?;
            if dests.contains(&n) {
                return Err(invalid(format!("frame {n} is given twice")));
            }
            dests.push(n);
        }
        if time.is_none()
            && (options.rate_hz.is_some()
                || options.max_gap_s.is_some()
                || options.time_unit != TimeUnit::S)
        {
            return Err(invalid(
                "the options rate, max_gap and time_unit need a time column: \
                 readcsv(F, file, column, time_column, options)"
                    .into(),
            ));
        }
        if time.is_some() && options.range {
            return Err(invalid(
                "range places values over the point range, which a time column does not \
                 follow: give one or the other"
                    .into(),
            ));
        }
        if options.max_gap_s.is_some() && options.rate_hz.is_none() {
            return Err(invalid(
                "max_gap needs rate: without it the stamps must be steady".into(),
            ));
        }
        let mut wanted: Vec<(CsvColumn, CellKind)> = columns
            .iter()
            .map(|c| (c.clone(), CellKind::Number))
            .collect();
        if let Some(t) = time {
            let kind = if options.time_unit == TimeUnit::Iso {
                CellKind::IsoTime
            } else {
                CellKind::Number
            };
            wanted.push((t.clone(), kind));
        }
        let budget = self.budget;
        let data = crate::io::csv::read_columns_capped(
            path,
            &wanted,
            options.format,
            self.max_text_bytes(),
            &budget,
        )
        .map_err(|source| FrameError::Io { command, source })?;
        let mut values = data.columns;
        let Some(time) = time else {
            if options.range {
                let mut n = 0;
                for (&f, v) in frames.iter().zip(&values) {
                    n = self.place(command, f, v)?;
                }
                let held = values[0].len();
                self.note_cut(command, path, n, held);
                return Ok(n);
            }
            let len = values[0].len();
            self.check_replace(command, &dests, len)?;
            let axis = self.x_axis;
            for (&f, v) in frames.iter().zip(values) {
                self.put(command, f, v, axis)?;
            }
            return Ok(len);
        };
        let unit = options.time_unit.seconds();
        let mut t = values.pop().expect("the time column");
        for v in &mut t {
            *v *= unit;
        }
        let lines = &data.lines;
        let name = crate::io::shown(path);
        let n = t.len();
        if n < 2 {
            return Err(invalid(format!(
                "'{name}': the time column {time} needs at least 2 rows to give a rate"
            )));
        }
        if let Some(i) = (1..n).find(|&i| t[i] <= t[i - 1]) {
            return Err(invalid(format!(
                "'{name}', line {}: the time column {time} goes from {} to {}: time stamps \
                 must increase",
                lines[i],
                secs(t[i - 1]),
                secs(t[i])
            )));
        }
        let t0 = t[0];
        let origin = data.time_origin;
        let (axis, len, stored) = match options.rate_hz {
            None => {
                let dt = (t[n - 1] - t0) / (n - 1) as f64;
                // Interval by interval against the first (so the line named
                // is the first that breaks the rhythm), then against the
                // mean grid (a slow drift).
                let dt0 = t[1] - t0;
                let hint = "give readcsv the option rate (Hz), as \
                            readcsv(F, file, column, time_column, #{rate: 200.0}), to put the \
                            stamps on a uniform grid";
                if let Some(i) = (2..n).find(|&i| ((t[i] - t[i - 1]) - dt0).abs() > 0.01 * dt0) {
                    return Err(invalid(format!(
                        "'{name}', line {}: the time column {time} is not at a steady rate: the \
                         interval from the line before is {}, where the first interval (line {} \
                         to line {}) is {}; {hint}",
                        lines[i],
                        secs(t[i] - t[i - 1]),
                        lines[0],
                        lines[1],
                        secs(dt0)
                    )));
                }
                if let Some(i) = (0..n).find(|&i| (t[i] - (t0 + i as f64 * dt)).abs() > 0.01 * dt) {
                    return Err(invalid(format!(
                        "'{name}', line {}: the time column {time} drifts from a steady rate: \
                         t = {}, where the mean interval {} puts {}; {hint}",
                        lines[i],
                        secs(t[i]),
                        secs(dt),
                        secs(t0 + i as f64 * dt)
                    )));
                }
                self.check_replace(command, &dests, n)?;
                (XAxis::uniform(origin + t0, dt, "s"), n, values)
            }
            Some(rate) => {
                if !(rate.is_finite() && rate > 0.0) {
                    return Err(invalid(format!(
                        "the rate is {} Hz: it must be positive",
                        short(rate)
                    )));
                }
                let dt = 1.0 / rate;
                let max_gap = options.max_gap_s.unwrap_or(3.0 * dt);
                if !(max_gap.is_finite() && max_gap > 0.0) {
                    return Err(invalid(format!(
                        "max_gap is {} s: it must be a positive number of seconds",
                        short(max_gap)
                    )));
                }
                let mut gaps = Vec::new();
                for i in 1..n {
                    let interval = t[i] - t[i - 1];
                    if interval > max_gap {
                        return Err(invalid(format!(
                            "'{name}', line {}: a gap of {} since the stamp before (line {}), \
                             longer than max_gap = {}",
                            lines[i],
                            secs(interval),
                            lines[i - 1],
                            secs(max_gap)
                        )));
                    }
                    if interval > 1.5 * dt {
                        gaps.push(i);
                    }
                }
                let (mut jitter, mut jitter_at) = (0.0f64, 0);
                for (i, &ti) in t.iter().enumerate() {
                    let k = ((ti - t0) / dt).round();
                    let off = (ti - t0 - k * dt).abs();
                    if off > jitter {
                        (jitter, jitter_at) = (off, i);
                    }
                }
                let span = (t[n - 1] - t0) / dt;
                let len = (span + 1e-9).floor() as usize + 1;
                budget
                    .check_bytes(
                        "the gridded columns",
                        (len as u64)
                            .saturating_mul(8)
                            .saturating_mul(values.len() as u64),
                    )
                    .map_err(|source| FrameError::Budget { command, source })?;
                self.check_replace(command, &dests, len)?;
                let mut gridded = Vec::with_capacity(values.len());
                for v in &values {
                    let mut out = Vec::with_capacity(len);
                    let mut i = 0;
                    for j in 0..len {
                        if j % 4096 == 4095 {
                            budget
                                .check_time()
                                .map_err(|source| FrameError::Budget { command, source })?;
                        }
                        let tg = t0 + j as f64 * dt;
                        while i + 2 < n && t[i + 1] <= tg {
                            i += 1;
                        }
                        let w = ((tg - t[i]) / (t[i + 1] - t[i])).clamp(0.0, 1.0);
                        out.push(v[i] + w * (v[i + 1] - v[i]));
                    }
                    gridded.push(out);
                }
                let mut note = format!(
                    "readcsv: '{name}': {n} stamps from t = {} to {} put on a {} Hz grid of {len} \
                     points by linear interpolation; largest jitter {} (line {})",
                    secs(origin + t0),
                    secs(origin + t[n - 1]),
                    short(rate),
                    secs(jitter),
                    lines[jitter_at]
                );
                const SHOWN: usize = 50;
                if gaps.is_empty() {
                    note.push_str("; no gaps");
                } else {
                    note.push_str(&format!("; {} gap(s):", gaps.len()));
                    for &i in gaps.iter().take(SHOWN) {
                        let interval = t[i] - t[i - 1];
                        note.push_str(&format!(
                            " {} before line {} ({} sample(s) missing),",
                            secs(interval),
                            lines[i],
                            ((interval / dt).round() as i64 - 1).max(1)
                        ));
                    }
                    note.pop();
                    if gaps.len() > SHOWN {
                        note.push_str(&format!(" and {} more", gaps.len() - SHOWN));
                    }
                }
                self.notice(note);
                (XAxis::uniform(origin + t0, dt, "s"), len, gridded)
            }
        };
        for (&f, v) in frames.iter().zip(stored) {
            self.put(command, f, v, axis)?;
        }
        Ok(len)
    }

    /// The x axis of values interpolated at frame `at`'s targets: evenly
    /// spaced targets (within 1e-9 of a step) are the axis, in seconds;
    /// otherwise the result keeps `at`'s own axis.
    pub(super) fn targets_axis(
        &self,
        command: &'static str,
        at: i64,
        targets: &[f64],
    ) -> FrameResult<XAxis> {
        let m = targets.len();
        let step = if m >= 2 {
            (targets[m - 1] - targets[0]) / (m - 1) as f64
        } else {
            0.0
        };
        let even = m >= 2
            && step > 0.0
            && targets
                .iter()
                .enumerate()
                .all(|(i, &v)| (v - (targets[0] + i as f64 * step)).abs() <= 1e-9 * step);
        if even {
            Ok(XAxis::uniform(targets[0], step, "s"))
        } else {
            self.axis_of(command, at)
        }
    }

    /// `resample(S, D, rate_hz)`: S at a new rate, anti-aliased: polyphase
    /// when the ratio of rates is `up / down` to 1e-9 with both at most
    /// 10 000, else a windowed sinc at the exact ratio (said on stderr).
    pub fn resample(&mut self, src: i64, dest: i64, rate_hz: f64) -> FrameResult<ResampleInfo> {
        self.resample_opts(
            src,
            dest,
            rate_hz,
            None,
            dsp::decimate::Background::Constant,
        )
    }

    /// `resample(S, D, rate, #{window, padtype})`: as [`Workspace::resample`]
    /// with `resample_poly`'s anti-alias window and padtype.
    pub fn resample_opts(
        &mut self,
        src: i64,
        dest: i64,
        rate_hz: f64,
        window: Option<dsp::fir::Window>,
        background: dsp::decimate::Background,
    ) -> FrameResult<ResampleInfo> {
        let command = "resample";
        let dest_n = frame_number(command, dest)?;
        super::finite(command, "the rate", rate_hz)?;
        let dx = self.sample_step(command, src)?;
        let invalid = |message: String| FrameError::Invalid { command, message };
        if rate_hz <= 0.0 {
            return Err(invalid(format!(
                "the rate is {} Hz: it must be positive",
                short(rate_hz)
            )));
        }
        let ratio = rate_hz * dx;
        let len = self.whole(command, src)?.len();
        let n_out = (len as f64 * ratio).ceil();
        if !(ratio.is_finite() && ratio > 0.0) || (n_out < 2.0 && len >= 2) {
            return Err(invalid(format!(
                "{} Hz would leave {} of frame {src}'s {len} points at {} Hz: the new rate must \
                 keep at least 2",
                short(rate_hz),
                if n_out.is_finite() {
                    short(n_out.max(0.0))
                } else {
                    "none".into()
                },
                short(1.0 / dx)
            )));
        }
        // The memory ceiling and the frame-memory limit, before anything is
        // computed (1e10 points would be 80 GB).
        self.budget
            .check_bytes(
                "the resampled signal",
                (n_out * 8.0).min(u64::MAX as f64) as u64,
            )
            .map_err(|source| FrameError::Budget { command, source })?;
        let old = self.frames[dest_n].as_ref().map_or(0, |f| f.values.len());
        let held: usize = self.frames.iter().flatten().map(|f| f.values.len()).sum();
        if (held - old) as f64 + n_out > self.max_values as f64 {
            return Err(FrameError::MemoryLimit {
                command,
                frame: dest_n,
                needed: ((held - old) as f64 + n_out).min(usize::MAX as f64) as usize,
                limit: self.max_values,
            });
        }
        let r = dsp::decimate::resample_to_opts(
            self.whole(command, src)?,
            ratio,
            window,
            background,
            &self.budget,
        )
        .map_err(|e| dsp_err(command, e))?;
        let step = dx / r.ratio;
        let (method, up, down) = match r.method {
            dsp::resample::Method::Copy => ("copy", 1, 1),
            dsp::resample::Method::Polyphase { up, down } => ("polyphase", up, down),
            dsp::resample::Method::Sinc => ("sinc", 0, 0),
        };
        if method == "sinc" {
            self.notice(format!(
                "resample: {} Hz over frame {src}'s {} Hz (ratio {}) is no ratio p/q of whole \
                 numbers up to {} within 1e-9; resampled at the exact ratio by a windowed sinc \
                 (Kaiser β = 5, the polyphase filter's own)",
                short(rate_hz),
                short(1.0 / dx),
                short(ratio),
                dsp::resample::MAX_FACTOR
            ));
        }
        let axis = self.axis_of(command, src)?;
        self.put(command, dest, r.values, axis.restep(step))?;
        Ok(ResampleInfo {
            method,
            up,
            down,
            rate_hz: 1.0 / step,
            rate_error: (1.0 / step - rate_hz) / rate_hz,
        })
    }
}
