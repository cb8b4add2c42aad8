//! Wavefront OBJ: `v` lines are read (and their coordinate tokens rewritten in place), `f`/`fo`
//! polygons are fan-triangulated; every other byte (`vt`, `vn`, groups, materials, comments,
//! vertex colours, `w`, line continuations, CRLF) is kept verbatim on write.

use super::common::{
    bom_len, cr_as_lf, fan, is_blank, line_err, parse_f64, parse_i64, plain_err, rewrite_float_coords, show, Span,
};
use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

const FORMAT: &str = "OBJ";

/// Where each vertex's coordinates sit in the file, so a write touches nothing else.
#[derive(Debug, Clone)]
pub struct ObjDoc {
    bytes: Vec<u8>,
    /// Its objects and groups (`o` and `g` lines), when there are two or more.
    pub(crate) parts: Vec<crate::io::common::Part>,
    /// Byte ranges of the x, y and z tokens of each `v` line, in file order.
    coord_spans: Vec<[Span; 3]>,
}

/// Is `\` at `i` a line continuation (only `\r` may stand between it and the newline or end)?
#[inline]
fn is_continuation(b: &[u8], i: usize) -> bool {
    let mut j = i + 1;
    while j < b.len() && b[j] == b'\r' {
        j += 1;
    }
    j >= b.len() || b[j] == b'\n'
}

/// Scans one logical line starting at `pos` (continuations joined) into `toks`; returns the
/// position after it. `line` is advanced past every newline consumed.
fn scan_line(b: &[u8], mut pos: usize, toks: &mut Vec<Span>, line: &mut usize) -> usize {
    toks.clear();
    loop {
        while pos < b.len() && is_blank(b[pos]) {
            pos += 1;
        }
        if pos >= b.len() {
            return pos;
        }
        match b[pos] {
            b'\n' => {
                *line += 1;
                return pos + 1;
            }
            b'#' => {
                // A comment runs to the end of the physical line.
                return match b[pos..].iter().position(|&c| c == b'\n') {
                    Some(i) => {
                        *line += 1;
                        pos + i + 1
                    }
                    None => b.len(),
                };
            }
            b'\\' if is_continuation(b, pos) => {
                pos += 1;
                while pos < b.len() && b[pos] == b'\r' {
                    pos += 1;
                }
                if pos < b.len() {
                    pos += 1; // the newline
                    *line += 1;
                }
            }
            _ => {
                let start = pos;
                while pos < b.len() && !is_blank(b[pos]) && b[pos] != b'\n' {
                    if b[pos] == b'\\' && is_continuation(b, pos) {
                        break;
                    }
                    pos += 1;
                }
                toks.push(Span::new(start, pos));
            }
        }
    }
}

/// Resolves an OBJ face index: 1-based, or negative = relative to the vertices read so far.
/// A positive index past the vertices so far may refer to a `v` line further down (some
/// exporters write faces first); the largest such index is kept in `forward` and checked
/// against the final count.
#[inline]
fn resolve(tok: &[u8], n: usize, face: usize, line: usize, forward: &mut Option<(usize, i64)>) -> Result<u32> {
    let head = match tok.iter().position(|&c| c == b'/') {
        Some(i) => &tok[..i],
        None => tok,
    };
    let i = parse_i64(head).ok_or_else(|| line_err(FORMAT, line, format!("bad face index '{}'", show(tok))))?;
    let out_of_range = MeshmarkError::IndexOutOfRange { face, index: i, vertices: n };
    if i > 0 {
        if i > u32::MAX as i64 {
            return Err(out_of_range);
        }
        if i as usize > n && forward.is_none_or(|(_, m)| i > m) {
            *forward = Some((face, i));
        }
        Ok((i - 1) as u32)
    } else if i < 0 && -i <= n as i64 {
        Ok((n as i64 + i) as u32)
    } else {
        Err(out_of_range)
    }
}

/// True if the first statement (after comments and blank lines) is an OBJ one.
pub fn sniff(bytes: &[u8]) -> bool {
    let mut toks = Vec::new();
    let mut line = 1;
    let mut pos = bom_len(bytes);
    // Look at most at the first 64 KiB: comments before the first statement are short.
    let head = &bytes[..bytes.len().min(1 << 16)];
    let lf = cr_as_lf(head);
    let b: &[u8] = lf.as_deref().unwrap_or(head);
    while pos < b.len() {
        pos = scan_line(b, pos, &mut toks, &mut line);
        if let Some(t) = toks.first() {
            return matches!(
                &b[t.start..t.end],
                b"v" | b"vt" | b"vn" | b"vp" | b"f" | b"o" | b"g" | b"s" | b"mtllib" | b"usemtl"
            );
        }
    }
    false
}

/// Parses the file's bytes, keeping a copy of them to write the marked file from.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, ObjDoc)> {
    let (mesh, mut doc) = parse(bytes)?;
    doc.bytes = bytes.to_vec();
    Ok((mesh, doc))
}

/// [`read`] taking the bytes, which the document keeps without a copy (on a 10 M-vertex scan,
/// hundreds of megabytes less).
pub fn read_owned(bytes: Vec<u8>) -> Result<(RawMesh, ObjDoc)> {
    let (mesh, mut doc) = parse(&bytes)?;
    doc.bytes = bytes;
    Ok((mesh, doc))
}

/// Parses OBJ bytes.
fn parse(bytes: &[u8]) -> Result<(RawMesh, ObjDoc)> {
    let lf = cr_as_lf(bytes);
    let b: &[u8] = lf.as_deref().unwrap_or(bytes);
    // A rough capacity guess from the size (a `v` line is rarely under 20 bytes).
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(b.len() / 64);
    let mut spans: Vec<[Span; 3]> = Vec::with_capacity(b.len() / 64);
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(b.len() / 32);
    let mut toks: Vec<Span> = Vec::with_capacity(16);
    let mut poly: Vec<u32> = Vec::with_capacity(16);
    let mut face_no = 0usize;
    let mut starts: Vec<(String, usize)> = Vec::new();
    let mut forward: Option<(usize, i64)> = None;
    let mut pos = bom_len(b);
    let mut line = 1usize;
    while pos < b.len() {
        let line_no = line;
        pos = scan_line(b, pos, &mut toks, &mut line);
        let Some(first) = toks.first() else { continue };
        match &b[first.start..first.end] {
            b"v" => {
                if toks.len() < 4 {
                    return Err(line_err(FORMAT, line_no, "a vertex needs 3 coordinates"));
                }
                let mut p = [0.0f64; 3];
                let mut s = [Span::default(); 3];
                for k in 0..3 {
                    let t = toks[k + 1];
                    let tok = &b[t.start..t.end];
                    p[k] = parse_f64(tok)
                        .ok_or_else(|| line_err(FORMAT, line_no, format!("bad coordinate '{}'", show(tok))))?;
                    s[k] = t;
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(MeshmarkError::NonFinite { vertex: positions.len() });
                }
                if positions.len() >= u32::MAX as usize {
                    return Err(line_err(FORMAT, line_no, "more than 2^32-1 vertices"));
                }
                positions.push(p);
                spans.push(s);
            }
            b"f" | b"fo" => {
                poly.clear();
                let n = positions.len();
                for t in &toks[1..] {
                    poly.push(resolve(&b[t.start..t.end], n, face_no, line_no, &mut forward)?);
                }
                // Faces of 1 or 2 vertices are not surfaces; they add no triangle.
                fan(&poly, &mut triangles);
                face_no += 1;
            }
            b"o" | b"g" => {
                // Faces before the first name belong to a part of their own.
                if starts.is_empty() && !triangles.is_empty() {
                    starts.push(("(unnamed)".to_string(), 0));
                }
                let name: Vec<String> = toks[1..].iter().map(|t| show(&b[t.start..t.end])).collect();
                let name = if name.is_empty() { "(unnamed)".to_string() } else { name.join(" ") };
                starts.push((name, triangles.len()));
            }
            _ => {}
        }
    }
    if positions.is_empty() {
        return Err(plain_err(
            FORMAT,
            if b.iter().all(|c| c.is_ascii_whitespace()) {
                "the file is empty"
            } else {
                "no vertices ('v' lines) found"
            },
        ));
    }
    if let Some((face, index)) = forward {
        if index as usize > positions.len() {
            return Err(MeshmarkError::IndexOutOfRange { face, index, vertices: positions.len() });
        }
    }
    positions.shrink_to_fit();
    triangles.shrink_to_fit();
    spans.shrink_to_fit();
    let parts = crate::io::common::parts_from_starts(&starts, triangles.len());
    Ok((RawMesh { positions, triangles }, ObjDoc { bytes: Vec::new(), parts, coord_spans: spans }))
}

impl ObjDoc {
    /// The file with every changed coordinate rewritten (shortest text that reads back as the
    /// exact `f64`); every other byte, unchanged coordinates included, stays as it was.
    pub fn write(&self, original: &[[f64; 3]], positions: &[[f64; 3]]) -> Vec<u8> {
        rewrite_float_coords(&self.bytes, &self.coord_spans, original, positions)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rd(s: &str) -> Result<(RawMesh, ObjDoc)> {
        read(s.as_bytes())
    }

    #[test]
    fn polygons_negative_indices_and_slash_forms() {
        let src = "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n\
                   f 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -2//1 -1//1\nf 1/1 2/1 3/1\n";
        let (m, _) = rd(src).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3], [0, 1, 2]]);
    }

    #[test]
    fn continuation_crlf_colours_and_w() {
        let src = "v 1 2 \\\r\n 3 0.5 0.25 0.125\r\nv 4 5 6 1.0\r\nv\t7\t8\t9\r\nf 1 2 \\\n3\r\n";
        let (m, d) = rd(src).unwrap();
        assert_eq!(m.positions, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(d.write(&m.positions, &m.positions), src.as_bytes());
        let mut p = m.positions.clone();
        p[0][2] = 3.5;
        p[2][0] = -0.1;
        let out = String::from_utf8(d.write(&m.positions, &p)).unwrap();
        assert_eq!(out, "v 1 2 \\\r\n 3.5 0.5 0.25 0.125\r\nv 4 5 6 1.0\r\nv\t-0.1\t8\t9\r\nf 1 2 \\\n3\r\n");
    }

    #[test]
    fn lines_points_and_unknown_statements_are_ignored() {
        let src = "mtllib a.mtl\no thing\ng g1\nusemtl m\ns 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
                   l 1 2\np 3\nvp 0.5\nf 1 2 3 # trailing comment\nf 1 2\n";
        let (m, _) = rd(src).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn errors_name_the_line() {
        let e = rd("v 0 0 0\nv 1 x 0\n").unwrap_err();
        assert_eq!(e, MeshmarkError::Parse { format: "OBJ", detail: "line 2: bad coordinate 'x'".into() });
        let e = rd("v 0 0\n").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = rd("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
        assert_eq!(e, MeshmarkError::IndexOutOfRange { face: 0, index: 4, vertices: 3 });
        let e = rd("f 1 2 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\nv 0 0 1\n").unwrap_err();
        assert_eq!(e, MeshmarkError::IndexOutOfRange { face: 0, index: 5, vertices: 4 });
        let (m, _) = rd("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]], "faces before their vertices");
        let e = rd("v 0 0 0\nf 0 1 1\n").unwrap_err();
        assert!(matches!(e, MeshmarkError::IndexOutOfRange { index: 0, .. }));
        let e = rd("v 0 0 0\nf -2 1 1\n").unwrap_err();
        assert!(matches!(e, MeshmarkError::IndexOutOfRange { index: -2, .. }));
        let e = rd("v 0 0 0\nf 1 a 1\n").unwrap_err();
        assert!(e.to_string().contains("line 2: bad face index 'a'"), "{e}");
        let e = rd("v 0 0 0\nv 0 nan 0\n").unwrap_err();
        assert_eq!(e, MeshmarkError::NonFinite { vertex: 1 });
        let e = rd("v inf 0 0\n").unwrap_err();
        assert_eq!(e, MeshmarkError::NonFinite { vertex: 0 });
        assert!(rd("").unwrap_err().to_string().contains("empty"));
        assert!(rd("# nothing\n").unwrap_err().to_string().contains("no vertices"));
    }

    #[test]
    fn classic_mac_line_ends() {
        let src = b"v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r";
        let (m, d) = read(src).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        let mut p = m.positions.clone();
        p[1][0] = 2.0;
        assert_eq!(d.write(&m.positions, &p), b"v 0 0 0\rv 2 0 0\rv 0 1 0\rf 1 2 3\r");
    }

    #[test]
    fn bom_is_skipped() {
        let (m, d) = read(b"\xEF\xBB\xBFv 1 2 3\nv 0 0 0\nv 1 1 1\nf 1 2 3\n").unwrap();
        assert_eq!(m.positions[0], [1.0, 2.0, 3.0]);
        let mut p = m.positions.clone();
        p[0][0] = 9.0;
        assert_eq!(d.write(&m.positions, &p), b"\xEF\xBB\xBFv 9 2 3\nv 0 0 0\nv 1 1 1\nf 1 2 3\n");
    }
}
