//! What a compiled formula is: the tape of stack operations, the frames it
//! reads, its limits, and the error a formula's column gets.

use crate::frames::FrameError;

/// Longest formula, in characters.
pub const MAX_FORMULA_CHARS: usize = 2000;
/// Most operations a compiled formula may hold.
pub const MAX_TAPE: usize = 512;
/// Deepest operand stack a formula may need.
pub const MAX_DEPTH: usize = 32;
/// Points evaluated at a time (each stack level holds one chunk).
pub const CHUNK: usize = 256;

pub(super) const COMMAND: &str = "calc";

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum F1 {
    Sin,
    Cos,
    Tan,
    Sind,
    Cosd,
    Tand,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Abs,
    Exp,
    Ln,
    Log10,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum F2 {
    Atan2,
    Atan2d,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Op {
    Const(f64),
    /// A frame, by its index in [`Program::frames`].
    Frame(usize),
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Call1(F1),
    Call2(F2),
    /// The sine (false) or cosine (true) of a frame, from the chunk's
    /// shared sine-and-cosine slot [`Program::trig`]: `sind(f5)` and
    /// `cosd(f5)` in one formula cost one evaluation.
    Trig(usize, bool),
}

/// A compiled formula.
#[derive(Debug, Clone)]
pub struct Program {
    pub(super) ops: Vec<Op>,
    /// The 1-based column of the formula each operation comes from.
    pub(super) columns: Vec<usize>,
    /// The frames the formula names, in order of first use.
    pub(super) frames: Vec<usize>,
    /// (index into `frames`, in degrees) of every frame whose sine or
    /// cosine the formula takes.
    pub(super) trig: Vec<(usize, bool)>,
    pub(super) depth: usize,
}

impl Program {
    /// The frames the formula reads.
    pub fn frames(&self) -> &[usize] {
        &self.frames
    }
}

/// A formula error, at a 1-based column.
pub(super) fn error_at(column: usize, message: impl std::fmt::Display) -> FrameError {
    FrameError::Invalid {
        command: COMMAND,
        message: format!("column {column} of the formula: {message}"),
    }
}
