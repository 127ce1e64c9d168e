//! A byte cursor for the text (and mixed text/binary) formats that knows its line.

use super::error::{MeshIoError, Result};
use std::path::Path;

pub struct Cursor<'a> {
    pub data: &'a [u8],
    pub pos: usize,
    pub line: usize,
    pub file: &'a Path,
}

impl<'a> Cursor<'a> {
    pub fn new(file: &'a Path, data: &'a [u8]) -> Self {
        Cursor {
            data,
            pos: 0,
            line: 1,
            file,
        }
    }

    /// An error at the current line.
    pub fn err(&self, msg: impl std::fmt::Display) -> MeshIoError {
        MeshIoError::at_line(self.file.display(), self.line, msg)
    }

    pub fn skip_ws(&mut self) {
        while let Some(&c) = self.data.get(self.pos) {
            if c == b'\n' {
                self.line += 1;
            } else if !c.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
    }

    /// The next whitespace-separated token, or `None` at the end.
    pub fn token(&mut self) -> Option<&'a [u8]> {
        self.skip_ws();
        let start = self.pos;
        while let Some(&c) = self.data.get(self.pos) {
            if c.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.data[start..self.pos])
    }

    pub fn expect_token(&mut self, what: &str) -> Result<&'a [u8]> {
        self.token()
            .ok_or_else(|| self.err(format!("unexpected end of file, expected {what}")))
    }

    pub fn str_token(&mut self, what: &str) -> Result<&'a str> {
        let t = self.expect_token(what)?;
        std::str::from_utf8(t)
            .map_err(|_| self.err(format!("expected {what}, found non-UTF-8 bytes")))
    }

    pub fn f64(&mut self, what: &str) -> Result<f64> {
        let t = self.str_token(what)?;
        t.parse::<f64>()
            .map_err(|_| self.err(format!("expected {what} (a number), found `{t}`")))
    }

    pub fn f32(&mut self, what: &str) -> Result<f32> {
        let t = self.str_token(what)?;
        t.parse::<f32>()
            .map_err(|_| self.err(format!("expected {what} (a number), found `{t}`")))
    }

    pub fn i64(&mut self, what: &str) -> Result<i64> {
        let t = self.str_token(what)?;
        t.parse::<i64>()
            .map_err(|_| self.err(format!("expected {what} (an integer), found `{t}`")))
    }

    /// A count: a non-negative integer no larger than `max`.
    pub fn count(&mut self, what: &str, max: usize) -> Result<usize> {
        let v = self.i64(what)?;
        if v < 0 {
            return Err(self.err(format!("{what} is negative ({v})")));
        }
        if v as u64 > max as u64 {
            return Err(self.err(format!(
                "{what} = {v} is too large (at most {max} fit in the file)"
            )));
        }
        Ok(v as usize)
    }

    /// The rest of the current line (without the newline), advancing past it.
    pub fn rest_of_line(&mut self) -> &'a [u8] {
        let start = self.pos;
        while let Some(&c) = self.data.get(self.pos) {
            self.pos += 1;
            if c == b'\n' {
                self.line += 1;
                let end = if self.pos >= 2 && self.data[self.pos - 2] == b'\r' {
                    self.pos - 2
                } else {
                    self.pos - 1
                };
                return &self.data[start..end];
            }
        }
        &self.data[start..]
    }

    pub fn at_end(&mut self) -> bool {
        self.skip_ws();
        self.pos >= self.data.len()
    }
}
