//! A JSON reader that keeps byte spans: the glTF JSON as a tree of values, each with the range
//! of text it came from, so a write can replace one number or one string and leave every other
//! byte of the JSON as the exporter wrote it (serde_json reads the meaning; this finds the text).

use crate::io::common::Span;

/// Deeper nesting than this is refused (a hostile file must not overflow the stack).
const MAX_DEPTH: usize = 256;

/// A JSON value and the span of its text.
#[derive(Debug, Clone)]
pub(crate) enum JNode {
    Object(Vec<(String, JNode)>, Span),
    Array(Vec<JNode>, Span),
    /// A string; the span includes the quotes.
    Str(Span),
    Number(Span),
    /// `true`, `false` or `null`.
    Literal(Span),
}

impl JNode {
    /// The text range of this value.
    pub fn span(&self) -> Span {
        match self {
            JNode::Object(_, s) | JNode::Array(_, s) | JNode::Str(s) | JNode::Number(s) | JNode::Literal(s) => *s,
        }
    }

    /// A member of an object (the last one if a key repeats, as serde_json reads it).
    pub fn get(&self, key: &str) -> Option<&JNode> {
        match self {
            JNode::Object(m, _) => m.iter().rev().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// An element of an array.
    pub fn at(&self, i: usize) -> Option<&JNode> {
        match self {
            JNode::Array(a, _) => a.get(i),
            _ => None,
        }
    }

    /// The elements of an array (empty for anything else).
    pub fn items(&self) -> &[JNode] {
        match self {
            JNode::Array(a, _) => a,
            _ => &[],
        }
    }
}

struct Parser<'a> {
    b: &'a [u8],
    pos: usize,
}

/// Parses `text` (a whole JSON document). The error says where and what; the caller has usually
/// run serde_json first, so this rarely fails.
pub(crate) fn parse(text: &[u8]) -> Result<JNode, String> {
    let mut p = Parser { b: text, pos: 0 };
    p.ws();
    let v = p.value(0)?;
    p.ws();
    if p.pos != text.len() {
        return Err(format!("unexpected text after the JSON at byte {}", p.pos));
    }
    Ok(v)
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.pos < self.b.len() && matches!(self.b[self.pos], b' ' | b'\t' | b'\n' | b'\r') {
            self.pos += 1;
        }
    }

    fn err(&self, what: &str) -> String {
        format!("{what} at byte {}", self.pos)
    }

    fn value(&mut self, depth: usize) -> Result<JNode, String> {
        if depth > MAX_DEPTH {
            return Err(self.err("JSON nested too deeply"));
        }
        let start = self.pos;
        match self.b.get(self.pos) {
            Some(b'{') => {
                self.pos += 1;
                let mut members = Vec::new();
                self.ws();
                if self.b.get(self.pos) == Some(&b'}') {
                    self.pos += 1;
                    return Ok(JNode::Object(members, Span::new(start, self.pos)));
                }
                loop {
                    self.ws();
                    if self.b.get(self.pos) != Some(&b'"') {
                        return Err(self.err("expected a key"));
                    }
                    let ks = self.string()?;
                    let key = decode_string(&self.b[ks.start..ks.end]).ok_or_else(|| self.err("bad key"))?;
                    self.ws();
                    if self.b.get(self.pos) != Some(&b':') {
                        return Err(self.err("expected ':'"));
                    }
                    self.pos += 1;
                    self.ws();
                    let v = self.value(depth + 1)?;
                    members.push((key, v));
                    self.ws();
                    match self.b.get(self.pos) {
                        Some(b',') => self.pos += 1,
                        Some(b'}') => {
                            self.pos += 1;
                            return Ok(JNode::Object(members, Span::new(start, self.pos)));
                        }
                        _ => return Err(self.err("expected ',' or '}'")),
                    }
                }
            }
            Some(b'[') => {
                self.pos += 1;
                let mut items = Vec::new();
                self.ws();
                if self.b.get(self.pos) == Some(&b']') {
                    self.pos += 1;
                    return Ok(JNode::Array(items, Span::new(start, self.pos)));
                }
                loop {
                    self.ws();
                    items.push(self.value(depth + 1)?);
                    self.ws();
                    match self.b.get(self.pos) {
                        Some(b',') => self.pos += 1,
                        Some(b']') => {
                            self.pos += 1;
                            return Ok(JNode::Array(items, Span::new(start, self.pos)));
                        }
                        _ => return Err(self.err("expected ',' or ']'")),
                    }
                }
            }
            Some(b'"') => Ok(JNode::Str(self.string()?)),
            Some(b't') | Some(b'f') | Some(b'n') => {
                for lit in [&b"true"[..], b"false", b"null"] {
                    if self.b[self.pos..].starts_with(lit) {
                        self.pos += lit.len();
                        return Ok(JNode::Literal(Span::new(start, self.pos)));
                    }
                }
                Err(self.err("unknown literal"))
            }
            Some(c) if *c == b'-' || c.is_ascii_digit() => {
                while self.pos < self.b.len()
                    && matches!(self.b[self.pos], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9')
                {
                    self.pos += 1;
                }
                Ok(JNode::Number(Span::new(start, self.pos)))
            }
            _ => Err(self.err("expected a JSON value")),
        }
    }

    /// A string starting at the opening quote; returns the span with both quotes.
    fn string(&mut self) -> Result<Span, String> {
        let start = self.pos;
        self.pos += 1;
        while self.pos < self.b.len() {
            match self.b[self.pos] {
                b'"' => {
                    self.pos += 1;
                    return Ok(Span::new(start, self.pos));
                }
                b'\\' => self.pos += 2,
                _ => self.pos += 1,
            }
        }
        Err(format!("unterminated string starting at byte {start}"))
    }
}

/// The text of a JSON string literal (quotes included), escapes decoded; `None` if malformed.
pub(crate) fn decode_string(lit: &[u8]) -> Option<String> {
    if lit.len() < 2 || lit[0] != b'"' || lit[lit.len() - 1] != b'"' {
        return None;
    }
    if !lit.contains(&b'\\') {
        return std::str::from_utf8(&lit[1..lit.len() - 1]).ok().map(str::to_string);
    }
    serde_json::from_slice::<String>(lit).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_point_at_the_text() {
        let t = br#" {"a": [1, -2.5e3 ,3], "b\u0063": {"s": "x\"y"}, "n": null} "#;
        let v = parse(t).unwrap();
        let a = v.get("a").unwrap();
        let s = a.at(1).unwrap().span();
        assert_eq!(&t[s.start..s.end], b"-2.5e3");
        let s = v.get("bc").unwrap().get("s").unwrap().span();
        assert_eq!(&t[s.start..s.end], br#""x\"y""#);
        assert_eq!(decode_string(&t[s.start..s.end]).unwrap(), "x\"y");
        assert!(matches!(v.get("n"), Some(JNode::Literal(_))));
    }

    #[test]
    fn malformed_and_deep_json_fail_cleanly() {
        for bad in [&b"{"[..], b"[1,", b"{\"a\" 1}", b"\"abc", b"[1] x", b"{\"a\":tru}"] {
            assert!(parse(bad).is_err(), "{}", String::from_utf8_lossy(bad));
        }
        let deep = "[".repeat(100_000);
        assert!(parse(deep.as_bytes()).unwrap_err().contains("deeply"));
    }
}
