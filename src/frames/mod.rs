//! The frame engine: MAGIC's workspace of numbered frames of `f64`, the
//! global point range, and the vector commands as plain Rust methods.
//!
//! Rules kept here (written out for users in `docs/commands.md`):
//! - frames are numbered from 1 to [`MAX_FRAMES`]; points from 1;
//! - a command reads and writes only the points of the current range; a
//!   destination keeps its other points, and is extended with zeros if it
//!   was shorter than the range's end (or did not exist);
//! - a source frame must exist and reach the end of the range;
//! - a command whose result would hold NaN or infinity fails, naming the
//!   frame and point, and leaves the destination unchanged;
//! - source and destination may be the same frame.
//!
//! This module knows nothing of Rhai: the script layer is a thin binding.

mod arithmetic;
mod axis;
pub mod calc;
mod calculus;
mod error;
mod files;
mod filtering;
mod fits;
mod sigproc;
mod spectra;
mod stats;
mod store;
mod timebase;
mod trig;

pub use filtering::Edges;
pub use fits::DeviationRequest;
pub use sigproc::WelchInfo;
pub use spectra::{Delay, DelayOptions};
pub use stats::{Regression, Stats};
pub use timebase::{CsvReadOptions, ResampleInfo, TimeUnit};

use self::axis::own_axis;
pub use self::axis::{PointRange, XAxis, MAX_FRAMES, MAX_POINTS, TRIAL_AXIS, TRIAL_SAMPLE_HZ};
pub(crate) use self::error::{finite, not_finite};
pub use self::error::{frame_number, intern_unit, FrameError, FrameResult, MAX_UNIT_CHARS};

/// One frame: its values (point `p` is `values[p - 1]`), its x axis, the
/// command that last wrote it (shown by the REPL's `:frames`), and the unit
/// of its values if a script gave one (`unit`, for plot labels). Any
/// command that writes the frame forgets the unit, so a label never
/// outlives the quantity it named.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub values: Vec<f64>,
    pub x_axis: XAxis,
    pub written_by: &'static str,
    pub unit: Option<Box<str>>,
}

/// The workspace: frames, the current point range, and the x labelling that
/// new frames receive.
#[derive(Debug, Clone)]
pub struct Workspace {
    frames: Vec<Option<Frame>>,
    range: PointRange,
    x_axis: XAxis,
    /// Cap on the total number of values held in all frames.
    max_values: usize,
    /// Deadline and memory ceiling for long commands (CSV writing, reads).
    budget: crate::budget::Budget,
    /// Reused result buffers: a command computes into one, and storing it
    /// over a destination that spans the range swaps the two (no copy, no
    /// allocation per command).
    scratch: Vec<Vec<f64>>,
    /// Notes for the user that are not errors (a read cut short by the
    /// point range, the grid a timed CSV was put on): the script layer
    /// prints them on stderr after the command ([`Workspace::take_notices`]).
    notices: Vec<String>,
    /// The files a "kept N of M values" note has been given for: each is
    /// said once a run, not at every read of a loop.
    noted_files: std::collections::HashSet<std::path::PathBuf>,
    /// Notes queued this run: past [`MAX_NOTICES`] they are dropped (one
    /// last note says so), so a loop of reads cannot flood stderr.
    notices_given: usize,
}

/// The most notes one run prints.
pub const MAX_NOTICES: usize = 100;

impl Default for Workspace {
    fn default() -> Self {
        Self::new()
    }
}

impl Workspace {
    pub fn new() -> Self {
        Workspace {
            frames: vec![None; MAX_FRAMES + 1],
            range: PointRange { first: 1, last: 1 },
            x_axis: XAxis::POINTS,
            max_values: 64 * 1024 * 1024,
            budget: crate::budget::Budget::unlimited(),
            scratch: Vec::new(),
            notices: Vec::new(),
            noted_files: Default::default(),
            notices_given: 0,
        }
    }

    /// The notes the last commands left (see the `notices` field), oldest
    /// first; the queue is emptied.
    pub fn take_notices(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notices)
    }

    /// Queues a note for the user.
    pub(crate) fn notice(&mut self, text: String) {
        self.notices_given += 1;
        if self.notices_given < MAX_NOTICES {
            self.notices.push(text);
        } else if self.notices_given == MAX_NOTICES {
            self.notices.push(format!(
                "{MAX_NOTICES} notes given; further ones are left out"
            ));
        }
    }

    /// Sets the deadline and memory ceiling long commands honour.
    pub fn set_budget(&mut self, budget: crate::budget::Budget) {
        self.budget = budget;
    }

    pub fn budget(&self) -> crate::budget::Budget {
        self.budget
    }

    /// Sets the cap on the total number of values in all frames.
    pub fn set_max_values(&mut self, max_values: usize) {
        self.max_values = max_values;
    }

    pub fn max_values(&self) -> usize {
        self.max_values
    }

    pub fn range(&self) -> PointRange {
        self.range
    }

    /// `point first last`: sets the point range (1-based, inclusive).
    pub fn point(&mut self, first: i64, last: i64) -> FrameResult<()> {
        if first < 1 {
            return Err(FrameError::BadRange {
                message: format!("first point {first} is before point 1"),
            });
        }
        if last < first {
            return Err(FrameError::BadRange {
                message: format!("last point {last} is before first point {first}"),
            });
        }
        if last as u64 > MAX_POINTS as u64 {
            return Err(FrameError::BadRange {
                message: format!("last point {last} is past the largest allowed, {MAX_POINTS}"),
            });
        }
        self.range = PointRange {
            first: first as usize,
            last: last as usize,
        };
        Ok(())
    }

    /// `setto x1 x2`: labels the current range's x axis from `x1` to `x2`,
    /// for every frame now held on the trial's labelling (the global one, or
    /// the trial clock `readi2` and `read` give before any `setto`) and every
    /// frame written later. A frame with an axis of its own (a timed CSV, a
    /// spectrum, one given `setscale`) keeps it: `setscale` changes it.
    pub fn setto(&mut self, x_first: f64, x_last: f64) -> FrameResult<()> {
        finite("setto", "x1", x_first)?;
        finite("setto", "x2", x_last)?;
        // As MAGIC: point `first` at x1, point `last` at x2 (a one-point
        // range labels every point x1).
        let (first, last) = (self.range.first, self.range.last);
        let step = if last == first {
            0.0
        } else {
            (x_last - x_first) / (last - first) as f64
        };
        let axis = XAxis {
            first,
            x_first,
            step,
            unit: "s",
        };
        let old = self.x_axis;
        for frame in self.frames.iter_mut().flatten() {
            if !own_axis(old, frame.x_axis) {
                frame.x_axis = axis;
            }
        }
        self.x_axis = axis;
        Ok(())
    }

    /// `setscale F x0 dx unit`: frame F's own x axis, point 1 at `x0` and
    /// `dx` per point (Igor's SetScale). Only F changes.
    pub fn setscale(&mut self, frame: i64, x0: f64, dx: f64, unit: &str) -> FrameResult<()> {
        let command = "setscale";
        finite(command, "x0", x0)?;
        finite(command, "dx", dx)?;
        if dx <= 0.0 {
            return Err(FrameError::Invalid {
                command,
                message: format!("dx is {dx}: the step must be positive"),
            });
        }
        let unit = intern_unit(command, unit)?;
        let n = frame_number(command, frame)?;
        let f = self.frames[n]
            .as_mut()
            .ok_or(FrameError::NeverWritten { command, frame: n })?;
        f.x_axis = XAxis::uniform(x0, dx, unit);
        Ok(())
    }

    /// The current x labelling.
    pub fn x_axis(&self) -> XAxis {
        self.x_axis
    }

    /// Whether `axis` is a frame's own (a spectrum's, a resampled or timed
    /// frame's, one from `setscale`), so the frame is used whole, not over
    /// the point range. The global labelling is not, and neither is the
    /// trial's 3 Hz labelling `readi2` and `read` give before any `setto`:
    /// those frames follow the range, as in MAGIC.
    pub fn is_own_axis(&self, axis: XAxis) -> bool {
        own_axis(self.x_axis, axis)
    }

    /// A frame, if it has been written.
    pub fn frame(&self, number: usize) -> Option<&Frame> {
        self.frames.get(number).and_then(|f| f.as_ref())
    }

    /// Longest unit `set_unit` takes, in characters.
    pub const MAX_UNIT_CHARS: usize = 32;

    /// Names the unit of frame `number`'s values (until a command next
    /// writes the frame). Printable text of at most [`Self::MAX_UNIT_CHARS`]
    /// characters; "" forgets the unit.
    pub fn set_unit(
        &mut self,
        command: &'static str,
        number: i64,
        unit: &str,
    ) -> Result<(), FrameError> {
        let n = frame_number(command, number)?;
        if self.frames[n].is_none() {
            return Err(FrameError::NeverWritten { command, frame: n });
        }
        let invalid = |message: String| FrameError::Invalid { command, message };
        if unit.chars().count() > Self::MAX_UNIT_CHARS {
            return Err(invalid(format!(
                "a unit is at most {} characters, found {}",
                Self::MAX_UNIT_CHARS,
                unit.chars().count()
            )));
        }
        if unit.chars().any(char::is_control) {
            return Err(invalid("a unit is one line of printable text".into()));
        }
        let frame = self.frames[n].as_mut().expect("existing");
        frame.unit = (!unit.is_empty()).then(|| unit.into());
        Ok(())
    }

    /// The unit a script gave frame `number`'s values, if any.
    pub fn unit(&self, number: usize) -> Option<&str> {
        self.frame(number).and_then(|f| f.unit.as_deref())
    }

    /// Numbers of all frames written so far, in order.
    pub fn written_frames(&self) -> impl Iterator<Item = usize> + '_ {
        self.frames
            .iter()
            .enumerate()
            .filter_map(|(n, f)| f.as_ref().map(|_| n))
    }

    /// The values of frame `number` over the current range.
    pub fn values(&self, command: &'static str, number: i64) -> FrameResult<&[f64]> {
        let n = self.source(command, number)?;
        Ok(&self.frames[n].as_ref().expect("checked").values[self.range.indices()])
    }

    /// Stores `values` as frame `number`, replacing it whole (used by readers
    /// and by library callers building frames).
    pub fn set_frame(
        &mut self,
        command: &'static str,
        number: i64,
        values: Vec<f64>,
    ) -> FrameResult<()> {
        let n = frame_number(command, number)?;
        if let Some(point) = values.iter().position(|v| !v.is_finite()) {
            return Err(FrameError::NotFiniteResult {
                command,
                frame: n,
                point: point + 1,
                value: values[point],
                why: "the input holds a value that is not a number",
            });
        }
        let old = self.frames[n].as_ref().map_or(0, |f| f.values.len());
        self.check_memory(command, n, values.len(), old)?;
        self.frames[n] = Some(Frame {
            values,
            x_axis: self.x_axis,
            written_by: command,
            unit: None,
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_lasts_until_the_frame_is_next_written() {
        let mut ws = Workspace::new();
        ws.set_frame("test", 1, vec![1.0; 6]).unwrap();
        ws.point(1, 6).unwrap();
        ws.set_unit("unit", 1, "m/s²").unwrap();
        assert_eq!(ws.unit(1), Some("m/s²"));
        ws.multc(1, 2.0, 2).unwrap(); // another frame written: 1 keeps it
        assert_eq!((ws.unit(1), ws.unit(2)), (Some("m/s²"), None));
        ws.multc(1, 2.0, 1).unwrap(); // now 1 holds another quantity
        assert_eq!(ws.unit(1), None);
        ws.set_unit("unit", 2, "°").unwrap();
        ws.set_frame("test", 2, vec![0.0; 6]).unwrap();
        assert_eq!(ws.unit(2), None);
        ws.set_unit("unit", 2, "°").unwrap();
        ws.set_unit("unit", 2, "").unwrap();
        assert_eq!(ws.unit(2), None, "\"\" forgets the unit");
    }

    #[test]
    fn a_unit_needs_a_written_frame_and_one_short_line() {
        let mut ws = Workspace::new();
        assert!(matches!(
            ws.set_unit("unit", 3, "m"),
            Err(FrameError::NeverWritten { frame: 3, .. })
        ));
        assert!(matches!(
            ws.set_unit("unit", 0, "m"),
            Err(FrameError::BadFrameNumber { .. })
        ));
        ws.set_frame("test", 3, vec![1.0]).unwrap();
        let long = "x".repeat(Workspace::MAX_UNIT_CHARS + 1);
        assert!(ws
            .set_unit("unit", 3, &long)
            .unwrap_err()
            .to_string()
            .contains("at most 32"));
        assert!(ws.set_unit("unit", 3, "m\n/s").is_err());
        assert_eq!(ws.unit(3), None);
    }

    #[test]
    fn the_memory_limit_names_the_frame_and_leaves_it_alone() {
        let mut ws = Workspace::new();
        ws.set_max_values(10);
        ws.set_frame("test", 1, vec![1.0; 6]).unwrap();
        ws.point(1, 6).unwrap();
        let err = ws.move_frame(1, 2).unwrap_err();
        assert!(
            matches!(
                err,
                FrameError::MemoryLimit {
                    frame: 2,
                    needed: 12,
                    limit: 10,
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("writing frame 2"), "{err}");
        assert!(ws.frame(2).is_none());
        // Replacing a frame counts only the difference.
        ws.set_frame("test", 1, vec![2.0; 10]).unwrap();
        assert!(ws.set_frame("test", 3, vec![0.0]).is_err());
    }
}
