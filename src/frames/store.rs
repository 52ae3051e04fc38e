//! How a command's result reaches a frame: sources checked, the memory
//! limit and finite values checked before anything is replaced, reused
//! buffers swapped in, and the point-by-point maps of one or two frames.

use super::error::{all_finite, frame_number, not_finite, FrameError, FrameResult};
use super::{Frame, Workspace};

impl Workspace {
    /// Checks a frame number and that the frame exists and covers the range.
    pub(super) fn source(&self, command: &'static str, number: i64) -> FrameResult<usize> {
        let n = frame_number(command, number)?;
        let frame = self.frames[n]
            .as_ref()
            .ok_or(FrameError::NeverWritten { command, frame: n })?;
        if frame.values.len() < self.range.last {
            return Err(FrameError::PastEnd {
                command,
                frame: n,
                range: self.range,
                len: frame.values.len(),
            });
        }
        Ok(n)
    }

    pub(super) fn check_memory(
        &self,
        command: &'static str,
        frame: usize,
        new_len: usize,
        old_len: usize,
    ) -> FrameResult<()> {
        let held: usize = self.frames.iter().flatten().map(|f| f.values.len()).sum();
        let needed = held - old_len + new_len;
        if needed > self.max_values {
            return Err(FrameError::MemoryLimit {
                command,
                frame,
                needed,
                limit: self.max_values,
            });
        }
        Ok(())
    }

    /// Writes `result` (one value per point of the range) into frame `dest`,
    /// after checking every value is finite. The frame keeps its other
    /// points; a new or short frame is extended with zeros.
    /// A new destination takes the x axis of `src`, the command's first
    /// source.
    pub(super) fn store(
        &mut self,
        command: &'static str,
        src: i64,
        dest: usize,
        result: &[f64],
        why: &'static str,
    ) -> FrameResult<()> {
        debug_assert_eq!(result.len(), self.range.len());
        self.check_finite(command, dest, result, why)?;
        let range = self.range;
        self.make_room(command, src, dest)?;
        let frame = self.frames[dest].as_mut().expect("made");
        frame.values[range.indices()].copy_from_slice(result);
        frame.written_by = command;
        frame.unit = None;
        Ok(())
    }

    /// Fails naming the first point of `result` that is not finite.
    pub(super) fn check_finite(
        &self,
        command: &'static str,
        dest: usize,
        result: &[f64],
        why: &'static str,
    ) -> FrameResult<()> {
        if all_finite(result) {
            return Ok(());
        }
        let i = result
            .iter()
            .position(|v| !v.is_finite())
            .expect("one is not");
        Err(FrameError::NotFiniteResult {
            command,
            frame: dest,
            point: self.range.first + i,
            value: result[i],
            why,
        })
    }

    /// Makes frame `dest` exist and reach the end of the range (a new frame
    /// takes the x axis of `src`), checking the frame-memory limit.
    pub(super) fn make_room(
        &mut self,
        command: &'static str,
        src: i64,
        dest: usize,
    ) -> FrameResult<()> {
        let range = self.range;
        let old_len = self.frames[dest].as_ref().map_or(0, |f| f.values.len());
        if old_len < range.last {
            self.check_memory(command, dest, range.last, old_len)?;
        }
        let x_axis = self
            .frame(src.max(0) as usize)
            .map_or(self.x_axis, |f| f.x_axis);
        let frame = self.frames[dest].get_or_insert_with(|| Frame {
            values: Vec::new(),
            x_axis,
            written_by: command,
            unit: None,
        });
        if frame.values.len() < range.last {
            frame.values.resize(range.last, 0.0);
        }
        Ok(())
    }

    /// Checks the frame-memory limit for writing the range into every frame
    /// of `dests` at once (before any is written).
    pub(crate) fn check_growth(&self, command: &'static str, dests: &[usize]) -> FrameResult<()> {
        let last = self.range.last;
        let mut growth = 0;
        for (i, &d) in dests.iter().enumerate() {
            if dests[..i].contains(&d) {
                continue;
            }
            let old = self.frames[d].as_ref().map_or(0, |f| f.values.len());
            growth += last.saturating_sub(old);
        }
        let held: usize = self.frames.iter().flatten().map(|f| f.values.len()).sum();
        if growth > 0 && held + growth > self.max_values {
            return Err(FrameError::MemoryLimit {
                command,
                frame: *dests.last().expect("one"),
                needed: held + growth,
                limit: self.max_values,
            });
        }
        Ok(())
    }

    /// A result buffer from the pool: placeholders for the points before
    /// the range, and room for the range.
    pub(crate) fn take_buffer(&mut self) -> Vec<f64> {
        let mut buf = self.scratch.pop().unwrap_or_default();
        buf.clear();
        // The points before the range come first (placeholders, filled from
        // the destination when the buffer is stored), so that a destination
        // ending at the range's end can take the buffer by a swap even when
        // the range starts past point 1 (accs works over points 3 to num).
        buf.resize(self.range.first - 1, 0.0);
        buf.reserve(self.range.len());
        buf
    }

    /// Returns a buffer to the pool (a few are kept).
    pub(crate) fn give_buffer(&mut self, buf: Vec<f64>) {
        if self.scratch.len() < 4 {
            self.scratch.push(buf);
        }
    }

    /// Stores a result buffer (from [`Workspace::take_buffer`]: the points
    /// before the range, then the range's values) already checked finite
    /// (`checked` false: the check is still to do) as frame `dest` over the
    /// range: a destination ending at the range's end takes the buffer
    /// itself, its points before the range copied in (its old values become
    /// scratch); a longer one is copied into.
    /// On error the destination is unchanged and the buffer goes back to
    /// the pool.
    pub(crate) fn store_buffer(
        &mut self,
        command: &'static str,
        src: i64,
        dest: usize,
        mut buf: Vec<f64>,
        checked: bool,
        why: &'static str,
    ) -> FrameResult<()> {
        let before = self.range.first - 1;
        debug_assert_eq!(buf.len(), before + self.range.len());
        if !checked {
            if let Err(e) = self.check_finite(command, dest, &buf[before..], why) {
                self.give_buffer(buf);
                return Err(e);
            }
        }
        let range = self.range;
        if let Err(e) = self.make_room(command, src, dest) {
            self.give_buffer(buf);
            return Err(e);
        }
        let frame = self.frames[dest].as_mut().expect("made");
        frame.written_by = command;
        frame.unit = None;
        if frame.values.len() == range.last {
            buf[..before].copy_from_slice(&frame.values[..before]);
            std::mem::swap(&mut frame.values, &mut buf);
        } else {
            frame.values[range.indices()].copy_from_slice(&buf[before..]);
        }
        self.give_buffer(buf);
        Ok(())
    }

    /// D = f(S) point by point, the finite check in the same loop.
    pub(super) fn map1(
        &mut self,
        command: &'static str,
        src: i64,
        dest: i64,
        why: &'static str,
        f: impl Fn(f64) -> f64,
    ) -> FrameResult<()> {
        let dest = frame_number(command, dest)?;
        let mut buf = self.take_buffer();
        let mut bad = false;
        match self.values(command, src) {
            Ok(a) => buf.extend(a.iter().map(|&v| {
                let r = f(v);
                bad |= not_finite(r);
                r
            })),
            Err(e) => {
                self.give_buffer(buf);
                return Err(e);
            }
        }
        self.store_buffer(command, src, dest, buf, !bad, why)
    }

    /// Checks that frames `a` and `b` exist, cover the range and share one
    /// x step (point-by-point work on frames of different sampling is
    /// refused).
    pub(super) fn same_sampling(&self, command: &'static str, a: i64, b: i64) -> FrameResult<()> {
        self.source(command, a)?;
        self.source(command, b)?;
        let step_a = self.frames[a as usize]
            .as_ref()
            .map_or(0.0, |f| f.x_axis.step());
        let step_b = self.frames[b as usize]
            .as_ref()
            .map_or(0.0, |f| f.x_axis.step());
        if !super::sigproc::same_step(step_a, step_b) {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "frames {a} and {b} have different x steps, {step_a} and {step_b}: \
                     point-by-point work needs one sampling (resample or interp one first)"
                ),
            });
        }
        Ok(())
    }

    /// D = f(A, B) point by point, the finite check in the same loop.
    pub(super) fn map2(
        &mut self,
        command: &'static str,
        a: i64,
        b: i64,
        dest: i64,
        why: &'static str,
        f: impl Fn(f64, f64) -> f64,
    ) -> FrameResult<()> {
        let dest = frame_number(command, dest)?;
        self.same_sampling(command, a, b)?;
        let mut buf = self.take_buffer();
        let mut bad = false;
        {
            let x = self.values(command, a).expect("checked");
            let y = self.values(command, b).expect("checked");
            buf.extend(x.iter().zip(y).map(|(&x, &y)| {
                let r = f(x, y);
                bad |= not_finite(r);
                r
            }));
        }
        self.store_buffer(command, a, dest, buf, !bad, why)
    }
}
