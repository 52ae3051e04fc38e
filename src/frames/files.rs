//! File commands: the engine side of `readi2`, `read`, `readcsv`, `writei2`
//! and `writecsv`. Paths arrive resolved; which folders a script may touch is
//! the script layer's business.

use super::{frame_number, FrameError, FrameResult, Workspace};
use crate::io::{self, csv::CsvColumn, IoError};
use std::path::Path;

impl Workspace {
    /// `readi2 F file`: reads 2-byte counts into frame F, at most as many as
    /// the point range holds, starting at its first point. The frame is
    /// replaced: it ends at the last value read (so `examine F … n` counts
    /// them); points before the range are zero.
    pub fn readi2(&mut self, frame: i64, path: &Path) -> FrameResult<usize> {
        let command = "readi2";
        frame_number(command, frame)?;
        // Only the values the range can hold are read; a file that could
        // never fit the frame-memory limit is refused from its length alone.
        let (counts, held) = io::mg2::read_i2_head(path, self.max_values as u64, self.range.len())
            .map_err(|source| FrameError::Io { command, source })?;
        if counts.is_empty() {
            return Err(FrameError::Io {
                command,
                source: IoError::Empty {
                    path: path.to_path_buf(),
                },
            });
        }
        let values: Vec<f64> = counts.iter().map(|&c| c as f64).collect();
        let n = self.place(command, frame, &values)?;
        self.note_cut(command, path, n, held as usize);
        Ok(n)
    }

    /// `read F file`: reads ASCII numbers into frame F, placed as by `readi2`.
    pub fn read(&mut self, frame: i64, path: &Path) -> FrameResult<usize> {
        let command = "read";
        frame_number(command, frame)?;
        let values = io::ascii::read_numbers_capped(path, self.max_text_bytes())
            .map_err(|source| FrameError::Io { command, source })?;
        let n = self.place(command, frame, &values)?;
        self.note_cut(command, path, n, values.len());
        Ok(n)
    }

    /// MAGIC's readers keep only what the point range holds; a file cut
    /// short that way is said once a run (on stderr, by the script layer),
    /// so a default range of 1..1 never drops a recording without a word.
    pub(super) fn note_cut(
        &mut self,
        command: &'static str,
        path: &Path,
        kept: usize,
        held: usize,
    ) {
        if kept < held && self.noted_files.insert(path.to_path_buf()) {
            self.notice(format!(
                "{command}: kept {kept} of {held} values of '{}' (the point range {} holds {}; point(1, {held}) reads them all)",
                io::shown(path),
                self.range,
                self.range.len()
            ));
        }
    }

    /// `readcsv F file column`: reads one CSV column (by header name, or by
    /// 1-based number) into frame F, placed as by `readi2` (MAGIC's
    /// range semantics, with its note when the range cuts the column short).
    /// The script's `readcsv` reads the whole column instead
    /// ([`Workspace::readcsv_with`]) unless asked for the range.
    pub fn readcsv(&mut self, frame: i64, path: &Path, column: &CsvColumn) -> FrameResult<usize> {
        let command = "readcsv";
        frame_number(command, frame)?;
        let values = io::csv::read_column_capped(path, column, self.max_text_bytes())
            .map_err(|source| FrameError::Io { command, source })?;
        let n = self.place(command, frame, &values)?;
        self.note_cut(command, path, n, values.len());
        Ok(n)
    }

    /// `writei2 F file`: writes frame F over the range as 2-byte counts,
    /// rounded; a value outside −32768..=32767 is an error, not clipped.
    pub fn writei2(&self, frame: i64, path: &Path) -> FrameResult<()> {
        let command = "writei2";
        let values = self.values(command, frame)?;
        if let Some(i) = values
            .iter()
            .position(|v| v.round() < i16::MIN as f64 || v.round() > i16::MAX as f64)
        {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "point {} of frame {frame} is {}, outside the 2-byte range −32768..32767",
                    self.range.first + i,
                    values[i]
                ),
            });
        }
        io::mg2::write_i2(path, &io::mg2::to_counts(values))
            .map_err(|source| FrameError::Io { command, source })
    }

    /// `writecsv file frames`: writes the frames over the range as CSV with a
    /// header row `point,x,f<N>…`; x is the x labelling of the first frame.
    /// Rows are streamed to the file (never held whole), with the deadline
    /// checked as they go.
    pub fn writecsv(&self, path: &Path, frames: &[i64]) -> FrameResult<()> {
        let command = "writecsv";
        self.write_table_to(command, frames, |fill| {
            io::atomic::write_with(path, fill).map_err(|source| FrameError::Io { command, source })
        })
    }

    /// Streams the frames over the range as CSV through `sink`, which gets a
    /// filler to call on its writer (a file by atomic rename, or stdout).
    pub fn write_table_to(
        &self,
        command: &'static str,
        frames: &[i64],
        sink: impl FnOnce(
            &mut dyn FnMut(&mut dyn std::io::Write) -> std::io::Result<()>,
        ) -> FrameResult<()>,
    ) -> FrameResult<()> {
        if frames.is_empty() {
            return Err(FrameError::Invalid {
                command,
                message: "no frames given".into(),
            });
        }
        if frames.len() > super::MAX_FRAMES {
            return Err(FrameError::Invalid {
                command,
                message: format!(
                    "{} frames given, more than the {} a workspace holds",
                    frames.len(),
                    super::MAX_FRAMES
                ),
            });
        }
        // Frames with an x axis of their own (a spectrum, a resampled or
        // timed frame) are written whole; frames on the global labelling
        // over the range, as MAGIC does.
        let first_axis = self.axis_of(command, frames[0])?;
        let whole = self.is_own_axis(first_axis);
        let mut columns: Vec<&[f64]> = Vec::with_capacity(frames.len());
        let (x_name, x_axis, first_point, rows) = if whole {
            let len = self.whole(command, frames[0])?.len();
            for &f in frames {
                let values = self.whole(command, f)?;
                let step = self.axis_of(command, f)?.step();
                if values.len() != len || !super::sigproc::same_step(step, first_axis.step()) {
                    return Err(FrameError::Invalid {
                        command,
                        message: format!(
                            "frame {f} ({} points, x step {step}) does not match frame {} ({len} \
                             points, x step {}): frames with axes of their own are written whole, \
                             so they must share length and step",
                            values.len(),
                            frames[0],
                            first_axis.step()
                        ),
                    });
                }
                columns.push(values);
            }
            let x_name = match first_axis.unit {
                "" | "s" => "x".to_string(),
                unit => format!("x_{unit}"),
            };
            (x_name, first_axis, 1, len)
        } else {
            for &f in frames {
                columns.push(self.values(command, f)?);
            }
            let x_axis = self.frame(frames[0] as usize).expect("checked").x_axis;
            ("x".to_string(), x_axis, self.range.first, self.range.len())
        };
        // x is linear in the point, so its largest magnitude is at an end:
        // an axis that overflows there would write `inf` into the column.
        if rows > 0 {
            for p in [first_point, first_point + rows - 1] {
                let x = x_axis.x(p);
                if !x.is_finite() {
                    return Err(FrameError::NotFiniteOutput {
                        command,
                        what: format!("the x value of point {p} of frame {}", frames[0]),
                        value: x,
                        why: "its x axis (start and step) overflows there; give it a smaller \
                              start or step with setscale or setto",
                    });
                }
            }
        }
        let budget = self.budget;
        let timed_out = std::sync::Mutex::new(None);
        // Blocks of rows of about 64 kB of text, formatted on two threads
        // when the table is large (io::csv::write_blocks: the same bytes).
        let row_bytes = 20 * (columns.len() + 2);
        let block_rows = (io::csv::DUMP_BLOCK_BYTES / row_bytes).max(1);
        let blocks = rows.div_ceil(block_rows);
        let parallel = rows * (columns.len() + 1) >= io::csv::PARALLEL_MIN_VALUES;
        let format_block = |b: usize, buf: &mut Vec<u8>| -> std::io::Result<()> {
            if let Err(e) = budget.check_time() {
                *timed_out.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                return Err(std::io::Error::other("timed out"));
            }
            for i in b * block_rows..((b + 1) * block_rows).min(rows) {
                let p = first_point + i;
                io::csv::push_usize(buf, p);
                buf.push(b',');
                io::csv::push_f64(buf, x_axis.x(p));
                for c in &columns {
                    // `+ 0.0` turns −0 (from multc by 0) into 0: "-0" in a
                    // CSV reads back equal but looks like a sign error.
                    buf.push(b',');
                    io::csv::push_f64(buf, c[i] + 0.0);
                }
                buf.push(b'\n');
            }
            Ok(())
        };
        let result = sink(&mut |w: &mut dyn std::io::Write| {
            let mut header: Vec<u8> = Vec::with_capacity(16 * (columns.len() + 2));
            header.extend_from_slice(b"point,");
            io::csv::push_field(&mut header, &x_name);
            for &f in frames {
                header.extend_from_slice(b",f");
                io::csv::push_usize(&mut header, f as usize);
            }
            header.push(b'\n');
            w.write_all(&header)?;
            io::csv::write_blocks(w, blocks, parallel, &format_block)?;
            w.flush()
        });
        let timed_out = timed_out.into_inner().unwrap_or_else(|p| p.into_inner());
        match timed_out {
            Some(source) => Err(FrameError::Budget { command, source }),
            None => result,
        }
    }

    /// The longest text file a reader accepts: 64 bytes per value the
    /// frame-memory limit allows, and a fifth of the memory ceiling (the
    /// text, then up to one 8-byte value per 2 bytes of it, are held at once).
    pub(crate) fn max_text_bytes(&self) -> u64 {
        (self.max_values as u64)
            .saturating_mul(io::TEXT_BYTES_PER_VALUE)
            .min(self.budget.max_bytes() / 5)
    }

    pub(super) fn place(
        &mut self,
        command: &'static str,
        frame: i64,
        values: &[f64],
    ) -> FrameResult<usize> {
        let n = values.len().min(self.range.len());
        let mut data = vec![0.0; self.range.first - 1];
        data.extend_from_slice(&values[..n]);
        self.set_frame(command, frame, data)?;
        // A trial's channels and number files are sampled at 3 Hz: before
        // any `setto`, `readi2` and `read` give the frame the trial's clock,
        // sample k (point k + 1) at k/3 s as in truth.csv and the loggers
        // (what the sensor macros' setto gives too).
        if self.x_axis == super::XAxis::POINTS && command != "readcsv" {
            if let Some(f) = self.frames[frame as usize].as_mut() {
                f.x_axis = super::TRIAL_AXIS;
            }
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn read_places_values_and_counts_them() {
        let dir = std::env::temp_dir().join(format!("frames-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mg2 = dir.join("a.mg2");
        io::mg2::write_i2(&mg2, &[5, -7, 9]).unwrap();
        let mut ws = Workspace::new();
        ws.point(1, 2048).unwrap();
        assert_eq!(ws.readi2(2, &mg2).unwrap(), 3);
        assert_eq!(ws.frame(2).unwrap().values, [5.0, -7.0, 9.0]);
        assert_eq!(ws.examine(2).unwrap().n, 3);
        ws.point(2, 3).unwrap();
        assert_eq!(ws.readi2(3, &mg2).unwrap(), 2);
        assert_eq!(ws.frame(3).unwrap().values, [0.0, 5.0, -7.0]);
        let back = dir.join("b.mg2");
        ws.writei2(3, &back).unwrap();
        assert_eq!(io::mg2::read_i2(&back).unwrap(), [5, -7]);
        let csv = dir.join("c.csv");
        ws.setto(10.0, 20.0).unwrap();
        ws.writecsv(&csv, &[3, 2]).unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(text, "point,x,f3,f2\n2,10,5,-7\n3,20,-7,9\n");
        ws.point(1, 10).unwrap();
        assert_eq!(
            ws.readcsv(4, &csv, &CsvColumn::Name("f2".into())).unwrap(),
            2
        );
        assert_eq!(ws.frame(4).unwrap().values, [-7.0, 9.0]);
        assert_eq!(ws.readcsv(5, &csv, &CsvColumn::Number(2)).unwrap(), 2);
        assert_eq!(ws.frame(5).unwrap().values, [10.0, 20.0]);
        std::fs::write(&mg2, []).unwrap();
        assert!(ws
            .readi2(2, &mg2)
            .unwrap_err()
            .to_string()
            .contains("is empty"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn readers_refuse_files_too_large_for_the_frame_memory_limit() {
        let dir = std::env::temp_dir().join(format!("frames-huge-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut ws = Workspace::new();
        ws.set_max_values(1000);
        ws.point(1, 10).unwrap();
        let mg2 = dir.join("a.mg2");
        io::mg2::write_i2(&mg2, &[7; 1001]).unwrap();
        let err = ws.readi2(1, &mg2).unwrap_err().to_string();
        assert!(
            err.contains("holds 1001 values, more than the limit of 1000"),
            "{err}"
        );
        io::mg2::write_i2(&mg2, &[7; 1000]).unwrap();
        assert_eq!(ws.readi2(1, &mg2).unwrap(), 10);
        let text = dir.join("t");
        std::fs::write(&text, " ".repeat(64_001) + "1").unwrap();
        let err = ws.read(2, &text).unwrap_err().to_string();
        assert!(
            err.contains("holds 64002 bytes, more than the limit of 64000"),
            "{err}"
        );
        let err = ws.readcsv(2, &text, &CsvColumn::Number(1)).unwrap_err();
        assert!(err.to_string().contains("64002 bytes"), "{err}");
        assert!(ws.frame(2).is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
