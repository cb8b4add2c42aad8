//! Object File Format (OFF, and its COFF / NOFF / CNOFF / STOFF variants, ASCII): one vertex per
//! line (x y z, then any normal, colour or texture values, kept), one polygon per line
//! (fan-triangulated, face colours kept). A write rewrites only changed coordinate tokens.

use super::common::{
    bom_len, check_count, cr_as_lf, fan, line_err, parse_f64, parse_i64, plain_err, rewrite_float_coords, show, Lexer,
    Span,
};
use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

const FORMAT: &str = "OFF";

/// Where each vertex's coordinates sit in the file.
#[derive(Debug, Clone)]
pub struct OffDoc {
    bytes: Vec<u8>,
    coord_spans: Vec<[Span; 3]>,
}

/// Is `tok` an OFF header keyword (`[ST][C][N][4][n]OFF`)? Returns (is_keyword, unsupported).
fn keyword(tok: &[u8]) -> Option<Result<()>> {
    let mut t = tok;
    if !t.ends_with(b"OFF") {
        return None;
    }
    t = &t[..t.len() - 3];
    for prefix in [&b"ST"[..], b"C", b"N", b"4", b"n"] {
        if t.starts_with(prefix) {
            if prefix == b"4" || prefix == b"n" {
                return Some(Err(plain_err(
                    FORMAT,
                    format!("'{}' (4D or n-dimensional vertices) is not supported", show(tok)),
                )));
            }
            t = &t[prefix.len()..];
        }
    }
    if t.is_empty() {
        Some(Ok(()))
    } else {
        None
    }
}

/// True if the bytes look like an OFF file (for detection by content).
pub fn sniff(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(1 << 16)];
    let lf = cr_as_lf(head);
    let b: &[u8] = lf.as_deref().unwrap_or(head);
    let mut lx = Lexer::new(b, bom_len(b), Some(b'#'));
    match lx.next_token() {
        Some(t) => keyword(lx.text(t)).is_some(),
        None => false,
    }
}

fn count(lx: &Lexer, t: Span, line: usize, what: &str) -> Result<u64> {
    let tok = lx.text(t);
    std::str::from_utf8(tok)
        .ok()
        .and_then(|t| t.parse::<u64>().ok())
        .ok_or_else(|| line_err(FORMAT, line, format!("bad {what} count '{}'", show(tok))))
}

/// Parses the file's bytes, keeping a copy of them to write the marked file from.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, OffDoc)> {
    let (mesh, mut doc) = parse(bytes)?;
    doc.bytes = bytes.to_vec();
    Ok((mesh, doc))
}

/// [`read`] taking the bytes, which the document keeps without a copy (on a 10 M-vertex scan,
/// hundreds of megabytes less).
pub fn read_owned(bytes: Vec<u8>) -> Result<(RawMesh, OffDoc)> {
    let (mesh, mut doc) = parse(&bytes)?;
    doc.bytes = bytes;
    Ok((mesh, doc))
}

/// Parses OFF bytes.
fn parse(bytes: &[u8]) -> Result<(RawMesh, OffDoc)> {
    let lf = cr_as_lf(bytes);
    let text: &[u8] = lf.as_deref().unwrap_or(bytes);
    let mut lx = Lexer::new(text, bom_len(text), Some(b'#'));
    let mut toks: Vec<Span> = Vec::with_capacity(16);
    let Some(mut line) = lx.next_line(&mut toks) else {
        return Err(plain_err(FORMAT, "the file is empty"));
    };
    // The keyword is optional; the counts may follow it on the same line.
    let mut rest = 0usize;
    if let Some(k) = keyword(lx.text(toks[0])) {
        k?;
        if toks.get(1).map(|&t| lx.text(t)) == Some(b"BINARY") {
            return Err(line_err(FORMAT, line, "binary OFF is not supported"));
        }
        rest = 1;
    } else if parse_i64(lx.text(toks[0])).is_none() {
        return Err(line_err(FORMAT, line, format!("wrong magic: expected 'OFF', found '{}'", show(lx.text(toks[0])))));
    }
    if toks.len() <= rest {
        line =
            lx.next_line(&mut toks).ok_or_else(|| line_err(FORMAT, lx.line, "truncated: no vertex and face counts"))?;
        rest = 0;
    }
    if toks.len() < rest + 2 {
        return Err(line_err(FORMAT, line, "expected vertex and face counts"));
    }
    let nv = count(&lx, toks[rest], line, "vertex")?;
    let nf = count(&lx, toks[rest + 1], line, "face")?;
    // A vertex line takes at least 6 bytes ("0 0 0\n"), a face line at least 2 ("0\n").
    let left = (bytes.len() - lx.pos) as u64 + 1;
    check_count(FORMAT, "vertices", nv, 6, left)?;
    check_count(FORMAT, "faces", nf, 2, left - nv * 6)?;
    if nv > u32::MAX as u64 {
        return Err(MeshmarkError::CountTooLarge {
            format: FORMAT,
            what: "vertices",
            declared: nv,
            possible: u32::MAX as u64,
        });
    }
    let nv = nv as usize;
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(nv);
    let mut spans: Vec<[Span; 3]> = Vec::with_capacity(nv);
    for i in 0..nv {
        let line = lx
            .next_line(&mut toks)
            .ok_or_else(|| line_err(FORMAT, lx.line, format!("truncated: the file ends after {i} of {nv} vertices")))?;
        if toks.len() < 3 {
            return Err(line_err(FORMAT, line, "a vertex needs 3 coordinates"));
        }
        let mut p = [0.0f64; 3];
        for k in 0..3 {
            let tok = lx.text(toks[k]);
            p[k] = parse_f64(tok).ok_or_else(|| line_err(FORMAT, line, format!("bad coordinate '{}'", show(tok))))?;
        }
        if !p.iter().all(|c| c.is_finite()) {
            return Err(MeshmarkError::NonFinite { vertex: i });
        }
        positions.push(p);
        spans.push([toks[0], toks[1], toks[2]]);
    }
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(nf as usize);
    let mut poly: Vec<u32> = Vec::with_capacity(16);
    for f in 0..nf as usize {
        let line = lx
            .next_line(&mut toks)
            .ok_or_else(|| line_err(FORMAT, lx.line, format!("truncated: the file ends after {f} of {nf} faces")))?;
        let n = count(&lx, toks[0], line, "face vertex")? as usize;
        if toks.len() < 1 + n {
            return Err(line_err(FORMAT, line, format!("a face of {n} vertices lists only {}", toks.len() - 1)));
        }
        poly.clear();
        for &t in &toks[1..=n] {
            let tok = lx.text(t);
            let v =
                parse_i64(tok).ok_or_else(|| line_err(FORMAT, line, format!("bad vertex index '{}'", show(tok))))?;
            if v < 0 || v as u64 >= nv as u64 {
                return Err(MeshmarkError::IndexOutOfRange { face: f, index: v, vertices: nv });
            }
            poly.push(v as u32);
        }
        fan(&poly, &mut triangles);
    }
    Ok((RawMesh { positions, triangles }, OffDoc { bytes: Vec::new(), coord_spans: spans }))
}

impl OffDoc {
    /// The file with changed coordinate tokens rewritten; every other byte kept.
    pub fn write(&self, original: &[[f64; 3]], positions: &[[f64; 3]]) -> Vec<u8> {
        rewrite_float_coords(&self.bytes, &self.coord_spans, original, positions)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_comments_colours_and_polygons() {
        let src = "COFF # coloured\n# a comment\n\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n\
                   1 1 0 0 0 255 255\n0 1 0 9 9 9 255\n4 0 1 2 3 0.5 0.5 0.5\n3 0 2 3\n";
        let (m, d) = read(src.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
        assert_eq!(d.write(&m.positions, &m.positions), src.as_bytes());
        let mut p = m.positions.clone();
        p[1][1] = 1e-9;
        let out = String::from_utf8(d.write(&m.positions, &p)).unwrap();
        assert_eq!(out, src.replace("1 0 0 0 255 0 255", "1 1e-9 0 0 255 0 255"));
        let (m, _) = read(b"OFF\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]], "CR line ends");
        for head in ["OFF 3 1 0\n", "NOFF\n3 1 3\n", "3 1 0\n", "STCNOFF\n3 1\n"] {
            let s = format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
            let (m, _) = read(s.as_bytes()).unwrap();
            assert_eq!(m.triangles, vec![[0, 1, 2]], "{head}");
        }
    }

    #[test]
    fn errors() {
        let e = read(b"").unwrap_err();
        assert!(e.to_string().contains("empty"), "{e}");
        let e = read(b"FOO\n3 1 0\n").unwrap_err();
        assert!(e.to_string().contains("wrong magic"), "{e}");
        let e = read(b"OFF\n3 1 0\n0.000 0.000 0.000\n1.000 0.000 0.000\n").unwrap_err();
        assert!(e.to_string().contains("line 5: truncated"), "{e}");
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n").unwrap_err();
        assert!(matches!(e, MeshmarkError::CountTooLarge { declared: 3, .. }), "{e}");
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n").unwrap_err();
        assert!(matches!(e, MeshmarkError::IndexOutOfRange { face: 0, index: 3, vertices: 3 }));
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n").unwrap_err();
        assert!(e.to_string().contains("line 6"), "{e}");
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 y\n0 1 0\n3 0 1 2\n").unwrap_err();
        assert!(e.to_string().contains("line 4: bad coordinate 'y'"), "{e}");
        let e = read(b"OFF\n1 0 0\n0 NaN 0\n").unwrap_err();
        assert_eq!(e, MeshmarkError::NonFinite { vertex: 0 });
        let e = read(b"OFF\n2147483648 0 0\n0 0 0\n").unwrap_err();
        assert!(matches!(e, MeshmarkError::CountTooLarge { what: "vertices", .. }), "{e}");
        let e = read(b"4OFF\n").unwrap_err();
        assert!(e.to_string().contains("not supported"), "{e}");
    }
}
