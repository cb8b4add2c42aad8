//! A small pull reader for the XML of 3MF parts (the model and the relationships): start and end
//! tags with the byte spans of their attribute values, so a writer can replace one number in
//! place. It refuses what 3MF forbids and what hostile files use: DTDs (and so every entity
//! declaration, external or expanding), mismatched or unclosed tags, nesting past a fixed depth.

use super::super::common::Span;
use super::{err, Result};

/// Deepest element nesting accepted (a 3MF model nests six levels; extensions add a few).
pub(crate) const MAX_DEPTH: usize = 64;

/// One attribute of the current start tag: its local name (prefix dropped) and the span of its
/// value between the quotes, undecoded.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Attr {
    pub name: Span,
    pub value: Span,
}

/// What [`Reader::next`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Event {
    /// A start tag (its attributes are in [`Reader::attrs`]); `empty` for `<a/>`.
    Start { local: Span, empty: bool },
    /// An end tag.
    End,
    /// The end of the document, every tag closed.
    Eof,
}

/// Pull reader over a part's bytes.
pub(crate) struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
    /// The attributes of the last start tag.
    pub attrs: Vec<Attr>,
    /// Qualified names of the open elements.
    open: Vec<Span>,
    root_done: bool,
    part: &'a str,
}

fn find(b: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    b.get(from..)?.windows(pat.len()).position(|w| w == pat).map(|p| p + from)
}

fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\r' | b'\n')
}

/// The local part of a qualified name span (after the last ':').
fn local(b: &[u8], s: Span) -> Span {
    match b[s.start..s.end].iter().rposition(|&c| c == b':') {
        Some(k) => Span::new(s.start + k + 1, s.end),
        None => s,
    }
}

impl<'a> Reader<'a> {
    /// A reader over `b`, the part named `part` (for messages).
    pub fn new(b: &'a [u8], part: &'a str) -> Self {
        Reader { b, pos: 0, attrs: Vec::new(), open: Vec::new(), root_done: false, part }
    }

    /// The bytes of a span.
    pub fn text(&self, s: Span) -> &'a [u8] {
        &self.b[s.start..s.end]
    }

    /// The value span of the attribute whose local name is `name`.
    pub fn attr(&self, name: &[u8]) -> Option<Span> {
        self.attrs.iter().find(|a| self.text(a.name) == name).map(|a| a.value)
    }

    fn bad(&self, what: impl std::fmt::Display) -> super::MeshmarkError {
        let line = 1 + self.b[..self.pos.min(self.b.len())].iter().filter(|&&c| c == b'\n').count();
        err(format!("the part '{}' is not well-formed XML (line {line}: {what})", self.part))
    }

    /// The next tag.
    pub fn next(&mut self) -> Result<Event> {
        loop {
            let Some(lt) = self.b[self.pos..].iter().position(|&c| c == b'<').map(|k| k + self.pos) else {
                self.pos = self.b.len();
                if let Some(&open) = self.open.last() {
                    let name = String::from_utf8_lossy(self.text(open)).into_owned();
                    return Err(self.bad(format!("the file ends inside <{name}> (truncated?)")));
                }
                return Ok(Event::Eof);
            };
            self.pos = lt;
            let rest = &self.b[lt..];
            if rest.starts_with(b"<?") {
                self.pos = find(self.b, lt + 2, b"?>").ok_or_else(|| self.bad("unterminated <?"))? + 2;
            } else if rest.starts_with(b"<!--") {
                self.pos = find(self.b, lt + 4, b"-->").ok_or_else(|| self.bad("unterminated comment"))? + 3;
            } else if rest.starts_with(b"<![CDATA[") {
                self.pos = find(self.b, lt + 9, b"]]>").ok_or_else(|| self.bad("unterminated CDATA"))? + 3;
            } else if rest.starts_with(b"<!") {
                return Err(err(format!(
                    "the part '{}' has a DTD or entity declaration (<!DOCTYPE>), which 3MF does not allow; refused \
                     (entities can expand without bound or read other files)",
                    self.part
                )));
            } else if rest.starts_with(b"</") {
                return self.end_tag();
            } else {
                return self.start_tag();
            }
        }
    }

    fn name_end(&self, from: usize) -> usize {
        let mut at = from;
        while at < self.b.len() && !is_space(self.b[at]) && !matches!(self.b[at], b'/' | b'>' | b'=' | b'<') {
            at += 1;
        }
        at
    }

    fn skip_space(&mut self) {
        while self.pos < self.b.len() && is_space(self.b[self.pos]) {
            self.pos += 1;
        }
    }

    fn end_tag(&mut self) -> Result<Event> {
        let start = self.pos + 2;
        let end = self.name_end(start);
        self.pos = end;
        self.skip_space();
        if self.b.get(self.pos) != Some(&b'>') {
            return Err(self.bad("an end tag without '>'"));
        }
        self.pos += 1;
        let name = &self.b[start..end];
        match self.open.pop() {
            Some(open) if self.text(open) == name => {
                self.root_done = self.open.is_empty();
                Ok(Event::End)
            }
            Some(open) => {
                let (o, n) = (String::from_utf8_lossy(self.text(open)).into_owned(), String::from_utf8_lossy(name));
                Err(self.bad(format!("</{n}> closes <{o}>")))
            }
            None => Err(self.bad("an end tag after the root element closed")),
        }
    }

    fn start_tag(&mut self) -> Result<Event> {
        let start = self.pos + 1;
        let end = self.name_end(start);
        if end == start {
            return Err(self.bad("a '<' that starts no tag"));
        }
        let qname = Span::new(start, end);
        self.pos = end;
        self.attrs.clear();
        loop {
            self.skip_space();
            match self.b.get(self.pos) {
                None => return Err(self.bad("the file ends inside a tag (truncated?)")),
                Some(b'>') => {
                    self.pos += 1;
                    return self.opened(qname, false);
                }
                Some(b'/') => {
                    if self.b.get(self.pos + 1) != Some(&b'>') {
                        return Err(self.bad("a '/' inside a tag"));
                    }
                    self.pos += 2;
                    return self.opened(qname, true);
                }
                Some(_) => {
                    let a = self.pos;
                    let e = self.name_end(a);
                    if e == a {
                        return Err(self.bad("a tag with a stray character"));
                    }
                    self.pos = e;
                    self.skip_space();
                    if self.b.get(self.pos) != Some(&b'=') {
                        return Err(self.bad("an attribute without '='"));
                    }
                    self.pos += 1;
                    self.skip_space();
                    let q = match self.b.get(self.pos) {
                        Some(&q @ (b'"' | b'\'')) => q,
                        _ => return Err(self.bad("an attribute value without quotes")),
                    };
                    let vs = self.pos + 1;
                    let ve = self.b[vs..]
                        .iter()
                        .position(|&c| c == q || c == b'<')
                        .map(|k| k + vs)
                        .filter(|&k| self.b[k] == q)
                        .ok_or_else(|| self.bad("an unterminated attribute value"))?;
                    self.pos = ve + 1;
                    self.attrs.push(Attr { name: local(self.b, Span::new(a, e)), value: Span::new(vs, ve) });
                }
            }
        }
    }

    fn opened(&mut self, qname: Span, empty: bool) -> Result<Event> {
        if self.open.is_empty() && self.root_done {
            return Err(self.bad("a second root element"));
        }
        if self.open.is_empty() && empty {
            self.root_done = true;
        }
        if !empty {
            if self.open.len() >= MAX_DEPTH {
                return Err(err(format!(
                    "the part '{}' nests elements more than {MAX_DEPTH} deep; refused",
                    self.part
                )));
            }
            self.open.push(qname);
        }
        Ok(Event::Start { local: local(self.b, qname), empty })
    }
}

/// The attribute value text with XML's predefined and numeric character references decoded.
pub(crate) fn unescape(raw: &[u8]) -> Result<String> {
    let s = std::str::from_utf8(raw).map_err(|_| err("an attribute value is not UTF-8"))?;
    if !s.contains('&') {
        return Ok(s.to_string());
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(k) = rest.find('&') {
        out.push_str(&rest[..k]);
        let semi = rest[k..].find(';').ok_or_else(|| err("an '&' without ';' in an attribute"))? + k;
        let ent = &rest[k + 1..semi];
        let c = match ent {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(h) = ent.strip_prefix("#x").or_else(|| ent.strip_prefix("#X")) {
                    u32::from_str_radix(h, 16).ok()
                } else if let Some(d) = ent.strip_prefix('#') {
                    d.parse::<u32>().ok()
                } else {
                    None
                };
                code.and_then(char::from_u32)
                    .ok_or_else(|| err(format!("an unknown entity '&{ent};' (3MF defines none)")))?
            }
        };
        out.push(c);
        rest = &rest[semi + 1..];
    }
    out.push_str(rest);
    Ok(out)
}
