//! Shared pieces of the format readers and writers: error builders that name a line or a byte
//! offset, a whitespace tokenizer over raw bytes, number parsing and formatting that round-trips
//! an `f64` exactly, and the in-place "edit list" every text writer uses.

use crate::error::MeshmarkError;
use std::fmt::Display;
use std::io::Write;

/// A byte range `[start, end)` in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }
}

/// A `Parse` error for a text format at a 1-based line.
pub(crate) fn line_err(format: &'static str, line: usize, detail: impl Display) -> MeshmarkError {
    MeshmarkError::Parse { format, detail: format!("line {line}: {detail}") }
}

/// A `Parse` error for a binary format at a byte offset.
pub(crate) fn byte_err(format: &'static str, offset: usize, detail: impl Display) -> MeshmarkError {
    MeshmarkError::Parse { format, detail: format!("byte offset {offset}: {detail}") }
}

/// A `Parse` error with no position.
pub(crate) fn plain_err(format: &'static str, detail: impl Display) -> MeshmarkError {
    MeshmarkError::Parse { format, detail: detail.to_string() }
}

/// A token as text for a message: lossy UTF-8, cut to 40 characters.
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(tok);
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push('…');
    }
    out
}

/// Whitespace inside a line (newline excluded).
#[inline]
pub(crate) fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c')
}

/// Length of a UTF-8 byte-order mark at the start, if any.
pub(crate) fn bom_len(bytes: &[u8]) -> usize {
    if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        3
    } else {
        0
    }
}

/// For classic Mac text (lone CR line ends, no LF anywhere): a copy with every CR made LF, so
/// offsets are unchanged and the readers see ordinary lines. `None` for any other text.
pub(crate) fn cr_as_lf(bytes: &[u8]) -> Option<Vec<u8>> {
    let i = bytes.iter().position(|&c| c == b'\r' || c == b'\n')?;
    if bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n') && !bytes[i..].contains(&b'\n') {
        Some(bytes.iter().map(|&c| if c == b'\r' { b'\n' } else { c }).collect())
    } else {
        None
    }
}

/// Parses a decimal floating-point token (`1`, `-2.5e-3`, `.5`, `inf`, `nan`...).
#[inline]
pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    // Rust's parser accepts a leading '+'; it rejects everything else a C reader would skip.
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// Parses a decimal integer token with optional sign. No overflow: `None` past `i64`.
#[inline]
pub(crate) fn parse_i64(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        v = v.checked_mul(10)?.checked_sub((d - b'0') as i64)?;
    }
    if neg {
        Some(v)
    } else {
        v.checked_neg()
    }
}

/// Parses an integer that may be written as a float with no fraction (`3` or `3.0`).
pub(crate) fn parse_int_lenient(tok: &[u8]) -> Option<i64> {
    if let Some(v) = parse_i64(tok) {
        return Some(v);
    }
    let f = parse_f64(tok)?;
    if f.is_finite() && f.fract() == 0.0 && f.abs() < 9.0e15 {
        Some(f as i64)
    } else {
        None
    }
}

/// Appends `x` in the shortest text that parses back to exactly the same `f64`
/// (plain decimals for ordinary magnitudes, exponent form for tiny or huge ones).
pub(crate) fn write_f64(out: &mut Vec<u8>, x: f64) {
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        let _ = write!(out, "{x}");
    } else {
        let _ = write!(out, "{x:e}");
    }
}

/// Appends `x` rounded to the nearest integer (for integer-typed ASCII properties).
pub(crate) fn write_int(out: &mut Vec<u8>, x: f64) {
    let _ = write!(out, "{}", x.round() as i64);
}

/// How a replacement number is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NumText {
    /// Shortest exact `f64` text.
    Float,
    /// Shortest exact `f32` text (for values stored as single precision, e.g. normals).
    Float32,
    /// Rounded integer.
    Int,
}

/// One replacement: the bytes of `span` become the text of `value`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edit {
    pub span: Span,
    pub value: f64,
    pub text: NumText,
}

/// Copies `bytes` with every edit applied. Edits must be sorted by start and not overlap.
pub(crate) fn apply_edits(bytes: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len() + edits.len() * 8);
    let mut last = 0usize;
    for e in edits {
        debug_assert!(e.span.start >= last && e.span.end >= e.span.start);
        out.extend_from_slice(&bytes[last..e.span.start]);
        match e.text {
            NumText::Float => write_f64(&mut out, e.value),
            NumText::Float32 => {
                let v = e.value as f32;
                let a = v.abs();
                if a == 0.0 || (1e-5..1e16).contains(&a) {
                    let _ = write!(out, "{v}");
                } else {
                    let _ = write!(out, "{v:e}");
                }
            }
            NumText::Int => write_int(&mut out, e.value),
        }
        last = e.span.end;
    }
    out.extend_from_slice(&bytes[last..]);
    out
}

/// Pushes the edits for one vertex: each coordinate whose value changed gets its span rewritten.
/// The three spans may be in any order in the file; the pushed edits are sorted.
pub(crate) fn push_vertex_edits(
    edits: &mut Vec<Edit>,
    spans: &[Span; 3],
    old: &[f64; 3],
    new: &[f64; 3],
    text: [NumText; 3],
) {
    let first = edits.len();
    for k in 0..3 {
        if old[k] != new[k] {
            edits.push(Edit { span: spans[k], value: new[k], text: text[k] });
        }
    }
    edits[first..].sort_unstable_by_key(|e| e.span.start);
}

/// A text file with the coordinates that changed rewritten as shortest round-trip decimals, every
/// other byte kept; `spans[v]` locates vertex `v`'s three coordinate tokens (OBJ, OFF).
pub(crate) fn rewrite_float_coords(
    bytes: &[u8],
    spans: &[[Span; 3]],
    original: &[[f64; 3]],
    positions: &[[f64; 3]],
) -> Vec<u8> {
    let mut edits: Vec<Edit> = Vec::new();
    for ((s, o), p) in spans.iter().zip(original).zip(positions) {
        if o != p {
            push_vertex_edits(&mut edits, s, o, p, [NumText::Float; 3]);
        }
    }
    apply_edits(bytes, &edits)
}

/// A tokenizer over text bytes that counts lines. Tokens are runs of non-whitespace bytes.
pub(crate) struct Lexer<'a> {
    pub bytes: &'a [u8],
    pub pos: usize,
    /// 1-based line of `pos`.
    pub line: usize,
    /// Byte that starts a comment running to the end of the line, if the format has one.
    pub comment: Option<u8>,
}

impl<'a> Lexer<'a> {
    pub fn new(bytes: &'a [u8], pos: usize, comment: Option<u8>) -> Self {
        Lexer { bytes, pos, line: 1, comment }
    }

    /// Skips blanks, newlines and comments; `None` at the end of the input.
    pub fn next_token(&mut self) -> Option<Span> {
        let b = self.bytes;
        loop {
            while self.pos < b.len() && is_blank(b[self.pos]) {
                self.pos += 1;
            }
            if self.pos >= b.len() {
                return None;
            }
            match b[self.pos] {
                b'\n' => {
                    self.pos += 1;
                    self.line += 1;
                }
                c if Some(c) == self.comment => self.skip_line(),
                _ => break,
            }
        }
        let start = self.pos;
        while self.pos < b.len() && !is_blank(b[self.pos]) && b[self.pos] != b'\n' {
            self.pos += 1;
        }
        Some(Span::new(start, self.pos))
    }

    /// Reads the tokens of the next line that has any (blank and comment-only lines skipped).
    /// Returns the line number, or `None` at the end of the input.
    pub fn next_line(&mut self, toks: &mut Vec<Span>) -> Option<usize> {
        toks.clear();
        let b = self.bytes;
        loop {
            if self.pos >= b.len() {
                return None;
            }
            let line = self.line;
            loop {
                while self.pos < b.len() && is_blank(b[self.pos]) {
                    self.pos += 1;
                }
                if self.pos >= b.len() {
                    break;
                }
                let c = b[self.pos];
                if c == b'\n' {
                    self.pos += 1;
                    self.line += 1;
                    break;
                }
                if Some(c) == self.comment {
                    self.skip_line();
                    break;
                }
                let start = self.pos;
                while self.pos < b.len() && !is_blank(b[self.pos]) && b[self.pos] != b'\n' {
                    self.pos += 1;
                }
                toks.push(Span::new(start, self.pos));
            }
            if !toks.is_empty() {
                return Some(line);
            }
        }
    }

    /// Moves past the end of the current line (its newline included).
    pub fn skip_line(&mut self) {
        let b = self.bytes;
        match b[self.pos.min(b.len())..].iter().position(|&c| c == b'\n') {
            Some(i) => {
                self.pos += i + 1;
                self.line += 1;
            }
            None => self.pos = b.len(),
        }
    }

    /// The bytes of a span.
    pub fn text(&self, s: Span) -> &'a [u8] {
        &self.bytes[s.start..s.end]
    }
}

/// Checks that `count` elements of at least `min_size` bytes each fit in `available` bytes.
pub(crate) fn check_count(
    format: &'static str,
    what: &'static str,
    count: u64,
    min_size: u64,
    available: u64,
) -> crate::error::Result<()> {
    if min_size == 0 {
        return Ok(());
    }
    let possible = available / min_size;
    if count > possible {
        return Err(MeshmarkError::CountTooLarge { format, what, declared: count, possible });
    }
    Ok(())
}

/// Fan triangulation of a polygon given as vertex indices; fewer than 3 gives nothing.
#[inline]
pub(crate) fn fan(poly: &[u32], out: &mut Vec<[u32; 3]>) {
    if poly.len() >= 3 {
        for k in 1..poly.len() - 1 {
            out.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_text_round_trips() {
        let vals = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            0.1,
            1.0 / 3.0,
            1e-7,
            -3.25e-300,
            1e300,
            123456789.12345679,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
            0.03783,
            0.1 + 0.2,
        ];
        for v in vals {
            let mut s = Vec::new();
            write_f64(&mut s, v);
            let back = parse_f64(&s).unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v} -> {}", show(&s));
            assert!(s.len() <= 25, "{}", show(&s));
        }
    }

    #[test]
    fn integers_parse_without_overflow() {
        assert_eq!(parse_i64(b"-12"), Some(-12));
        assert_eq!(parse_i64(b"+7"), Some(7));
        assert_eq!(parse_i64(b"9223372036854775807"), Some(i64::MAX));
        assert_eq!(parse_i64(b"-9223372036854775808"), Some(i64::MIN));
        assert_eq!(parse_i64(b"9223372036854775808"), None);
        assert_eq!(parse_i64(b"1x"), None);
        assert_eq!(parse_i64(b"-"), None);
        assert_eq!(parse_int_lenient(b"3.0"), Some(3));
        assert_eq!(parse_int_lenient(b"3.5"), None);
    }

    #[test]
    fn lexer_counts_lines_and_skips_comments() {
        let text = b"a b # c d\n\n  e\r\nf";
        let mut lx = Lexer::new(text, 0, Some(b'#'));
        let mut toks = Vec::new();
        assert_eq!(lx.next_line(&mut toks), Some(1));
        assert_eq!(toks.len(), 2);
        assert_eq!(lx.next_line(&mut toks), Some(3));
        assert_eq!(lx.text(toks[0]), b"e");
        assert_eq!(lx.next_line(&mut toks), Some(4));
        assert_eq!(lx.next_line(&mut toks), None);
    }
}

/// A named part of a file's mesh: an OBJ object or group, a glTF mesh. Its triangles are ranges
/// of the file's triangle list (an OBJ group may come back later in the file).
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// The name the file gives it (`o`/`g` line, glTF mesh name), or one made from its number.
    pub name: String,
    /// Ranges of the mesh's triangles, in file order.
    pub triangles: Vec<std::ops::Range<usize>>,
}

/// Parts from where each named run of triangles starts (`(name, first triangle)`, ascending),
/// the triangle count closing the last: runs of one name are joined, empty parts dropped, and a
/// file with fewer than two parts has none (the whole mesh is its only part).
pub fn parts_from_starts(starts: &[(String, usize)], total: usize) -> Vec<Part> {
    let mut parts: Vec<Part> = Vec::new();
    for (i, (name, first)) in starts.iter().enumerate() {
        let end = starts.get(i + 1).map_or(total, |s| s.1);
        if end <= *first {
            continue;
        }
        match parts.iter_mut().find(|p| p.name == *name) {
            Some(p) => p.triangles.push(*first..end),
            None => parts.push(Part { name: name.clone(), triangles: std::iter::once(*first..end).collect() }),
        }
    }
    let covered: usize = parts.iter().flat_map(|p| p.triangles.iter().map(|r| r.len())).sum();
    if parts.len() < 2 || covered == 0 {
        return Vec::new();
    }
    parts
}

/// Most other placements of a mesh a file shows more than once that a reader offers (the
/// glTF and 3MF `other_placements`): each is a whole read more.
pub const OTHER_PLACEMENTS: usize = 3;

/// `positions` with the vertices of some instanced meshes put where another of their instances
/// puts them, named `<their names, each once> at <label>`: each move is `(name, first vertex,
/// the new positions from it on)`. `None` when a moved position is not finite (a reader places
/// nothing it cannot compute).
pub fn placed_again<'a>(
    positions: &[[f64; 3]],
    label: &str,
    moves: impl IntoIterator<Item = (&'a str, usize, Vec<[f64; 3]>)>,
) -> Option<(String, Vec<[f64; 3]>)> {
    let mut out = positions.to_vec();
    let mut names: Vec<&str> = Vec::new();
    for (name, first, moved) in moves {
        if !moved.iter().all(|p| p.iter().all(|c| c.is_finite())) {
            return None;
        }
        out[first..first + moved.len()].copy_from_slice(&moved);
        if !names.contains(&name) {
            names.push(name);
        }
    }
    Some((format!("{} at {label}", names.join(", ")), out))
}
