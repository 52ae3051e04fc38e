//! Lines and statements: labels, comments, commands with their arguments,
//! assignments, `if` and `do` blocks.

use super::ast::{err, Arg, Expr, Line, Pos, Stmt, SyntaxError, Target};
use super::cursor::Cursor;
use super::expr::parse_whole_expr;
use super::names::{check_name, check_settable, is_ident_char};

/// Splits a line into its code and its `!` comment (outside quotes).
pub(super) fn split_comment(chars: &[char]) -> (usize, Option<String>) {
    let mut quoted = false;
    for (i, &c) in chars.iter().enumerate() {
        match c {
            '\'' => quoted = !quoted,
            '!' if !quoted => {
                let text: String = chars[i + 1..].iter().collect();
                return (i, Some(text.trim_end().to_string()));
            }
            _ => {}
        }
    }
    (chars.len(), None)
}

/// Reads every line of a classic file. A byte-order mark at its very start
/// is skipped (editors on Windows write one); lines end at LF or CR LF only.
pub fn parse_lines(text: &str) -> Result<Vec<Line>, SyntaxError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.lines()
        .enumerate()
        .map(|(k, l)| {
            let l = l.strip_suffix('\r').unwrap_or(l);
            check_characters(k + 1, l)?;
            parse_line(k + 1, l)
        })
        .collect()
}

/// Refuses every character that Rhai (or an editor, or a terminal) could
/// read as the end of a line or as nothing at all: the translation copies
/// comments and strings into Rhai text, where a lone CR ends a `//`
/// comment and would turn the rest of the line into code. So a classic
/// line holds no control character but tab, no Unicode line or paragraph
/// separator, and no invisible formatting character.
pub(super) fn check_characters(number: usize, line: &str) -> Result<(), SyntaxError> {
    for (i, c) in line.chars().enumerate() {
        if let Some(what) = forbidden_character(c) {
            return err(
                format!(
                    "{what} (U+{:04X}) inside a line: a classic line ends only at a newline (LF or CR LF) and holds no control or invisible character but tab; remove it",
                    c as u32
                ),
                Pos {
                    line: number,
                    col: i + 1,
                },
            );
        }
    }
    Ok(())
}

/// What a character no classic line may hold is, in words; `None` if allowed.
pub fn forbidden_character(c: char) -> Option<&'static str> {
    Some(match c {
        '\t' => return None,
        '\r' => "a carriage return (CR)",
        '\u{0b}' => "a vertical tab",
        '\u{0c}' => "a form feed",
        '\u{85}' => "a next-line character (NEL)",
        '\u{2028}' => "a Unicode line separator",
        '\u{2029}' => "a Unicode paragraph separator",
        '\u{feff}' => "a byte-order mark (one is accepted only as the file's first character)",
        '\u{200b}'..='\u{200f}'
        | '\u{202a}'..='\u{202e}'
        | '\u{2060}'..='\u{2064}'
        | '\u{2066}'..='\u{2069}' => "an invisible formatting character",
        c if c.is_control() => "a control character",
        _ => return None,
    })
}

pub(super) fn parse_line(number: usize, text: &str) -> Result<Line, SyntaxError> {
    let all: Vec<char> = text.chars().collect();
    let (code_end, comment) = split_comment(&all);
    let chars = &all[..code_end];
    let mut cur = Cursor {
        chars,
        i: 0,
        line: number,
    };
    let mut line = Line {
        number,
        label: None,
        stmt: None,
        comment,
    };
    cur.skip_blanks();
    // A label `L:` at the start of the line.
    let start = cur.i;
    let word = cur.word();
    if !word.is_empty() && cur.peek() == Some(':') {
        line.label = Some((word.to_ascii_lowercase(), cur.pos_at(start)));
        cur.i += 1;
        cur.skip_blanks();
    } else {
        cur.i = start;
    }
    if cur.peek().is_none() {
        return Ok(line);
    }
    line.stmt = Some(parse_stmt(&mut cur)?);
    Ok(line)
}

pub(super) fn parse_stmt(cur: &mut Cursor) -> Result<Stmt, SyntaxError> {
    let pos = cur.pos();
    let word = cur.word();
    if word.is_empty() {
        return err(
            format!(
                "a line starts with a command, a `name = value` assignment or a label `L:`, not `{}`",
                cur.peek().unwrap_or(' ')
            ),
            pos,
        );
    }
    let after_word = cur.i;
    cur.skip_blanks();
    if cur.peek() == Some('=') && cur.chars.get(cur.i + 1) != Some(&'=') {
        check_name(&word, "variable", pos)?;
        check_settable(&word, pos)?;
        cur.i += 1;
        let expr = parse_whole_expr(cur, true)?;
        return Ok(Stmt::Assign {
            name: word.to_ascii_lowercase(),
            pos,
            expr,
        });
    }
    cur.i = after_word;
    let keyword = word.to_ascii_lowercase();
    match keyword.as_str() {
        "macro" => {
            let words = words(cur);
            let Some((name, npos)) = words.first() else {
                return err("`macro` needs a name: `macro NAME p1 p2 …`", pos);
            };
            check_name(name, "macro", *npos)?;
            let mut params = Vec::new();
            for (p, ppos) in &words[1..] {
                check_name(p, "parameter", *ppos)?;
                check_settable(p, *ppos)?;
                if params.contains(&p.to_ascii_lowercase()) {
                    return err(format!("parameter `{p}` is named twice"), *ppos);
                }
                params.push(p.to_ascii_lowercase());
            }
            Ok(Stmt::Macro {
                name: name.to_ascii_lowercase(),
                params,
                pos,
            })
        }
        "end" => {
            let words = words(cur);
            if words.len() > 1 {
                return err("`end` takes one word, the macro's name", words[1].1);
            }
            Ok(Stmt::End {
                name: words.first().map(|(w, _)| w.to_ascii_lowercase()),
                pos,
            })
        }
        "continue" => Ok(Stmt::Continue {
            text: cur.rest().trim().to_string(),
        }),
        "exit" => {
            cur.skip_blanks();
            if cur.peek().is_some() {
                return err("`exit` takes nothing after it", cur.pos());
            }
            Ok(Stmt::Exit { pos })
        }
        "if" => parse_if(cur, pos),
        "do" => parse_do(cur, pos),
        _ => {
            let args = parse_args(cur)?;
            Ok(Stmt::Call {
                name: keyword,
                pos,
                args,
            })
        }
    }
}

/// Blank-separated words to the end of the line, with their places.
pub(super) fn words(cur: &mut Cursor) -> Vec<(String, Pos)> {
    let mut out = Vec::new();
    loop {
        cur.skip_blanks();
        if cur.peek().is_none() {
            return out;
        }
        let pos = cur.pos();
        let start = cur.i;
        while cur.peek().is_some_and(|c| c != ' ' && c != '\t') {
            cur.i += 1;
        }
        out.push((cur.chars[start..cur.i].iter().collect(), pos));
    }
}

/// `if expr L1 L2 L3`: the last three words are the targets, what lies
/// between `if` and them is the expression.
pub(super) fn parse_if(cur: &mut Cursor, pos: Pos) -> Result<Stmt, SyntaxError> {
    let start = cur.i;
    let all = words(cur);
    if all.len() < 4 {
        return err(
            "an arithmetic `if` is `if expr L1 L2 L3`: where to go when expr is negative, zero, positive (a label or `exit`)",
            pos,
        );
    }
    let target_words = &all[all.len() - 3..];
    let mut targets = Vec::new();
    for (w, tpos) in target_words {
        if w.eq_ignore_ascii_case("exit") {
            targets.push(Target::Exit);
        } else if w.chars().all(is_ident_char) {
            targets.push(Target::Label(w.to_ascii_lowercase(), *tpos));
        } else {
            return err(
                format!("`{w}` is not a label or `exit` (an `if` ends with three of them)"),
                *tpos,
            );
        }
    }
    let expr_end = target_words[0].1.col - 1;
    let mut sub = Cursor {
        chars: &cur.chars[..expr_end],
        i: start,
        line: cur.line,
    };
    let expr = parse_whole_expr(&mut sub, true)?;
    let targets: [Target; 3] = targets.try_into().expect("three targets");
    Ok(Stmt::If { expr, targets, pos })
}

/// `do L var e1 e2 [e3]`.
pub(super) fn parse_do(cur: &mut Cursor, pos: Pos) -> Result<Stmt, SyntaxError> {
    let all = words(cur);
    if !(4..=5).contains(&all.len()) {
        return err(
            "a loop is `do L var first last [step]`, ending at the line labelled L",
            pos,
        );
    }
    let (label, label_pos) = &all[0];
    if !label.chars().all(is_ident_char) {
        return err(format!("`{label}` is not a label"), *label_pos);
    }
    let (var, var_pos) = &all[1];
    check_name(var, "loop variable", *var_pos)?;
    check_settable(var, *var_pos)?;
    let exprs: Vec<Expr> = all[2..]
        .iter()
        .map(|(w, p)| expr_from_word(w, *p))
        .collect::<Result<_, _>>()?;
    let mut exprs = exprs.into_iter();
    Ok(Stmt::Do {
        label: label.to_ascii_lowercase(),
        label_pos: *label_pos,
        var: var.to_ascii_lowercase(),
        var_pos: *var_pos,
        from: exprs.next().expect("checked"),
        to: exprs.next().expect("checked"),
        step: exprs.next(),
        pos,
    })
}

pub(super) fn expr_from_word(word: &str, pos: Pos) -> Result<Expr, SyntaxError> {
    let chars: Vec<char> = word.chars().collect();
    let mut cur = Cursor {
        chars: &chars,
        i: 0,
        line: pos.line,
    };
    let mut e = parse_whole_expr(&mut cur, false)?;
    shift_expr(&mut e, pos.col - 1);
    Ok(e)
}

pub(super) fn shift_expr(e: &mut Expr, by: usize) {
    match e {
        Expr::Num { pos, .. } | Expr::Str { pos, .. } | Expr::Var { pos, .. } => pos.col += by,
        Expr::Elem { index, pos, .. } => {
            pos.col += by;
            shift_expr(index, by);
        }
        Expr::Neg { expr, pos } | Expr::Paren { expr, pos } => {
            pos.col += by;
            shift_expr(expr, by);
        }
        Expr::Bin {
            left, right, pos, ..
        } => {
            pos.col += by;
            shift_expr(left, by);
            shift_expr(right, by);
        }
    }
}

/// The arguments after a command name: the comma form (`readi2,2,'phi.mg2'`,
/// empty slots allowed) when a comma separates them, else blank-separated.
pub(super) fn parse_args(cur: &mut Cursor) -> Result<Vec<Arg>, SyntaxError> {
    cur.skip_blanks();
    if cur.peek() == Some(',') {
        cur.i += 1;
    }
    // Split at top-level commas, or blanks if there is no such comma.
    let (mut depth, mut quoted, mut comma) = (0i32, false, false);
    for &c in &cur.chars[cur.i..] {
        match c {
            '\'' => quoted = !quoted,
            '(' if !quoted => depth += 1,
            ')' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => comma = true,
            _ => {}
        }
    }
    let mut pieces: Vec<(usize, usize)> = Vec::new();
    let (mut depth, mut quoted, mut start) = (0i32, false, cur.i);
    let end = cur.chars.len();
    let mut i = cur.i;
    while i <= end {
        let c = cur.chars.get(i).copied();
        let split = match c {
            None => true,
            Some('\'') => {
                quoted = !quoted;
                false
            }
            Some('(') if !quoted => {
                depth += 1;
                false
            }
            Some(')') if !quoted => {
                depth -= 1;
                false
            }
            Some(',') => comma && !quoted && depth == 0,
            Some(' ' | '\t') => !comma && !quoted && depth == 0,
            _ => false,
        };
        if split {
            pieces.push((start, i));
            start = i + 1;
        }
        i += 1;
    }
    if quoted {
        return err("this string has no closing quote `'`", cur.pos_at(end));
    }
    let mut args = Vec::new();
    for (a, b) in pieces {
        let mut s = a;
        let mut e = b;
        while s < e && matches!(cur.chars[s], ' ' | '\t') {
            s += 1;
        }
        while e > s && matches!(cur.chars[e - 1], ' ' | '\t') {
            e -= 1;
        }
        let pos = cur.pos_at(s);
        if s == e {
            if comma {
                args.push(Arg { expr: None, pos });
            }
            continue;
        }
        let mut sub = Cursor {
            chars: &cur.chars[..e],
            i: s,
            line: cur.line,
        };
        let expr = parse_whole_expr(&mut sub, false)?;
        args.push(Arg {
            expr: Some(expr),
            pos,
        });
    }
    Ok(args)
}
