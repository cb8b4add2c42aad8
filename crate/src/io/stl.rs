//! STL, ASCII and binary: every facet's vertices are listed as they are (the core welds them).
//! Binary is told from ASCII by its size (84 + 50·n), not by a "solid" at the start. A write
//! keeps the flavour, the header and attribute bytes, and recomputes the normals of moved facets.

use super::common::{
    apply_edits, bom_len, byte_err, check_count, cr_as_lf, line_err, parse_f64, plain_err, show, Edit, Lexer, NumText,
    Span,
};
use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

const FORMAT: &str = "STL";

/// Binary STL: 80-byte header, u32 count, then 50 bytes per facet.
fn binary_size(bytes: &[u8]) -> Option<u64> {
    let n = u32::from_le_bytes(bytes.get(80..84)?.try_into().ok()?) as u64;
    Some(84 + 50 * n)
}

/// Does the file start like ASCII STL text: "solid", and no control bytes in the first 84 bytes
/// (where a binary file keeps its header and facet count; a binary count's bytes are all
/// printable only past 151 million facets). Coordinates never decide, so a write cannot flip
/// the flavour a file is read as.
fn looks_ascii(bytes: &[u8]) -> bool {
    let b = &bytes[bom_len(bytes)..];
    let start = b.iter().position(|c| !c.is_ascii_whitespace()).unwrap_or(b.len());
    let b = &b[start..];
    b.len() >= 5 && b[..5].eq_ignore_ascii_case(b"solid") && text_head(bytes)
}

/// No control bytes in the first 84 bytes (header and count of a binary file).
fn text_head(bytes: &[u8]) -> bool {
    is_text(&bytes[..bytes.len().min(84)])
}

/// No control bytes but whitespace.
fn is_text(bytes: &[u8]) -> bool {
    bytes.iter().all(|&c| c >= 0x20 || matches!(c, b'\t' | b'\n' | b'\r' | b'\x0b' | b'\x0c'))
}

/// Is this a binary STL (exact size), as opposed to ASCII?
pub fn is_binary(bytes: &[u8]) -> bool {
    if binary_size(bytes) == Some(bytes.len() as u64) {
        return true;
    }
    !looks_ascii(bytes)
}

/// True if the bytes look like STL (for detection by content).
pub fn sniff(bytes: &[u8]) -> bool {
    binary_size(bytes) == Some(bytes.len() as u64) || looks_ascii(bytes)
}

#[derive(Debug, Clone)]
enum Flavour {
    Binary,
    /// Per facet: the spans of its normal's three numbers, then of its vertices' coordinates.
    Ascii {
        normals: Vec<[Span; 3]>,
        coords: Vec<[Span; 3]>,
    },
}

/// What a write needs: the original bytes and, for ASCII, where the numbers are.
#[derive(Debug, Clone)]
pub struct StlDoc {
    bytes: Vec<u8>,
    flavour: Flavour,
    /// First raw vertex and vertex count of each facet (binary: always 3).
    facets: Vec<(u32, u32)>,
}

impl StlDoc {
    /// True for a binary STL.
    pub fn is_binary(&self) -> bool {
        matches!(self.flavour, Flavour::Binary)
    }
}

/// Parses the file's bytes, keeping a copy of them to write the marked file from.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, StlDoc)> {
    let (mesh, mut doc) = parse(bytes)?;
    doc.bytes = bytes.to_vec();
    Ok((mesh, doc))
}

/// [`read`] taking the bytes, which the document keeps without a copy (on a 10 M-vertex scan,
/// hundreds of megabytes less).
pub fn read_owned(bytes: Vec<u8>) -> Result<(RawMesh, StlDoc)> {
    let (mesh, mut doc) = parse(&bytes)?;
    doc.bytes = bytes;
    Ok((mesh, doc))
}

/// Parses STL bytes (either flavour).
fn parse(bytes: &[u8]) -> Result<(RawMesh, StlDoc)> {
    if !is_binary(bytes) {
        return read_ascii(bytes);
    }
    // Text that does not start with "solid" is no binary STL either: a binary one whose first
    // 84 bytes are all printable declares over 151 million facets (7.5 GB).
    if binary_size(bytes) != Some(bytes.len() as u64) && is_text(&bytes[..bytes.len().min(512)]) {
        return Err(plain_err(
            FORMAT,
            "wrong magic: neither ASCII STL (which starts with 'solid') nor binary STL \
             (84 + 50 bytes per facet)",
        ));
    }
    read_binary(bytes)
}

fn read_binary(b: &[u8]) -> Result<(RawMesh, StlDoc)> {
    if b.len() < 84 {
        return Err(byte_err(
            FORMAT,
            b.len(),
            format!("truncated: a binary STL starts with an 84-byte header, the file has {} bytes", b.len()),
        ));
    }
    let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as u64;
    check_count(FORMAT, "triangles", n, 50, b.len() as u64 - 84)?;
    let n = n as usize;
    // 3·n vertices must be numbered with u32.
    if n > (u32::MAX / 3) as usize {
        return Err(MeshmarkError::CountTooLarge {
            format: FORMAT,
            what: "triangles",
            declared: n as u64,
            possible: (u32::MAX / 3) as u64,
        });
    }
    let mut positions = Vec::with_capacity(3 * n);
    let mut triangles = Vec::with_capacity(n);
    let mut facets = Vec::with_capacity(n);
    for f in 0..n {
        let rec = &b[84 + 50 * f..84 + 50 * f + 50];
        for v in 0..3 {
            let mut p = [0.0f64; 3];
            for (k, c) in p.iter_mut().enumerate() {
                let o = 12 + 12 * v + 4 * k;
                *c = f32::from_le_bytes(rec[o..o + 4].try_into().unwrap()) as f64;
            }
            if !p.iter().all(|c| c.is_finite()) {
                return Err(MeshmarkError::NonFinite { vertex: positions.len() });
            }
            positions.push(p);
        }
        let i = 3 * f as u32;
        triangles.push([i, i + 1, i + 2]);
        facets.push((i, 3));
    }
    Ok((RawMesh { positions, triangles }, StlDoc { bytes: Vec::new(), flavour: Flavour::Binary, facets }))
}

fn expect(lx: &mut Lexer, word: &str) -> Result<Span> {
    match lx.next_token() {
        Some(t) if lx.text(t).eq_ignore_ascii_case(word.as_bytes()) => Ok(t),
        Some(t) => Err(line_err(FORMAT, lx.line, format!("expected '{word}', found '{}'", show(lx.text(t))))),
        None => Err(line_err(FORMAT, lx.line, format!("truncated: the file ends where '{word}' was expected"))),
    }
}

fn vertex(lx: &mut Lexer) -> Result<([f64; 3], [Span; 3])> {
    let mut p = [0.0f64; 3];
    let mut s = [Span::default(); 3];
    for k in 0..3 {
        let t = lx.next_token().ok_or_else(|| line_err(FORMAT, lx.line, "truncated: the file ends inside a vertex"))?;
        let tok = lx.text(t);
        p[k] = parse_f64(tok)
            .ok_or_else(|| line_err(FORMAT, lx.line, format!("bad vertex coordinate '{}'", show(tok))))?;
        s[k] = t;
    }
    Ok((p, s))
}

fn read_ascii(bytes: &[u8]) -> Result<(RawMesh, StlDoc)> {
    let lf = cr_as_lf(bytes);
    let b: &[u8] = lf.as_deref().unwrap_or(bytes);
    let mut lx = Lexer::new(b, bom_len(b), None);
    let mut positions: Vec<[f64; 3]> = Vec::with_capacity(b.len() / 100);
    let mut coords: Vec<[Span; 3]> = Vec::with_capacity(b.len() / 100);
    let mut normals: Vec<[Span; 3]> = Vec::with_capacity(b.len() / 300);
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(b.len() / 300);
    let mut facets: Vec<(u32, u32)> = Vec::with_capacity(b.len() / 300);
    let mut solids = 0usize;
    // One or more "solid name ... endsolid name" blocks.
    while let Some(t) = lx.next_token() {
        if !lx.text(t).eq_ignore_ascii_case(b"solid") {
            return Err(line_err(FORMAT, lx.line, format!("expected 'solid', found '{}'", show(lx.text(t)))));
        }
        solids += 1;
        lx.skip_line(); // the solid's name
                        // A missing final "endsolid" (the file ends after a facet) is common enough to forgive.
        let facets_before = facets.len();
        let mut closed = false;
        while let Some(t) = lx.next_token() {
            let word = lx.text(t);
            if word.eq_ignore_ascii_case(b"endsolid") {
                lx.skip_line();
                closed = true;
                break;
            }
            if !word.eq_ignore_ascii_case(b"facet") {
                return Err(line_err(
                    FORMAT,
                    lx.line,
                    format!("expected 'facet' or 'endsolid', found '{}'", show(word)),
                ));
            }
            expect(&mut lx, "normal")?;
            // Normals are recomputed on write and never read: any token will do (old
            // exporters write "-1.#IND00" or "nan" for degenerate facets).
            let mut ns = [Span::default(); 3];
            for n in ns.iter_mut() {
                *n = lx
                    .next_token()
                    .ok_or_else(|| line_err(FORMAT, lx.line, "truncated: the file ends inside a normal"))?;
            }
            expect(&mut lx, "outer")?;
            expect(&mut lx, "loop")?;
            let first = positions.len();
            loop {
                let line = lx.line;
                let t = lx
                    .next_token()
                    .ok_or_else(|| line_err(FORMAT, lx.line, "truncated: the file ends inside a facet"))?;
                let word = lx.text(t);
                if word.eq_ignore_ascii_case(b"endloop") {
                    break;
                }
                if !word.eq_ignore_ascii_case(b"vertex") {
                    return Err(line_err(
                        FORMAT,
                        line,
                        format!("expected 'vertex' or 'endloop', found '{}'", show(word)),
                    ));
                }
                let (p, s) = vertex(&mut lx)?;
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(MeshmarkError::NonFinite { vertex: positions.len() });
                }
                if positions.len() >= u32::MAX as usize {
                    return Err(line_err(FORMAT, line, "more than 2^32-1 vertices"));
                }
                positions.push(p);
                coords.push(s);
            }
            expect(&mut lx, "endfacet")?;
            let count = positions.len() - first;
            if count < 3 {
                return Err(line_err(
                    FORMAT,
                    lx.line,
                    format!("a facet needs at least 3 vertices, this one has {count}"),
                ));
            }
            let first = first as u32;
            for k in 1..count as u32 - 1 {
                triangles.push([first, first + k, first + k + 1]);
            }
            facets.push((first, count as u32));
            normals.push(ns);
        }
        if !closed && facets.len() == facets_before {
            return Err(line_err(FORMAT, lx.line, "truncated: the file ends before any facet or 'endsolid'"));
        }
    }
    if solids == 0 {
        return Err(plain_err(FORMAT, "the file is empty"));
    }
    Ok((
        RawMesh { positions, triangles },
        StlDoc { bytes: Vec::new(), flavour: Flavour::Ascii { normals, coords }, facets },
    ))
}

/// Unit normal of a polygon (Newell's method; the plain cross product for a triangle);
/// zero for a degenerate one.
pub(super) fn normal(pts: &[[f64; 3]]) -> [f64; 3] {
    let mut n = [0.0f64; 3];
    for i in 0..pts.len() {
        let a = pts[i];
        let b = pts[(i + 1) % pts.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        [n[0] / len, n[1] / len, n[2] / len]
    } else {
        [0.0; 3]
    }
}

impl StlDoc {
    /// The file with moved vertices rewritten and the normals of their facets recomputed;
    /// facets whose vertices did not move keep their bytes, normals included.
    pub fn write(&self, original: &[[f64; 3]], positions: &[[f64; 3]]) -> Vec<u8> {
        match &self.flavour {
            Flavour::Binary => {
                let mut out = self.bytes.clone();
                for (f, &(first, _)) in self.facets.iter().enumerate() {
                    let r = first as usize..first as usize + 3;
                    if original[r.clone()] == positions[r.clone()] {
                        continue;
                    }
                    let rec = &mut out[84 + 50 * f..84 + 50 * f + 50];
                    let n = normal(&positions[r.clone()]);
                    for k in 0..3 {
                        rec[4 * k..4 * k + 4].copy_from_slice(&(n[k] as f32).to_le_bytes());
                    }
                    for (v, p) in positions[r].iter().enumerate() {
                        for (k, c) in p.iter().enumerate() {
                            let o = 12 + 12 * v + 4 * k;
                            rec[o..o + 4].copy_from_slice(&(*c as f32).to_le_bytes());
                        }
                    }
                }
                out
            }
            Flavour::Ascii { normals, coords } => {
                let mut edits: Vec<Edit> = Vec::new();
                for (f, &(first, count)) in self.facets.iter().enumerate() {
                    let r = first as usize..(first + count) as usize;
                    if original[r.clone()] == positions[r.clone()] {
                        continue;
                    }
                    let n = normal(&positions[r.clone()]);
                    for k in 0..3 {
                        edits.push(Edit { span: normals[f][k], value: n[k], text: NumText::Float32 });
                    }
                    for v in r {
                        for k in 0..3 {
                            if original[v][k] != positions[v][k] {
                                edits.push(Edit { span: coords[v][k], value: positions[v][k], text: NumText::Float });
                            }
                        }
                    }
                }
                apply_edits(&self.bytes, &edits)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid tri\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   \
        vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n facet normal 0 0 -1\n  outer loop\n   \
        vertex 0 0 0\n   vertex 0 1 0\n   vertex 1 0 0\n  endloop\n endfacet\nendsolid tri\n";

    fn binary(tris: &[[[f32; 3]; 3]], header: &[u8]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..header.len()].copy_from_slice(header);
        b.extend((tris.len() as u32).to_le_bytes());
        for (i, t) in tris.iter().enumerate() {
            b.extend([0u8; 12]);
            for v in t {
                for c in v {
                    b.extend(c.to_le_bytes());
                }
            }
            b.extend((i as u16 + 0x100).to_le_bytes());
        }
        b
    }

    #[test]
    fn ascii_round_trip_and_normals() {
        let (m, d) = read(ASCII.as_bytes()).unwrap();
        assert!(!d.is_binary());
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(d.write(&m.positions, &m.positions), ASCII.as_bytes());
        let mut p = m.positions.clone();
        p[0][2] = 1.0; // first facet's first vertex goes up
        let out = String::from_utf8(d.write(&m.positions, &p)).unwrap();
        assert!(out.contains("vertex 0 0 1\n"), "{out}");
        let (m2, _) = read(out.as_bytes()).unwrap();
        assert_eq!(m2.positions, p);
        assert!(!out.contains("facet normal 0 0 1\n"), "{out}");
        assert!(out.contains("facet normal 0 0 -1\n"), "second facet untouched: {out}");
    }

    #[test]
    fn ascii_with_cr_line_ends() {
        let src = ASCII.replace('\n', "\r");
        let (m, d) = read(src.as_bytes()).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(d.write(&m.positions, &m.positions), src.as_bytes());
    }

    #[test]
    fn binary_with_solid_header() {
        let tris = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]; 2];
        let src = binary(&tris, b"solid but binary");
        let (m, d) = read(&src).unwrap();
        assert!(d.is_binary());
        assert_eq!(m.positions.len(), 6);
        assert_eq!(d.write(&m.positions, &m.positions), src);
        let mut p = m.positions.clone();
        p[4][0] = 2.0;
        let out = d.write(&m.positions, &p);
        assert_eq!(&out[..84], &src[..84]);
        assert_eq!(&out[84..134], &src[84..134]);
        assert_eq!(&out[84 + 50 + 48..], &src[84 + 50 + 48..], "attribute bytes kept");
        let nz = f32::from_le_bytes(out[84 + 50 + 8..84 + 50 + 12].try_into().unwrap());
        assert_eq!(nz, 1.0);
        // Bytes past the last facet (some exporters pad) are kept.
        let mut padded = binary(&tris, b"padded");
        padded.extend([0u8; 7]);
        let (m, d) = read(&padded).unwrap();
        assert_eq!(m.triangles.len(), 2);
        assert_eq!(d.write(&m.positions, &m.positions), padded);
    }

    #[test]
    fn errors() {
        let tris = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]; 2];
        let src = binary(&tris, b"binary");
        let e = read(&src[..src.len() - 1]).unwrap_err();
        assert!(matches!(e, MeshmarkError::CountTooLarge { declared: 2, possible: 1, .. }), "{e}");
        let e = read(&src[..50]).unwrap_err();
        assert!(e.to_string().contains("84-byte header"), "{e}");
        let mut bad = src.clone();
        bad[80..84].copy_from_slice(&0x8000_0000u32.to_le_bytes());
        assert!(matches!(read(&bad).unwrap_err(), MeshmarkError::CountTooLarge { .. }));
        let mut nan = src.clone();
        nan[84 + 50 + 12 + 16..84 + 50 + 12 + 20].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(read(&nan).unwrap_err(), MeshmarkError::NonFinite { vertex: 4 });
        let cut = &ASCII[..ASCII.find("vertex 0 1 0").unwrap()];
        let e = read(cut.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("truncated"), "{e}");
        let e = read(ASCII.replace("vertex 1 0 0", "vertex 1 0 q").as_bytes()).unwrap_err();
        assert!(e.to_string().contains("line 5: bad vertex coordinate 'q'"), "{e}");
        let e = read(ASCII.replace("outer", "inner").as_bytes()).unwrap_err();
        assert!(e.to_string().contains("line 3: expected 'outer'"), "{e}");
    }
}
