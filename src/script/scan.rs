//! The one string-and-comment-aware reading of Rhai source that the
//! session (a macro name after a `.`), the macro loader (words a macro uses
//! as variables) and the REPL (is the entry finished?) share, so the three
//! cannot disagree about what is code.
//!
//! Rhai's lexical rules followed here: `//` to the end of the line; `/* */`
//! nested; `"…"` and `'…'` with backslash escapes, ending at a newline that
//! is not escaped (Rhai reports the error; we stop there so the rest still
//! reads as code); back-tick strings span lines, take no escapes, and
//! `${ … }` inside them is code again, to its matching brace.

/// One character of code (outside comments and string contents), where it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CodeChar {
    /// Byte offset in the text.
    pub byte: usize,
    pub ch: char,
    /// 1-based line and column (in characters).
    pub line: usize,
    pub column: usize,
}

/// What was still open when the text ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Open {
    /// `( [ {` not yet closed (negative: more closed than opened).
    pub brackets: i64,
    /// Inside a block comment.
    pub comment: bool,
    /// Inside a back-tick string.
    pub backtick: bool,
}

impl Open {
    /// More input is needed before the text can parse.
    pub fn is_unfinished(&self) -> bool {
        self.brackets > 0 || self.comment || self.backtick
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum State {
    Code,
    /// Block comment, with its nesting depth.
    Comment(usize),
    /// `"` or `'` string.
    Quoted(char),
    Backtick,
}

/// The code characters of `text`, and what was open at its end.
pub fn code(text: &str) -> (Vec<CodeChar>, Open) {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let mut out = Vec::new();
    let mut open = Open::default();
    // Brace depth of each `${` interpolation we are inside, innermost last.
    let mut interpolations: Vec<i64> = Vec::new();
    let mut state = State::Code;
    let (mut line, mut column) = (1usize, 1usize);
    let mut i = 0;
    while i < chars.len() {
        let (byte, c) = chars[i];
        let next = chars.get(i + 1).map(|&(_, n)| n);
        let place = (line, column);
        // Characters this step reads (0: read this one again in the new state).
        let mut consumed = 1;
        match state {
            State::Code => match (c, next) {
                ('/', Some('/')) => {
                    while i + consumed < chars.len() && chars[i + consumed].1 != '\n' {
                        consumed += 1;
                    }
                }
                ('/', Some('*')) => {
                    state = State::Comment(1);
                    consumed = 2;
                }
                ('"' | '\'', _) => state = State::Quoted(c),
                ('`', _) => state = State::Backtick,
                _ => {
                    match c {
                        '(' | '[' | '{' => open.brackets += 1,
                        ')' | ']' | '}' => open.brackets -= 1,
                        _ => {}
                    }
                    if c == '}' {
                        if let Some(&depth) = interpolations.last() {
                            if open.brackets == depth {
                                // The end of `${ … }`: back into the string.
                                interpolations.pop();
                                state = State::Backtick;
                            }
                        }
                    }
                    if state == State::Code {
                        out.push(CodeChar {
                            byte,
                            ch: c,
                            line: place.0,
                            column: place.1,
                        });
                    }
                }
            },
            State::Comment(depth) => match (c, next) {
                ('/', Some('*')) => {
                    state = State::Comment(depth + 1);
                    consumed = 2;
                }
                ('*', Some('/')) => {
                    state = if depth == 1 {
                        State::Code
                    } else {
                        State::Comment(depth - 1)
                    };
                    consumed = 2;
                }
                _ => {}
            },
            State::Quoted(quote) => match c {
                '\\' => consumed = 2,
                // Read the newline again as code.
                '\n' => {
                    state = State::Code;
                    consumed = 0;
                }
                _ if c == quote => state = State::Code,
                _ => {}
            },
            State::Backtick => match (c, next) {
                ('`', _) => state = State::Code,
                ('$', Some('{')) => {
                    interpolations.push(open.brackets);
                    open.brackets += 1;
                    state = State::Code;
                    consumed = 2;
                }
                _ => {}
            },
        }
        for k in 0..consumed.min(chars.len() - i) {
            if chars[i + k].1 == '\n' {
                line += 1;
                column = 1;
            } else {
                column += 1;
            }
        }
        i += consumed;
    }
    open.comment = matches!(state, State::Comment(_));
    open.backtick = state == State::Backtick;
    (out, open)
}

/// Identifiers in `text` not followed by `(` (variables, parameters), with
/// the first line each appears on; comments, strings and `.field` names are
/// skipped.
pub fn words_not_called(text: &str) -> std::collections::HashMap<&str, usize> {
    let (code, _) = code(text);
    let mut words = std::collections::HashMap::new();
    let is_word = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let mut i = 0;
    while i < code.len() {
        let c = code[i];
        if !(c.ch.is_ascii_alphabetic() || c.ch == '_') {
            i += 1;
            continue;
        }
        // An identifier is a run of word characters adjacent in the text.
        let mut j = i + 1;
        while j < code.len() && is_word(code[j].ch) && code[j].byte == code[j - 1].byte + 1 {
            j += 1;
        }
        let end = code[j - 1].byte + 1;
        let after_dot = i > 0 && code[i - 1].ch == '.' && code[i - 1].byte + 1 == c.byte;
        let called = code[j..]
            .iter()
            .find(|n| !n.ch.is_whitespace())
            .is_some_and(|n| n.ch == '(');
        if !after_dot && !called {
            words.entry(&text[c.byte..end]).or_insert(c.line);
        }
        i = j;
    }
    words
}

/// The line, column and name of the first `.` (or `?.`) followed by a name
/// `is_macro` accepts, in code; `..` ranges are not dots.
pub fn find_dotted_macro(
    text: &str,
    is_macro: impl Fn(&str) -> bool,
) -> Option<(usize, usize, String)> {
    let (code, _) = code(text);
    let mut i = 0;
    while i < code.len() {
        let c = code[i];
        if c.ch != '.' {
            i += 1;
            continue;
        }
        if code.get(i + 1).is_some_and(|n| n.ch == '.') {
            // `..` or `..=`: a range.
            i += 2;
            continue;
        }
        let start = (i + 1..code.len()).find(|&j| !code[j].ch.is_whitespace())?;
        let mut j = start;
        while j < code.len()
            && (code[j].ch.is_alphanumeric() || code[j].ch == '_')
            && (j == start || code[j].byte == code[j - 1].byte + code[j - 1].ch.len_utf8())
        {
            j += 1;
        }
        if j > start {
            let end = code[j - 1].byte + code[j - 1].ch.len_utf8();
            let word = &text[code[start].byte..end];
            if is_macro(word) {
                return Some((c.line, c.column, word.to_string()));
            }
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn code_text(text: &str) -> String {
        code(text).0.iter().map(|c| c.ch).collect()
    }

    #[test]
    fn comments_nest_and_strings_hide_their_contents() {
        assert_eq!(code_text("a /* b /* c */ d */ e"), "a  e");
        assert_eq!(code_text("a // b ( c\nd"), "a \nd");
        assert_eq!(code_text(r#"x = "a \" ( b"; y"#), "x = ; y");
        assert_eq!(code_text("c = '('; d"), "c = ; d");
        // A quoted string ends at an unescaped newline (Rhai's error), not later.
        assert_eq!(code_text("s = \"open\nf(1)"), "s = \nf(1)");
    }

    #[test]
    fn backticks_span_lines_and_interpolations_are_code() {
        // No escapes in a back-tick string: the backslash does not hide the quote.
        assert_eq!(code_text("s = `a \\` b"), "s =  b");
        assert_eq!(code_text("s = `one\n(two`; x"), "s = ; x");
        assert_eq!(code_text("s = `v ${f(x)} w`;"), "s = f(x);");
        assert_eq!(code_text("s = `a ${ #{k: 1}.k } b`;"), "s =  #{k: 1}.k ;");
        let (_, open) = code("let s = `unfinished\n");
        assert!(open.backtick && open.is_unfinished());
    }

    #[test]
    fn what_is_left_open_at_the_end() {
        assert!(code("for i in 0..3 {").1.is_unfinished());
        assert!(code("f(1, /* a /* b */").1.comment);
        assert!(!code("f(1) /* a /* b */ c */").1.is_unfinished());
        assert!(!code("let s = \"(\";").1.is_unfinished());
        assert_eq!(code("f(1))").1.brackets, -1);
    }

    #[test]
    fn places_count_lines_and_characters() {
        let (c, _) = code("/* é\n */ x");
        assert_eq!((c[1].ch, c[1].line, c[1].column), ('x', 2, 5));
    }

    #[test]
    fn words_skip_calls_fields_comments_and_strings() {
        let w = words_not_called("let a = f(b); c.d; /* e */ \"g\" `h ${i}`\nj (k)");
        let mut names: Vec<_> = w.keys().copied().collect();
        names.sort();
        assert_eq!(names, ["a", "b", "c", "i", "k", "let"]);
        assert_eq!(w["a"], 1);
    }

    #[test]
    fn a_macro_after_a_dot_is_found_outside_strings_and_comments() {
        let is = |w: &str| w == "accs";
        assert_eq!(
            find_dotted_macro("x.accs(1)", is),
            Some((1, 2, "accs".into()))
        );
        assert_eq!(
            find_dotted_macro("x. /* c */ accs()", is),
            Some((1, 2, "accs".into()))
        );
        assert_eq!(find_dotted_macro("\"x.accs\"; 0..accs", is), None);
        assert_eq!(find_dotted_macro("/* /* x.accs */ */", is), None);
        assert_eq!(
            find_dotted_macro("`${x.accs}`", is),
            Some((1, 5, "accs".into()))
        );
        assert_eq!(find_dotted_macro("x.accsx()", is), None);
    }
}
