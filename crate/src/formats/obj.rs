//! Wavefront OBJ: `v` lines are read (and rewritten in place), faces are triangulated as fans;
//! every other byte of the file is kept verbatim on write.

use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

/// Where each vertex's coordinates sit in the file, so a write touches nothing else.
#[derive(Debug, Clone)]
pub struct ObjDoc {
    bytes: Vec<u8>,
    /// Byte range of the three coordinate tokens of each `v` line.
    coord_spans: Vec<(usize, usize)>,
    original: Vec<[f64; 3]>,
}

fn err(line: usize, detail: impl std::fmt::Display) -> MeshmarkError {
    MeshmarkError::Parse {
        format: "OBJ",
        detail: format!("line {line}: {detail}"),
    }
}

/// Parses OBJ bytes.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, ObjDoc)> {
    let mut positions = Vec::new();
    let mut spans = Vec::new();
    let mut triangles = Vec::new();
    let mut face_no = 0usize;
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut poly: Vec<u32> = Vec::new();
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map(|e| pos + e)
            .unwrap_or(bytes.len());
        let line = &bytes[pos..end];
        line_no += 1;
        let start = pos;
        pos = end + 1;
        let text = std::str::from_utf8(line).map_err(|_| err(line_no, "not UTF-8 text"))?;
        let trimmed = text.trim_start();
        let lead = text.len() - trimmed.len();
        let mut it = trimmed.split_ascii_whitespace();
        match it.next() {
            Some("v") => {
                let after_v = lead + 1;
                let rest = &text[after_v..];
                let coord_start = after_v + (rest.len() - rest.trim_start().len());
                let mut p = [0.0f64; 3];
                let mut cend = coord_start;
                let mut cursor = coord_start;
                for c in &mut p {
                    let tail = &text[cursor..];
                    let skip = tail.len() - tail.trim_start().len();
                    let tok_start = cursor + skip;
                    let tok_len = text[tok_start..]
                        .find(|ch: char| ch.is_ascii_whitespace())
                        .unwrap_or(text.len() - tok_start);
                    let tok = &text[tok_start..tok_start + tok_len];
                    if tok.is_empty() {
                        return Err(err(line_no, "a vertex needs 3 coordinates"));
                    }
                    *c = tok
                        .parse::<f64>()
                        .map_err(|_| err(line_no, format!("bad coordinate '{tok}'")))?;
                    cursor = tok_start + tok_len;
                    cend = cursor;
                }
                positions.push(p);
                spans.push((start + coord_start, start + cend));
            }
            Some("f") => {
                poly.clear();
                for tok in it {
                    let idx = tok.split('/').next().unwrap_or("");
                    let i: i64 = idx
                        .parse()
                        .map_err(|_| err(line_no, format!("bad face index '{tok}'")))?;
                    let n = positions.len() as i64;
                    let resolved = if i > 0 {
                        i - 1
                    } else if i < 0 {
                        n + i
                    } else {
                        -1
                    };
                    if resolved < 0 || resolved >= n {
                        return Err(MeshmarkError::IndexOutOfRange {
                            face: face_no,
                            index: i,
                            vertices: positions.len(),
                        });
                    }
                    poly.push(resolved as u32);
                }
                if poly.len() < 3 {
                    return Err(err(line_no, "a face needs at least 3 vertices"));
                }
                for k in 1..poly.len() - 1 {
                    triangles.push([poly[0], poly[k], poly[k + 1]]);
                }
                face_no += 1;
            }
            _ => {}
        }
    }
    let mesh = RawMesh {
        positions: positions.clone(),
        triangles,
    };
    Ok((
        mesh,
        ObjDoc {
            bytes: bytes.to_vec(),
            coord_spans: spans,
            original: positions,
        },
    ))
}

impl ObjDoc {
    /// The file with every changed vertex's coordinates rewritten; unchanged lines stay byte-identical.
    pub fn write(&self, positions: &[[f64; 3]]) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.bytes.len() + self.bytes.len() / 4);
        let mut last = 0usize;
        for ((s, e), (p, o)) in self
            .coord_spans
            .iter()
            .zip(positions.iter().zip(&self.original))
        {
            if p == o {
                continue;
            }
            out.extend_from_slice(&self.bytes[last..*s]);
            out.extend_from_slice(format!("{} {} {}", p[0], p[1], p[2]).as_bytes());
            last = *e;
        }
        out.extend_from_slice(&self.bytes[last..]);
        out
    }
}
