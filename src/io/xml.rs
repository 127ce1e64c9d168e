//! The small XML tag reader of the VTK XML formats: tags and quoted attributes with the
//! five predefined entities, nothing else (no DTD, no namespaces, no CDATA).

use super::error::{MeshIoError, Result};
use std::path::Path;

/// One tag: `<name attr="…">`, `</name>` or `<name/>`.
pub(super) struct Tag<'a> {
    pub name: &'a str,
    attrs: Vec<(&'a str, String)>,
    /// Byte offset after `>`.
    pub end: usize,
    pub closing: bool,
    pub self_closing: bool,
}

impl Tag<'_> {
    /// The (unescaped) value of attribute `k`.
    pub fn attr(&self, k: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, _)| *n == k)
            .map(|(_, v)| v.as_str())
    }
}

/// The 1-based line of byte `at`.
pub(super) fn line_of(data: &[u8], at: usize) -> usize {
    1 + data[..at.min(data.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Parses the tag starting at `at` (a `<`).
pub(super) fn parse_tag<'a>(path: &Path, xml: &'a [u8], at: usize) -> Result<Tag<'a>> {
    let err = |msg: &str| MeshIoError::at_line(path.display(), line_of(xml, at), msg.to_string());
    let close = xml[at..]
        .iter()
        .position(|&b| b == b'>')
        .ok_or_else(|| err("unterminated tag"))?
        + at;
    let inner = std::str::from_utf8(&xml[at + 1..close]).map_err(|_| err("tag is not UTF-8"))?;
    let closing = inner.starts_with('/');
    let self_closing = inner.ends_with('/');
    let body = inner.trim_start_matches('/').trim_end_matches('/');
    let name_end = body
        .find(|c: char| c.is_ascii_whitespace())
        .unwrap_or(body.len());
    let name = &body[..name_end];
    let mut attrs = Vec::new();
    let mut rest = &body[name_end..];
    loop {
        rest = rest.trim_start();
        if rest.is_empty() {
            break;
        }
        let eq = rest.find('=').ok_or_else(|| err("malformed attribute"))?;
        let key = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let q = after
            .chars()
            .next()
            .ok_or_else(|| err("malformed attribute"))?;
        if q != '"' && q != '\'' {
            return Err(err("attribute value is not quoted"));
        }
        let endq = after[1..]
            .find(q)
            .ok_or_else(|| err("unterminated attribute value"))?
            + 1;
        attrs.push((key, unescape(&after[1..endq])));
        rest = &after[endq + 1..];
    }
    Ok(Tag {
        name,
        attrs,
        end: close + 1,
        closing,
        self_closing,
    })
}
