//! The classic syntax's tree: places, errors, expressions, statements and
//! lines, each node with its 1-based line and column.

/// A place in the classic file: 1-based line and column (characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pos {
    pub line: usize,
    pub col: usize,
}

/// A syntax error at a place.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    pub message: String,
    pub pos: Pos,
}

pub(super) fn err<T>(message: impl Into<String>, pos: Pos) -> Result<T, SyntaxError> {
    Err(SyntaxError {
        message: message.into(),
        pos,
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
    pub(super) fn precedence(self) -> u8 {
        match self {
            BinOp::Add | BinOp::Sub => 1,
            BinOp::Mul | BinOp::Div => 2,
        }
    }
}

/// An expression: MAGIC's arithmetic on numbers, variables and array elements.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number as written (`.0082`, `2048`, `1.5e-3`); `int` when written
    /// without a point or exponent.
    Num {
        value: f64,
        int: bool,
        pos: Pos,
    },
    Str {
        text: String,
        pos: Pos,
    },
    Var {
        name: String,
        pos: Pos,
    },
    /// `a(n)`: element n (from 1) of an array made by `frar`.
    Elem {
        array: String,
        index: Box<Expr>,
        pos: Pos,
    },
    Neg {
        expr: Box<Expr>,
        pos: Pos,
    },
    Bin {
        op: BinOp,
        left: Box<Expr>,
        right: Box<Expr>,
        pos: Pos,
    },
    Paren {
        expr: Box<Expr>,
        pos: Pos,
    },
}

impl Expr {
    pub fn pos(&self) -> Pos {
        match self {
            Expr::Num { pos, .. }
            | Expr::Str { pos, .. }
            | Expr::Var { pos, .. }
            | Expr::Elem { pos, .. }
            | Expr::Neg { pos, .. }
            | Expr::Bin { pos, .. }
            | Expr::Paren { pos, .. } => *pos,
        }
    }
}

/// Where an arithmetic `if` goes.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    Exit,
    Label(String, Pos),
}

/// One argument slot of a command; `None` for an empty comma slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    pub expr: Option<Expr>,
    pub pos: Pos,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    Assign {
        name: String,
        pos: Pos,
        expr: Expr,
    },
    /// A command or macro call; `name` is lower-cased.
    Call {
        name: String,
        pos: Pos,
        args: Vec<Arg>,
    },
    If {
        expr: Expr,
        targets: [Target; 3],
        pos: Pos,
    },
    Do {
        label: String,
        label_pos: Pos,
        var: String,
        var_pos: Pos,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
        pos: Pos,
    },
    /// `continue`, with the text after it (the listing's margin notes).
    Continue {
        text: String,
    },
    Exit {
        pos: Pos,
    },
    Macro {
        name: String,
        params: Vec<String>,
        pos: Pos,
    },
    End {
        name: Option<String>,
        pos: Pos,
    },
}

/// One line of a classic file.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub number: usize,
    pub label: Option<(String, Pos)>,
    pub stmt: Option<Stmt>,
    /// A `!` comment: the whole line, or after the statement.
    pub comment: Option<String>,
}
