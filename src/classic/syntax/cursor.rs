//! A cursor over the characters of one line.

use super::ast::Pos;
use super::names::is_ident_char;

/// The characters of one line, with a cursor.
pub(super) struct Cursor<'a> {
    pub(super) chars: &'a [char],
    pub(super) i: usize,
    pub(super) line: usize,
}

impl<'a> Cursor<'a> {
    pub(super) fn pos_at(&self, i: usize) -> Pos {
        Pos {
            line: self.line,
            col: i + 1,
        }
    }
    pub(super) fn pos(&self) -> Pos {
        self.pos_at(self.i)
    }
    pub(super) fn peek(&self) -> Option<char> {
        self.chars.get(self.i).copied()
    }
    pub(super) fn skip_blanks(&mut self) {
        while self.peek().is_some_and(|c| c == ' ' || c == '\t') {
            self.i += 1;
        }
    }
    pub(super) fn word(&mut self) -> String {
        let start = self.i;
        while self.peek().is_some_and(is_ident_char) {
            self.i += 1;
        }
        self.chars[start..self.i].iter().collect()
    }
    pub(super) fn rest(&self) -> String {
        self.chars[self.i..].iter().collect()
    }
}
