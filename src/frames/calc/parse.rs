//! The formula's parser: tokens, then recursive descent into the tape.

use super::tape::*;
use crate::frames::{frame_number, FrameError, FrameResult};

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
                                crate::frames::MAX_FRAMES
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
