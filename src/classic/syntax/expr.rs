//! Classic values (arithmetic, strings, element indices) read by
//! precedence climbing, their nesting bounded.

use super::ast::{err, BinOp, Expr, Pos, SyntaxError};
use super::cursor::Cursor;
use super::names::{check_name, is_ident_char, is_ident_start};

/// An expression filling the rest of the cursor's text.
pub(super) fn parse_whole_expr(cur: &mut Cursor, blanks: bool) -> Result<Expr, SyntaxError> {
    let mut p = ExprParser {
        cur,
        blanks,
        level: 0,
    };
    p.skip();
    if p.cur.peek().is_none() {
        return err("a value is missing here", p.cur.pos());
    }
    let (e, _) = p.expr()?;
    p.skip();
    if let Some(c) = p.cur.peek() {
        let hint = if c == ' ' || c == '\t' {
            " (no blanks inside an argument's arithmetic)"
        } else {
            ""
        };
        return err(format!("unexpected `{c}` in this value{hint}"), p.cur.pos());
    }
    Ok(e)
}

/// The deepest a classic value may nest: parentheses, signs, operators
/// and element indices together. The memo's values nest 5 deep; a bound
/// keeps the reader's recursion (and the Rhai it writes, which Rhai's own
/// parser limits to `script::MAX_EXPR_DEPTH` with the blocks around it)
/// far from the native stack's end.
pub const MAX_EXPR_DEPTH: usize = 32;

pub(super) fn too_deep<T>(pos: Pos) -> Result<T, SyntaxError> {
    err(
        format!("this value nests more than {MAX_EXPR_DEPTH} deep (parentheses, signs, operators and indices together): split it into several assignments"),
        pos,
    )
}

/// An expression and the depth of its tree.
pub(super) type Parsed = (Expr, usize);

pub(super) struct ExprParser<'c, 'a> {
    cur: &'c mut Cursor<'a>,
    blanks: bool,
    /// Parentheses, signs and indices open around the cursor.
    level: usize,
}

impl ExprParser<'_, '_> {
    fn skip(&mut self) {
        if self.blanks {
            self.cur.skip_blanks();
        }
    }

    fn expr(&mut self) -> Result<Parsed, SyntaxError> {
        self.binary(1)
    }

    /// One more level of nesting at `pos`, refused past the limit.
    fn enter(&mut self, pos: Pos) -> Result<(), SyntaxError> {
        self.level += 1;
        if self.level > MAX_EXPR_DEPTH {
            return too_deep(pos);
        }
        Ok(())
    }

    fn binary(&mut self, min: u8) -> Result<Parsed, SyntaxError> {
        let (mut left, mut depth) = self.unary()?;
        loop {
            self.skip();
            let op = match self.cur.peek() {
                Some('+') => BinOp::Add,
                Some('-') => BinOp::Sub,
                Some('*') if self.cur.chars.get(self.cur.i + 1) == Some(&'*') => {
                    return err(
                        "`**` (a power) is not part of MAGIC's arithmetic here",
                        self.cur.pos(),
                    )
                }
                Some('*') => BinOp::Mul,
                Some('/') => BinOp::Div,
                _ => return Ok((left, depth)),
            };
            if op.precedence() < min {
                return Ok((left, depth));
            }
            let pos = self.cur.pos();
            self.cur.i += 1;
            let (right, right_depth) = self.binary(op.precedence() + 1)?;
            // A chain `a+b+c+…` nests to the left: one level an operator.
            depth = 1 + depth.max(right_depth);
            if self.level + depth > MAX_EXPR_DEPTH {
                return too_deep(pos);
            }
            left = Expr::Bin {
                op,
                left: Box::new(left),
                right: Box::new(right),
                pos,
            };
        }
    }

    fn unary(&mut self) -> Result<Parsed, SyntaxError> {
        self.skip();
        let pos = self.cur.pos();
        match self.cur.peek() {
            Some(c @ ('-' | '+')) => {
                self.cur.i += 1;
                self.enter(pos)?;
                let (expr, depth) = self.unary()?;
                self.level -= 1;
                if c == '+' {
                    return Ok((expr, depth));
                }
                Ok((
                    Expr::Neg {
                        expr: Box::new(expr),
                        pos,
                    },
                    depth + 1,
                ))
            }
            _ => self.primary(),
        }
    }

    fn primary(&mut self) -> Result<Parsed, SyntaxError> {
        self.skip();
        let pos = self.cur.pos();
        match self.cur.peek() {
            None => err("a value is missing after this", pos),
            Some('(') => {
                self.cur.i += 1;
                self.enter(pos)?;
                let (expr, depth) = self.expr()?;
                self.level -= 1;
                self.skip();
                if self.cur.peek() != Some(')') {
                    return err("`(` without its `)`", pos);
                }
                self.cur.i += 1;
                Ok((
                    Expr::Paren {
                        expr: Box::new(expr),
                        pos,
                    },
                    depth + 1,
                ))
            }
            Some('\'') => {
                self.cur.i += 1;
                let mut text = String::new();
                loop {
                    match self.cur.peek() {
                        None => return err("this string has no closing quote `'`", pos),
                        Some('\'') if self.cur.chars.get(self.cur.i + 1) == Some(&'\'') => {
                            text.push('\'');
                            self.cur.i += 2;
                        }
                        Some('\'') => {
                            self.cur.i += 1;
                            break;
                        }
                        Some(c) => {
                            text.push(c);
                            self.cur.i += 1;
                        }
                    }
                }
                Ok((Expr::Str { text, pos }, 1))
            }
            Some(c) if c.is_ascii_digit() || c == '.' => Ok((self.number()?, 1)),
            Some(c) if is_ident_start(c) => {
                let name = self.cur.word();
                if self.cur.peek() == Some('(') {
                    self.cur.i += 1;
                    self.enter(pos)?;
                    let (index, depth) = self.expr()?;
                    self.level -= 1;
                    self.skip();
                    if self.cur.peek() != Some(')') {
                        return err(format!("`{name}(` without its `)`"), pos);
                    }
                    self.cur.i += 1;
                    check_name(&name, "array", pos)?;
                    return Ok((
                        Expr::Elem {
                            array: name.to_ascii_lowercase(),
                            index: Box::new(index),
                            pos,
                        },
                        depth + 1,
                    ));
                }
                check_name(&name, "variable", pos)?;
                Ok((
                    Expr::Var {
                        name: name.to_ascii_lowercase(),
                        pos,
                    },
                    1,
                ))
            }
            Some(c) => err(format!("`{c}` cannot start a value"), pos),
        }
    }

    fn number(&mut self) -> Result<Expr, SyntaxError> {
        let pos = self.cur.pos();
        let start = self.cur.i;
        let mut int = true;
        while self.cur.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.cur.i += 1;
        }
        if self.cur.peek() == Some('.') {
            int = false;
            self.cur.i += 1;
            while self.cur.peek().is_some_and(|c| c.is_ascii_digit()) {
                self.cur.i += 1;
            }
        }
        // An exponent: e, E, or Fortran's d/D for double precision.
        if self.cur.peek().is_some_and(|c| "eEdD".contains(c)) {
            let save = self.cur.i;
            self.cur.i += 1;
            if self.cur.peek().is_some_and(|c| c == '+' || c == '-') {
                self.cur.i += 1;
            }
            if self.cur.peek().is_some_and(|c| c.is_ascii_digit()) {
                int = false;
                while self.cur.peek().is_some_and(|c| c.is_ascii_digit()) {
                    self.cur.i += 1;
                }
            } else {
                self.cur.i = save;
            }
        }
        let text: String = self.cur.chars[start..self.cur.i]
            .iter()
            .map(|&c| if c == 'd' || c == 'D' { 'e' } else { c })
            .collect();
        if self.cur.peek().is_some_and(is_ident_char) {
            return err(
                format!("`{text}` runs into a name: put an operator between them"),
                self.cur.pos(),
            );
        }
        let value: f64 = match text.parse() {
            Ok(v) if text != "." => v,
            _ => return err(format!("`{text}` is not a number"), pos),
        };
        if !value.is_finite() {
            return err(format!("`{text}` is too large a number"), pos);
        }
        let int = int && value.abs() < 9.0e15;
        Ok(Expr::Num { value, int, pos })
    }
}
