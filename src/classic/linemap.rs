//! Where each piece of translated Rhai came from in the `.mac` file.
//!
//! The text a session compiles for a classic macro is the translation
//! followed by a trailer of `//@` comment lines (Rhai skips them): the
//! classic file's name, for each Rhai line the classic line and a column
//! map (Rhai column → classic column, one pair per token), and the classic
//! lines themselves. `script::error` reads the trailer back, so an error
//! in translated code is reported at the `.mac` file's line and column,
//! with the `.mac` line and a caret, like any Rhai error. The trailer lives
//! in the compiled text itself, so no state is kept beside the session.

use std::collections::HashMap;

const FILE: &str = "//@classic-file ";
const MAP: &str = "//@classic-map ";
const SRC: &str = "//@classic-src ";

/// One Rhai line's origin.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LineOrigin {
    /// The classic line (1-based).
    pub line: usize,
    /// (Rhai column, classic column) for each token, Rhai columns rising.
    pub cols: Vec<(usize, usize)>,
}

/// The origins of a translated text, Rhai line by Rhai line.
#[derive(Debug, Clone, Default)]
pub struct LineMap {
    /// Indexed by Rhai line - 1; `None` for generated lines (braces).
    pub lines: Vec<Option<LineOrigin>>,
}

impl LineMap {
    /// The trailer to append to the Rhai text.
    pub fn trailer(&self, file: &str, classic_text: &str) -> String {
        let mut out = format!("\n{FILE}{}\n", file.replace('\n', " "));
        let classic: Vec<&str> = classic_text.lines().collect();
        let mut used = Vec::new();
        for (i, origin) in self.lines.iter().enumerate() {
            let Some(o) = origin else { continue };
            let cols: Vec<String> = o.cols.iter().map(|(r, c)| format!("{r}:{c}")).collect();
            out.push_str(&format!("{MAP}{} {} {}\n", i + 1, o.line, cols.join(",")));
            if !used.contains(&o.line) {
                used.push(o.line);
            }
        }
        used.sort_unstable();
        for line in used {
            if let Some(text) = classic.get(line - 1) {
                out.push_str(&format!("{SRC}{line} {}\n", text.trim_end_matches('\r')));
            }
        }
        out
    }
}

/// A place in a compiled text mapped back to the classic file: the file,
/// line and column there, and that line's text. `None` when `text` holds
/// no trailer (a Rhai script) or the line is not mapped.
pub fn remap(text: &str, line: usize, col: usize) -> Option<(String, usize, usize, String)> {
    let start = text.rfind(&format!("\n{FILE}"))?;
    let trailer = &text[start + 1..];
    let mut file = None;
    let mut best: Option<(usize, LineOrigin)> = None;
    let mut sources: HashMap<usize, &str> = HashMap::new();
    for l in trailer.lines() {
        if let Some(f) = l.strip_prefix(FILE) {
            file = Some(f.to_string());
        } else if let Some(m) = l.strip_prefix(MAP) {
            let mut parts = m.splitn(3, ' ');
            let rhai: usize = parts.next()?.parse().ok()?;
            let classic: usize = parts.next()?.parse().ok()?;
            let cols = parts
                .next()
                .unwrap_or("")
                .split(',')
                .filter_map(|p| {
                    let (r, c) = p.split_once(':')?;
                    Some((r.parse().ok()?, c.parse().ok()?))
                })
                .collect();
            // The nearest mapped line at or before the one asked for.
            if rhai <= line && best.as_ref().is_none_or(|(b, _)| *b < rhai) {
                best = Some((
                    rhai,
                    LineOrigin {
                        line: classic,
                        cols,
                    },
                ));
            }
        } else if let Some(s) = l.strip_prefix(SRC) {
            let (n, t) = s.split_once(' ').unwrap_or((s, ""));
            if let Ok(n) = n.parse() {
                sources.insert(n, t);
            }
        }
    }
    let (rhai_line, origin) = best?;
    let classic_col = if rhai_line == line {
        origin
            .cols
            .iter()
            .take_while(|(r, _)| *r <= col)
            .last()
            .or(origin.cols.first())
            .map_or(1, |(_, c)| *c)
    } else {
        origin.cols.first().map_or(1, |(_, c)| *c)
    };
    let source = sources.get(&origin.line).copied().unwrap_or("").to_string();
    Some((file?, origin.line, classic_col, source))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_place_maps_to_the_token_it_falls_in() {
        let map = LineMap {
            lines: vec![
                None,
                Some(LineOrigin {
                    line: 4,
                    cols: vec![(1, 3), (6, 8), (10, 12)],
                }),
            ],
        };
        let text = format!(
            "{{\naddc(1, 2, 3);\n}}{}",
            map.trailer("m.mac", "a\nb\nc\n  addc 1 2 3\n")
        );
        assert_eq!(
            remap(&text, 2, 7),
            Some(("m.mac".into(), 4, 8, "  addc 1 2 3".into()))
        );
        assert_eq!(remap(&text, 2, 1).unwrap().2, 3);
        // A generated line after it reports the statement before.
        assert_eq!(remap(&text, 3, 1).unwrap().1, 4);
        assert_eq!(remap(&text, 1, 1), None);
        assert_eq!(remap("let x = 1;", 1, 1), None);
    }
}
