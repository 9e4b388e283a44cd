//! Whitespace tokenising of text formats with line tracking.

use super::error::{shorten, FormatErrorKind, Location, MeshIoError};
use super::MeshFormat;

/// A token stream over a byte slice, tracking 1-based line numbers.
pub(crate) struct Lexer<'a> {
    data: &'a [u8],
    pos: usize,
    line: u64,
    format: MeshFormat,
}

pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

impl<'a> Lexer<'a> {
    pub(crate) fn new(data: &'a [u8], format: MeshFormat, first_line: u64) -> Self {
        Self {
            data,
            pos: 0,
            line: first_line,
            format,
        }
    }

    /// The line of the last token returned (or of the current position).
    pub(crate) fn line(&self) -> u64 {
        self.line
    }

    /// Bytes not yet consumed.
    pub(crate) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// The next whitespace-separated token, or `None` at the end.
    pub(crate) fn next_token(&mut self) -> Option<&'a [u8]> {
        while let Some(&b) = self.data.get(self.pos) {
            if !is_space(b) {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= self.data.len() {
            return None;
        }
        let start = self.pos;
        while let Some(&b) = self.data.get(self.pos) {
            if is_space(b) {
                break;
            }
            self.pos += 1;
        }
        Some(&self.data[start..self.pos])
    }

    /// Skip to the start of the next line.
    pub(crate) fn skip_line(&mut self) {
        while let Some(&b) = self.data.get(self.pos) {
            self.pos += 1;
            if b == b'\n' {
                self.line += 1;
                return;
            }
        }
    }

    /// An error at the current line.
    pub(crate) fn error(&self, kind: FormatErrorKind) -> MeshIoError {
        MeshIoError::format(self.format, Location::Line(self.line), kind)
    }

    /// The next token, which must exist.
    pub(crate) fn expect_token(&mut self, what: &str) -> Result<&'a [u8], MeshIoError> {
        match self.next_token() {
            Some(t) => Ok(t),
            None => Err(self.error(FormatErrorKind::UnexpectedEof {
                what: what.to_owned(),
            })),
        }
    }

    /// The next token, which must equal `keyword` (ASCII case-insensitively).
    pub(crate) fn expect_keyword(&mut self, keyword: &str) -> Result<(), MeshIoError> {
        let t = self.expect_token(&format!("'{keyword}'"))?;
        if t.eq_ignore_ascii_case(keyword.as_bytes()) {
            Ok(())
        } else {
            Err(self.error(FormatErrorKind::Unexpected {
                expected: format!("'{keyword}'"),
                found: shorten(t),
            }))
        }
    }

    /// The next token as a number.
    pub(crate) fn expect_f64(&mut self, what: &'static str) -> Result<f64, MeshIoError> {
        let t = self.expect_token(what)?;
        parse_f64(t).ok_or_else(|| {
            self.error(FormatErrorKind::BadNumber {
                token: shorten(t),
                what,
            })
        })
    }
}

/// Parse a decimal floating-point token (accepts `nan`/`inf`, which callers reject).
pub(crate) fn parse_f64(t: &[u8]) -> Option<f64> {
    std::str::from_utf8(t).ok()?.parse::<f64>().ok()
}

/// Parse a decimal integer token (an optional sign, digits).
pub(crate) fn parse_i64(t: &[u8]) -> Option<i64> {
    std::str::from_utf8(t).ok()?.parse::<i64>().ok()
}
