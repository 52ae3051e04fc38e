//! Frame expressions: `calc D "f24*cosd(f5) + f20*sind(f5)"` evaluates a
//! formula over frames in one pass (as NumPy's numexpr does), with the rules
//! of the other commands: every frame the formula names must exist, cover
//! the point range and share one x step; the result is checked finite before
//! anything is stored; on any error the destination is unchanged.
//!
//! The formula is parsed by recursive descent into a tape of stack
//! operations, then run over the range a chunk of [`CHUNK`] points at a time,
//! so the intermediate values stay in the cache. Syntax: numbers (`2`,
//! `0.5`, `1e-3`), frames `fN`, `+ - * / ^` (`^` binds tightest and to the
//! right, `-x^2` is `-(x^2)`), unary minus, parentheses, the functions
//! `sin cos tan asin acos atan sqrt abs exp ln log10`, `sind cosd tand` (of
//! degrees), `atan2(y, x)` (radians) and `atan2d(y, x)` (degrees), and the
//! constants `pi` (also `pie`, the memo's spelling) and `g` (the memo's
//! 9.8062 m/s²). `sind(x)` is bit for bit `sinfr`'s sine of degrees, and
//! `atan2d` is `atan2fr`'s.

use super::trig::sin_cos;
use super::{frame_number, not_finite, FrameError, FrameResult, Workspace};
use wide::f64x4;

/// Longest formula, in characters.
pub const MAX_FORMULA_CHARS: usize = 2000;
/// Most operations a compiled formula may hold.
pub const MAX_TAPE: usize = 512;
/// Deepest operand stack a formula may need.
pub const MAX_DEPTH: usize = 32;
/// Points evaluated at a time (each stack level holds one chunk).
pub const CHUNK: usize = 256;

const COMMAND: &str = "calc";

#[derive(Debug, Clone, Copy, PartialEq)]
enum F1 {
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
enum F2 {
    Atan2,
    Atan2d,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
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
    ops: Vec<Op>,
    /// The 1-based column of the formula each operation comes from.
    columns: Vec<usize>,
    /// The frames the formula names, in order of first use.
    frames: Vec<usize>,
    /// (index into `frames`, in degrees) of every frame whose sine or
    /// cosine the formula takes.
    trig: Vec<(usize, bool)>,
    depth: usize,
}

impl Program {
    /// The frames the formula reads.
    pub fn frames(&self) -> &[usize] {
        &self.frames
    }
}

/// A formula error, at a 1-based column.
fn error_at(column: usize, message: impl std::fmt::Display) -> FrameError {
    FrameError::Invalid {
        command: COMMAND,
        message: format!("column {column} of the formula: {message}"),
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Frame(usize),
    Name(String),
    Sym(char),
    End,
}

struct Parser<'a> {
    chars: Vec<(usize, char)>,
    pos: usize,
    text: &'a str,
    token: Token,
    /// Column of the current token.
    column: usize,
    program: Program,
    depth: usize,
}

/// Compiles a formula.
pub fn compile(formula: &str) -> FrameResult<Program> {
    let n = formula.chars().count();
    if n > MAX_FORMULA_CHARS {
        return Err(FrameError::Invalid {
            command: COMMAND,
            message: format!(
                "the formula has {n} characters, more than the {MAX_FORMULA_CHARS} allowed"
            ),
        });
    }
    let mut p = Parser {
        chars: formula
            .chars()
            .enumerate()
            .map(|(i, c)| (i + 1, c))
            .collect(),
        pos: 0,
        text: formula,
        token: Token::End,
        column: 1,
        program: Program {
            ops: Vec::new(),
            columns: Vec::new(),
            frames: Vec::new(),
            trig: Vec::new(),
            depth: 0,
        },
        depth: 0,
    };
    p.advance()?;
    if p.token == Token::End {
        return Err(error_at(1, "the formula is empty"));
    }
    p.expr()?;
    if p.token != Token::End {
        return Err(error_at(p.column, format!("unexpected {}", p.describe())));
    }
    debug_assert_eq!(p.depth, 1);
    Ok(p.program)
}

impl Parser<'_> {
    fn describe(&self) -> String {
        match &self.token {
            Token::Number(v) => format!("number {v}"),
            Token::Frame(f) => format!("frame f{f}"),
            Token::Name(n) => format!("name '{n}'"),
            Token::Sym(c) => format!("'{c}'"),
            Token::End => "end of the formula".into(),
        }
    }

    fn peek_char(&self) -> Option<char> {
        self.chars.get(self.pos).map(|&(_, c)| c)
    }

    fn advance(&mut self) -> FrameResult<()> {
        while self.peek_char().is_some_and(char::is_whitespace) {
            self.pos += 1;
        }
        let Some(&(column, c)) = self.chars.get(self.pos) else {
            self.column = self.chars.len() + 1;
            self.token = Token::End;
            return Ok(());
        };
        self.column = column;
        let start = self.pos;
        if c.is_ascii_digit() || c == '.' {
            while self
                .peek_char()
                .is_some_and(|c| c.is_ascii_digit() || c == '.')
            {
                self.pos += 1;
            }
            // An exponent: e or E, an optional sign, digits.
            if matches!(self.peek_char(), Some('e' | 'E')) {
                let save = self.pos;
                self.pos += 1;
                if matches!(self.peek_char(), Some('+' | '-')) {
                    self.pos += 1;
                }
                if self.peek_char().is_some_and(|c| c.is_ascii_digit()) {
                    while self.peek_char().is_some_and(|c| c.is_ascii_digit()) {
                        self.pos += 1;
                    }
                } else {
                    self.pos = save;
                }
            }
            let text: String = self.chars[start..self.pos]
                .iter()
                .map(|&(_, c)| c)
                .collect();
            let value: f64 = text
                .parse()
                .map_err(|_| error_at(column, format!("'{text}' is not a number")))?;
            if !value.is_finite() {
                return Err(error_at(column, format!("{text} is not a finite number")));
            }
            self.token = Token::Number(value);
        } else if c.is_ascii_alphabetic() || c == '_' {
            while self
                .peek_char()
                .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
            {
                self.pos += 1;
            }
            let name: String = self.chars[start..self.pos]
                .iter()
                .map(|&(_, c)| c)
                .collect();
            self.token = match name.strip_prefix(['f', 'F']) {
                Some(digits)
                    if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) =>
                {
                    let n: i64 = digits.parse().unwrap_or(i64::MAX);
                    let n = frame_number(COMMAND, n).map_err(|_| {
                        error_at(
                            column,
                            format!(
                                "frame {name} does not exist: frames are f1 to f{}",
                                super::MAX_FRAMES
                            ),
                        )
                    })?;
                    Token::Frame(n)
                }
                _ => Token::Name(name),
            };
        } else if "+-*/^(),".contains(c) {
            self.pos += 1;
            self.token = Token::Sym(c);
        } else {
            return Err(error_at(
                column,
                format!(
                    "'{c}' is not part of a formula (numbers, fN frames, + - * / ^, \
                     parentheses and functions)"
                ),
            ));
        }
        let _ = self.text;
        Ok(())
    }

    fn emit(&mut self, op: Op, column: usize, pops: usize) -> FrameResult<()> {
        if self.program.ops.len() >= MAX_TAPE {
            return Err(error_at(
                column,
                format!("the formula compiles to more than {MAX_TAPE} operations: split it"),
            ));
        }
        self.depth = self.depth + 1 - pops;
        if self.depth > MAX_DEPTH {
            return Err(error_at(
                column,
                format!("the formula nests deeper than {MAX_DEPTH} operands: split it"),
            ));
        }
        self.program.depth = self.program.depth.max(self.depth);
        self.program.ops.push(op);
        self.program.columns.push(column);
        Ok(())
    }

    fn expr(&mut self) -> FrameResult<()> {
        self.term()?;
        while let Token::Sym(c @ ('+' | '-')) = self.token {
            let column = self.column;
            self.advance()?;
            self.term()?;
            self.emit(if c == '+' { Op::Add } else { Op::Sub }, column, 2)?;
        }
        Ok(())
    }

    fn term(&mut self) -> FrameResult<()> {
        self.unary()?;
        while let Token::Sym(c @ ('*' | '/')) = self.token {
            let column = self.column;
            self.advance()?;
            self.unary()?;
            self.emit(if c == '*' { Op::Mul } else { Op::Div }, column, 2)?;
        }
        Ok(())
    }

    fn unary(&mut self) -> FrameResult<()> {
        match self.token {
            Token::Sym('-') => {
                let column = self.column;
                self.advance()?;
                self.unary()?;
                self.emit(Op::Neg, column, 1)
            }
            Token::Sym('+') => {
                self.advance()?;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> FrameResult<()> {
        self.atom()?;
        if self.token == Token::Sym('^') {
            let column = self.column;
            self.advance()?;
            self.unary()?; // right-associative: 2^3^2 = 2^9, and 2^-1
            self.emit(Op::Pow, column, 2)?;
        }
        Ok(())
    }

    fn expect(&mut self, c: char, what: &str) -> FrameResult<()> {
        if self.token != Token::Sym(c) {
            return Err(error_at(
                self.column,
                format!("expected '{c}' {what}, found {}", self.describe()),
            ));
        }
        self.advance()
    }

    fn atom(&mut self) -> FrameResult<()> {
        let column = self.column;
        match self.token.clone() {
            Token::Number(v) => {
                self.advance()?;
                self.emit(Op::Const(v), column, 0)
            }
            Token::Frame(n) => {
                self.advance()?;
                let index = match self.program.frames.iter().position(|&f| f == n) {
                    Some(i) => i,
                    None => {
                        self.program.frames.push(n);
                        self.program.frames.len() - 1
                    }
                };
                self.emit(Op::Frame(index), column, 0)
            }
            Token::Sym('(') => {
                self.advance()?;
                self.expr()?;
                self.expect(')', "to close the parenthesis")
            }
            Token::Name(name) => {
                self.advance()?;
                let constant = match name.as_str() {
                    "pi" | "pie" => Some(std::f64::consts::PI),
                    "g" => Some(crate::memo::GRAVITY_M_S2),
                    _ => None,
                };
                if let Some(v) = constant {
                    if self.token == Token::Sym('(') {
                        return Err(error_at(
                            column,
                            format!("'{name}' is a constant, not a function"),
                        ));
                    }
                    return self.emit(Op::Const(v), column, 0);
                }
                let f1 = match name.as_str() {
                    "sin" => Some(F1::Sin),
                    "cos" => Some(F1::Cos),
                    "tan" => Some(F1::Tan),
                    "sind" => Some(F1::Sind),
                    "cosd" => Some(F1::Cosd),
                    "tand" => Some(F1::Tand),
                    "asin" => Some(F1::Asin),
                    "acos" => Some(F1::Acos),
                    "atan" => Some(F1::Atan),
                    "sqrt" => Some(F1::Sqrt),
                    "abs" => Some(F1::Abs),
                    "exp" => Some(F1::Exp),
                    "ln" => Some(F1::Ln),
                    "log10" => Some(F1::Log10),
                    _ => None,
                };
                let f2 = match name.as_str() {
                    "atan2" => Some(F2::Atan2),
                    "atan2d" => Some(F2::Atan2d),
                    _ => None,
                };
                if f1.is_none() && f2.is_none() {
                    return Err(error_at(
                        column,
                        format!(
                            "unknown name '{name}': the functions are sin cos tan sind cosd tand \
                             asin acos atan atan2 atan2d sqrt abs exp ln log10, the constants pi \
                             and g, and frames are fN"
                        ),
                    ));
                }
                self.expect('(', &format!("after the function {name}"))?;
                let start = self.program.ops.len();
                self.expr()?;
                if let Some(f) = f2 {
                    self.expect(',', &format!("between the two arguments of {name}"))?;
                    self.expr()?;
                    self.expect(')', &format!("after the arguments of {name}"))?;
                    self.emit(Op::Call2(f), column, 2)
                } else {
                    self.expect(')', &format!("after the argument of {name}"))?;
                    let f = f1.expect("one");
                    // The sine or cosine of a frame alone: from the shared slot.
                    if let (Some(Op::Frame(i)), true) = (
                        self.program.ops.last().copied(),
                        matches!(f, F1::Sin | F1::Cos | F1::Sind | F1::Cosd),
                    ) {
                        if self.program.ops.len() == start + 1 {
                            self.program.ops.pop();
                            self.program.columns.pop();
                            self.depth -= 1;
                            let key = (i, matches!(f, F1::Sind | F1::Cosd));
                            let slot = match self.program.trig.iter().position(|&k| k == key) {
                                Some(slot) => slot,
                                None => {
                                    self.program.trig.push(key);
                                    self.program.trig.len() - 1
                                }
                            };
                            let cos = matches!(f, F1::Cos | F1::Cosd);
                            return self.emit(Op::Trig(slot, cos), column, 0);
                        }
                    }
                    self.emit(Op::Call1(f), column, 1)
                }
            }
            _ => Err(error_at(
                column,
                format!(
                    "expected a number, a frame, a function or '(', found {}",
                    self.describe()
                ),
            )),
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn ws(frames: &[(i64, Vec<f64>)]) -> Workspace {
        let mut ws = Workspace::new();
        let n = frames[0].1.len();
        for (f, v) in frames {
            ws.set_frame("test", *f, v.clone()).unwrap();
        }
        ws.point(1, n as i64).unwrap();
        ws
    }

    fn eval(formula: &str) -> f64 {
        let mut w = ws(&[(1, vec![2.0]), (2, vec![-3.0])]);
        w.calc(9, formula).unwrap();
        w.frame(9).unwrap().values[0]
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(eval("1 + 2 * 3"), 7.0);
        assert_eq!(eval("(1 + 2) * 3"), 9.0);
        assert_eq!(eval("2 ^ 3 ^ 2"), 512.0);
        assert_eq!(eval("-f1 ^ 2"), -4.0);
        assert_eq!(eval("2 ^ -1"), 0.5);
        assert_eq!(eval("8 / 4 / 2"), 1.0);
        assert_eq!(eval("10 - 4 - 3"), 3.0);
        assert_eq!(eval("f1 * f2 - -f2"), -9.0);
        assert_eq!(eval("1e-3 * 2E3 + .5"), 2.5);
        assert_eq!(eval("atan2d(1, -1)"), 135.0);
        assert_eq!(eval("sqrt(abs(f2) + 1) + ln(exp(0)) + log10(100)"), 4.0);
        assert_eq!(eval("g"), crate::memo::GRAVITY_M_S2);
        assert_eq!(eval("pi"), std::f64::consts::PI);
        assert!((eval("sind(30) + cosd(60) + tand(45)") - 2.0).abs() < 1e-15);
        assert!((eval("asin(1) + acos(1) + atan(1) - 3*pi/4")).abs() < 1e-15);
        assert!((eval("sin(pi/2) * cos(0) + tan(0) + atan2(0, 1)") - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_formula_over_frames_matches_the_commands_bit_for_bit() {
        let n = 1000; // three chunks and a tail, not a multiple of 4
        let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() * 3.0).collect();
        let d: Vec<f64> = (0..n).map(|i| i as f64 * 0.71 - 300.0).collect();
        let mut w = ws(&[(1, a), (2, d)]);
        w.point(3, n as i64 - 2).unwrap();
        w.calc(10, "f1*cosd(f2) - f1*sind(f2)").unwrap();
        w.cosfr(2, 11, true).unwrap();
        w.mult(1, 11, 11).unwrap();
        w.sinfr(2, 12, true).unwrap();
        w.mult(1, 12, 12).unwrap();
        w.sub(11, 12, 12).unwrap();
        assert!(w.values("t", 10).unwrap() == w.values("t", 12).unwrap());
        // The shared slot: one per frame and unit, whatever the use.
        let p = compile("sind(f2)*cosd(f2) + sin(f2) - cosd(f1) + sind(f2 + 0)").unwrap();
        assert_eq!(p.trig, [(0, true), (0, false), (1, true)]);
        w.calc(13, "sind(f2)*cosd(f2) + sin(f2) + cosd(f2 + 0) - cos(f1)")
            .unwrap();
        w.sinfr(2, 14, true).unwrap();
        w.cosfr(2, 15, true).unwrap();
        w.mult(14, 15, 14).unwrap();
        w.sinfr(2, 15, false).unwrap();
        w.add(14, 15, 14).unwrap();
        w.cosfr(2, 15, true).unwrap();
        w.add(14, 15, 14).unwrap();
        w.cosfr(1, 15, false).unwrap();
        w.sub(14, 15, 14).unwrap();
        assert!(w.values("t", 13).unwrap() == w.values("t", 14).unwrap());
        // Points outside the range are zero in a new destination.
        assert_eq!(w.frame(10).unwrap().values[..2], [0.0, 0.0]);
        assert_eq!(w.frame(10).unwrap().values.len(), n - 2);
    }

    #[test]
    fn errors_name_the_column_and_leave_the_destination_alone() {
        let mut w = ws(&[(1, vec![1.0, 0.0, 4.0]), (2, vec![5.0; 3])]);
        w.set_frame("test", 5, vec![7.0; 3]).unwrap();
        w.set_frame("test", 6, vec![1.0; 2]).unwrap();
        let cases = [
            ("f1 + ", "column 6 of the formula: expected a number"),
            ("f1 + (f2", "column 9 of the formula: expected ')'"),
            ("f1 $ 2", "column 4 of the formula: '$' is not part"),
            ("2 * foo(f1)", "column 5 of the formula: unknown name 'foo'"),
            (
                "f300 + 1",
                "column 1 of the formula: frame f300 does not exist",
            ),
            ("atan2(f1)", "column 9 of the formula: expected ','"),
            ("f1 f2", "column 4 of the formula: unexpected frame f2"),
            ("", "column 1 of the formula: the formula is empty"),
            ("pi(2)", "'pi' is a constant"),
            ("f3 + 1", "calc: frame 3 has never been written"),
            ("f6 * 2", "runs past the end of frame 6"),
            (
                "1 / f1 + 2",
                "point 2 of frame 5 would be inf: the operation at column 3",
            ),
            (
                "sqrt(f1 - 2)",
                "point 1 of frame 5 would be NaN: the operation at column 1",
            ),
        ];
        for (formula, expected) in cases {
            let err = w.calc(5, formula).unwrap_err().to_string();
            assert!(err.contains(expected), "{formula}: {err}");
            assert_eq!(w.frame(5).unwrap().values, [7.0; 3], "{formula}");
        }
        let long = "1+".repeat(MAX_FORMULA_CHARS / 2) + "1";
        assert!(w
            .calc(5, &long)
            .unwrap_err()
            .to_string()
            .contains("characters"));
        let ops = "+1".repeat(MAX_TAPE / 2 + 1);
        let err = w.calc(5, &format!("1{ops}")).unwrap_err().to_string();
        assert!(err.contains("operations"), "{err}");
        let deep = format!("{}f1{}", "f1+(".repeat(40), ")".repeat(40));
        let err = w.calc(5, &deep).unwrap_err().to_string();
        assert!(err.contains("deeper"), "{err}");
        // Frames of different steps are refused, as by add.
        w.setscale(2, 0.0, 0.5, "s").unwrap();
        let err = w.calc(5, "f1 + f2").unwrap_err().to_string();
        assert!(err.contains("different x steps"), "{err}");
        assert_eq!(w.frame(5).unwrap().values, [7.0; 3]);
    }
}
