//! Running a tape over the point range, a chunk of [`CHUNK`] points at a
//! time (the shared sine-and-cosine slots, four lanes at once), and `calc`
//! itself: every frame checked, the result checked finite, then stored.

use super::parse::compile;
use super::tape::*;
use crate::frames::trig::sin_cos;
use crate::frames::{frame_number, not_finite, FrameError, FrameResult, Workspace};
use wide::f64x4;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn apply1(f: F1, x: &mut [f64]) {
    match f {
        F1::Sin => lanes(x, |v| v.sin()),
        F1::Cos => lanes(x, |v| v.cos()),
        F1::Sind => lanes(x, |v| (v * f64x4::splat(DEG)).sin()),
        F1::Cosd => lanes(x, |v| (v * f64x4::splat(DEG)).cos()),
        F1::Tan => x.iter_mut().for_each(|v| *v = v.tan()),
        F1::Tand => x.iter_mut().for_each(|v| *v = (*v * DEG).tan()),
        F1::Asin => x.iter_mut().for_each(|v| *v = v.asin()),
        F1::Acos => x.iter_mut().for_each(|v| *v = v.acos()),
        F1::Atan => x.iter_mut().for_each(|v| *v = v.atan()),
        F1::Sqrt => x.iter_mut().for_each(|v| *v = v.sqrt()),
        F1::Abs => x.iter_mut().for_each(|v| *v = v.abs()),
        F1::Exp => x.iter_mut().for_each(|v| *v = v.exp()),
        F1::Ln => x.iter_mut().for_each(|v| *v = v.ln()),
        F1::Log10 => x.iter_mut().for_each(|v| *v = v.log10()),
    }
}

fn scalar1(f: F1, v: f64) -> f64 {
    let mut x = [v];
    apply1(f, &mut x);
    x[0]
}

fn scalar2(f: F2, y: f64, x: f64) -> f64 {
    match f {
        F2::Atan2 => y.atan2(x),
        F2::Atan2d => y.atan2(x) / DEG,
    }
}

/// Four lanes at a time, the tail padded (every point through the same
/// arithmetic, as `sinfr` does).
fn lanes(x: &mut [f64], f: impl Fn(f64x4) -> f64x4) {
    let mut chunks = x.chunks_exact_mut(4);
    for c in &mut chunks {
        let r = f(f64x4::from([c[0], c[1], c[2], c[3]])).to_array();
        c.copy_from_slice(&r);
    }
    let tail = chunks.into_remainder();
    if !tail.is_empty() {
        let mut padded = [0.0; 4];
        padded[..tail.len()].copy_from_slice(tail);
        let r = f(f64x4::from(padded)).to_array();
        let n = tail.len();
        tail.copy_from_slice(&r[..n]);
    }
}

impl Program {
    /// Runs the tape over one chunk: `sources[i]` is frame `frames[i]`'s
    /// values for these points; the result is left in `stack[0]`.
    fn run_chunk(
        &self,
        sources: &[&[f64]],
        stack: &mut [[f64; CHUNK]],
        trig: &mut [[[f64; CHUNK]; 2]],
        n: usize,
    ) {
        for (&(i, degrees), slot) in self.trig.iter().zip(trig.iter_mut()) {
            let [sines, cosines] = slot;
            sin_cos(
                &sources[i][..n],
                if degrees { DEG } else { 1.0 },
                &mut sines[..n],
                &mut cosines[..n],
            );
        }
        let mut top = 0; // number of live stack levels
        for op in &self.ops {
            match *op {
                Op::Trig(slot, cos) => {
                    stack[top][..n].copy_from_slice(&trig[slot][usize::from(cos)][..n]);
                    top += 1;
                }
                Op::Const(c) => {
                    stack[top][..n].fill(c);
                    top += 1;
                }
                Op::Frame(i) => {
                    stack[top][..n].copy_from_slice(sources[i]);
                    top += 1;
                }
                Op::Neg => stack[top - 1][..n].iter_mut().for_each(|v| *v = -*v),
                Op::Call1(f) => apply1(f, &mut stack[top - 1][..n]),
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::Call2(_) => {
                    let (low, high) = stack.split_at_mut(top - 1);
                    let a = &mut low[top - 2][..n];
                    let b = &high[0][..n];
                    let zip = a.iter_mut().zip(b);
                    match *op {
                        Op::Add => zip.for_each(|(a, b)| *a += b),
                        Op::Sub => zip.for_each(|(a, b)| *a -= b),
                        Op::Mul => zip.for_each(|(a, b)| *a *= b),
                        Op::Div => zip.for_each(|(a, b)| *a /= b),
                        Op::Pow => zip.for_each(|(a, b)| *a = a.powf(*b)),
                        Op::Call2(f) => zip.for_each(|(a, b)| *a = scalar2(f, *a, *b)),
                        _ => unreachable!(),
                    }
                    top -= 1;
                }
            }
        }
        debug_assert_eq!(top, 1);
    }

    /// Evaluates one point and returns the column of the first operation
    /// whose value is not finite (to name it in the error).
    fn first_bad_column(&self, sources: &[f64]) -> Option<(usize, f64)> {
        let mut stack: Vec<f64> = Vec::with_capacity(self.depth);
        for (op, &column) in self.ops.iter().zip(&self.columns) {
            let v = match *op {
                Op::Const(c) => c,
                Op::Frame(i) => sources[i],
                Op::Trig(slot, cos) => {
                    let (i, degrees) = self.trig[slot];
                    let f = match (degrees, cos) {
                        (true, true) => F1::Cosd,
                        (true, false) => F1::Sind,
                        (false, true) => F1::Cos,
                        (false, false) => F1::Sin,
                    };
                    scalar1(f, sources[i])
                }
                Op::Neg => -stack.pop()?,
                Op::Call1(f) => scalar1(f, stack.pop()?),
                _ => {
                    let b = stack.pop()?;
                    let a = stack.pop()?;
                    match *op {
                        Op::Add => a + b,
                        Op::Sub => a - b,
                        Op::Mul => a * b,
                        Op::Div => a / b,
                        Op::Pow => a.powf(b),
                        Op::Call2(f) => scalar2(f, a, b),
                        _ => unreachable!(),
                    }
                }
            };
            if !v.is_finite() {
                return Some((column, v));
            }
            stack.push(v);
        }
        None
    }
}

impl Workspace {
    /// `calc D formula`: D = the formula over the point range (module
    /// documentation above).
    pub fn calc(&mut self, dest: i64, formula: &str) -> FrameResult<()> {
        let program = compile(formula)?;
        self.calc_program(dest, &program)
    }

    /// Runs a compiled formula into frame `dest`.
    pub fn calc_program(&mut self, dest: i64, program: &Program) -> FrameResult<()> {
        let dest = frame_number(COMMAND, dest)?;
        let frames = program.frames();
        for &f in frames {
            self.source(COMMAND, f as i64)?;
        }
        if let Some((&first, rest)) = frames.split_first() {
            for &f in rest {
                self.same_sampling(COMMAND, first as i64, f as i64)?;
            }
        }
        let range = self.range;
        let budget = self.budget;
        let mut buf = self.take_buffer();
        let before = buf.len();
        buf.resize(before + range.len(), 0.0);
        let mut stack = vec![[0.0; CHUNK]; program.depth.max(1)];
        let mut trig = vec![[[0.0; CHUNK]; 2]; program.trig.len()];
        let mut bad = false;
        let mut sources: Vec<&[f64]> = Vec::with_capacity(frames.len());
        {
            let all: Vec<&[f64]> = frames
                .iter()
                .map(|&f| self.values(COMMAND, f as i64).expect("checked"))
                .collect();
            for (c, out) in buf[before..].chunks_mut(CHUNK).enumerate() {
                if c % 256 == 255 {
                    if let Err(source) = budget.check_time() {
                        drop(sources);
                        self.give_buffer(buf);
                        return Err(FrameError::Budget {
                            command: COMMAND,
                            source,
                        });
                    }
                }
                let start = c * CHUNK;
                let n = out.len();
                sources.clear();
                sources.extend(all.iter().map(|s| &s[start..start + n]));
                program.run_chunk(&sources, &mut stack, &mut trig, n);
                for (o, &v) in out.iter_mut().zip(&stack[0][..n]) {
                    *o = v;
                    bad |= not_finite(v);
                }
            }
        }
        drop(sources);
        if bad {
            let i = buf[before..]
                .iter()
                .position(|v| !v.is_finite())
                .expect("one is not");
            let point: Vec<f64> = frames
                .iter()
                .map(|&f| self.values(COMMAND, f as i64).expect("checked")[i])
                .collect();
            let value = buf[before + i];
            self.give_buffer(buf);
            let what = match program.first_bad_column(&point) {
                Some((column, v)) => {
                    format!("the operation at column {column} of the formula gives {v} there")
                }
                None => "the formula is not finite there".into(),
            };
            return Err(FrameError::Invalid {
                command: COMMAND,
                message: format!(
                    "the result at point {} of frame {dest} would be {value}: {what}",
                    range.first + i
                ),
            });
        }
        let src = frames.first().map_or(0, |&f| f as i64);
        self.store_buffer(
            COMMAND,
            src,
            dest,
            buf,
            true,
            "the formula is not finite there",
        )
    }
}
