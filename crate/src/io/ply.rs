//! Stanford PLY (ascii, binary_little_endian, binary_big_endian): the header, the `vertex`
//! element's x/y/z (any scalar type, any position among other properties) and the `face`
//! element's index lists. A write changes only coordinate bytes, each in its declared type.

use super::common::{
    apply_edits, byte_err, check_count, fan, line_err, parse_f64, parse_int_lenient, plain_err, push_vertex_edits,
    show, Edit, Lexer, NumText, Span,
};
use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

const FORMAT: &str = "PLY";

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    /// `char` / `int8`.
    I8,
    /// `uchar` / `uint8`.
    U8,
    /// `short` / `int16`.
    I16,
    /// `ushort` / `uint16`.
    U16,
    /// `int` / `int32`.
    I32,
    /// `uint` / `uint32`.
    U32,
    /// `float` / `float32`.
    F32,
    /// `double` / `float64`.
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in bytes.
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_int(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Reads one value at the start of `b` (which holds at least `size()` bytes).
    #[inline]
    fn read(self, b: &[u8], big: bool) -> f64 {
        macro_rules! rd {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap();
                (if big { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => rd!(i16, 2),
            Scalar::U16 => rd!(u16, 2),
            Scalar::I32 => rd!(i32, 4),
            Scalar::U32 => rd!(u32, 4),
            Scalar::F32 => rd!(f32, 4),
            Scalar::F64 => rd!(f64, 8),
        }
    }

    /// Reads an integer value (count or index) at the start of `b`.
    #[inline]
    fn read_int(self, b: &[u8], big: bool) -> i64 {
        // Float counts and indices are refused when the header is read.
        assert!(self.is_int(), "float count or index");
        // Every integer type here (at most 32 bits) is exact as an f64.
        self.read(b, big) as i64
    }

    /// Writes `v` in this type into `out` (rounding and saturating for integer types).
    fn write(self, v: f64, out: &mut [u8], big: bool) {
        macro_rules! wr {
            ($x:expr) => {{
                let x = $x;
                let a = if big { x.to_be_bytes() } else { x.to_le_bytes() };
                out[..a.len()].copy_from_slice(&a);
            }};
        }
        let r = v.round();
        match self {
            Scalar::I8 => wr!(r as i8),
            Scalar::U8 => wr!(r as u8),
            Scalar::I16 => wr!(r as i16),
            Scalar::U16 => wr!(r as u16),
            Scalar::I32 => wr!(r as i32),
            Scalar::U32 => wr!(r as u32),
            Scalar::F32 => wr!(v as f32),
            Scalar::F64 => wr!(v),
        }
    }
}

/// How the body is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// `format ascii 1.0`.
    Ascii,
    /// `format binary_little_endian 1.0`.
    LittleEndian,
    /// `format binary_big_endian 1.0`.
    BigEndian,
}

#[derive(Debug, Clone)]
enum PropKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Property {
    name: Vec<u8>,
    kind: PropKind,
}

#[derive(Debug, Clone)]
struct Element {
    name: Vec<u8>,
    count: u64,
    props: Vec<Property>,
    /// Header line that declared it, for messages.
    line: usize,
}

/// What a reader needs to write the file back.
#[derive(Debug, Clone)]
pub struct PlyDoc {
    bytes: Vec<u8>,
    encoding: Encoding,
    /// The declared types of x, y and z.
    types: [Scalar; 3],
    /// Where x, y and z of each vertex are.
    coords: Coords,
}

/// Where a PLY's coordinates lie in its bytes.
#[derive(Debug, Clone)]
enum Coords {
    /// Byte ranges of x, y and z of each vertex (ASCII: the token; binary: the value).
    Spans(Vec<[Span; 3]>),
    /// A binary vertex element of scalars only: every record has one size, so each coordinate
    /// lies `stride` bytes after the one before. Saves 24 bytes a vertex (240 MB on a 10 M scan).
    Strided { first: [Span; 3], stride: usize, count: usize },
}

impl Coords {
    fn span(&self, i: usize, k: usize) -> Span {
        match self {
            Coords::Spans(s) => s[i][k],
            Coords::Strided { first, stride, .. } => Span::new(first[k].start + i * stride, first[k].end + i * stride),
        }
    }

    fn len(&self) -> usize {
        match self {
            Coords::Spans(s) => s.len(),
            Coords::Strided { count, .. } => *count,
        }
    }
}

impl PlyDoc {
    /// The body encoding of the file read.
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    body: usize,
}

fn split_ws(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|c| c.is_ascii_whitespace()).filter(|t| !t.is_empty())
}

fn parse_header(b: &[u8]) -> Result<Header> {
    if !b.starts_with(b"ply") || !matches!(b.get(3), Some(b'\n' | b'\r' | b' ')) {
        return Err(plain_err(FORMAT, "wrong magic: a PLY file starts with the line 'ply'"));
    }
    if !b.windows(10).any(|w| w == b"end_header") {
        return Err(plain_err(FORMAT, "truncated header: no 'end_header' line"));
    }
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= b.len() {
            return Err(plain_err(FORMAT, "truncated header: no 'end_header' line"));
        }
        let end = b[pos..].iter().position(|&c| c == b'\n').map(|i| pos + i).unwrap_or(b.len());
        let next = end + 1;
        let line = &b[pos..end];
        line_no += 1;
        pos = next.min(b.len());
        let mut it = split_ws(line);
        let Some(kw) = it.next() else {
            continue;
        };
        match kw {
            b"ply" if line_no == 1 => {}
            b"comment" | b"obj_info" => {}
            b"format" => {
                encoding = Some(match it.next() {
                    Some(b"ascii") => Encoding::Ascii,
                    Some(b"binary_little_endian") => Encoding::LittleEndian,
                    Some(b"binary_big_endian") => Encoding::BigEndian,
                    other => {
                        return Err(line_err(
                            FORMAT,
                            line_no,
                            format!("unknown format '{}'", show(other.unwrap_or(b""))),
                        ))
                    }
                });
            }
            b"element" => {
                let (Some(name), Some(count)) = (it.next(), it.next()) else {
                    return Err(line_err(FORMAT, line_no, "'element' needs a name and a count"));
                };
                let count = std::str::from_utf8(count)
                    .ok()
                    .and_then(|s| s.parse::<u64>().ok())
                    .ok_or_else(|| line_err(FORMAT, line_no, format!("bad element count '{}'", show(count))))?;
                elements.push(Element { name: name.to_vec(), count, props: Vec::new(), line: line_no });
            }
            b"property" => {
                let Some(el) = elements.last_mut() else {
                    return Err(line_err(FORMAT, line_no, "'property' before any 'element'"));
                };
                let ty = it.next().unwrap_or(b"");
                let bad_type = |t: &[u8]| line_err(FORMAT, line_no, format!("unknown property type '{}'", show(t)));
                let (kind, name) = if ty == b"list" {
                    let c = it.next().unwrap_or(b"");
                    let i = it.next().unwrap_or(b"");
                    let count = Scalar::parse(c).ok_or_else(|| bad_type(c))?;
                    let item = Scalar::parse(i).ok_or_else(|| bad_type(i))?;
                    if !count.is_int() {
                        return Err(line_err(FORMAT, line_no, "a list count must have an integer type"));
                    }
                    (PropKind::List { count, item }, it.next())
                } else {
                    (PropKind::Scalar(Scalar::parse(ty).ok_or_else(|| bad_type(ty))?), it.next())
                };
                let Some(name) = name else {
                    return Err(line_err(FORMAT, line_no, "'property' needs a name"));
                };
                el.props.push(Property { name: name.to_vec(), kind });
            }
            b"end_header" => break,
            other => return Err(line_err(FORMAT, line_no, format!("unknown header keyword '{}'", show(other)))),
        }
    }
    let encoding = encoding.ok_or_else(|| plain_err(FORMAT, "the header has no 'format' line"))?;
    Ok(Header { encoding, elements, body: pos })
}

/// Where x, y, z and the face indices are, resolved from the header.
struct Layout {
    vertex_el: usize,
    xyz: [usize; 3],
    types: [Scalar; 3],
    face: Option<(usize, usize)>,
    n_vertices: usize,
}

fn layout(h: &Header) -> Result<Layout> {
    let vertex_el = h
        .elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or_else(|| plain_err(FORMAT, "the header declares no 'vertex' element"))?;
    let v = &h.elements[vertex_el];
    let mut xyz = [0usize; 3];
    let mut types = [Scalar::F32; 3];
    for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
        let i = v
            .props
            .iter()
            .position(|p| p.name == axis.as_bytes())
            .ok_or_else(|| line_err(FORMAT, v.line, format!("the 'vertex' element has no '{axis}' property")))?;
        match v.props[i].kind {
            PropKind::Scalar(t) => types[k] = t,
            PropKind::List { .. } => return Err(line_err(FORMAT, v.line, "a vertex coordinate cannot be a list")),
        }
        xyz[k] = i;
    }
    if v.count > u32::MAX as u64 {
        return Err(MeshmarkError::CountTooLarge {
            format: FORMAT,
            what: "vertices",
            declared: v.count,
            possible: u32::MAX as u64,
        });
    }
    let mut face = None;
    if let Some(fi) = h.elements.iter().position(|e| e.name == b"face") {
        let f = &h.elements[fi];
        if let Some(pi) = f.props.iter().position(|p| p.name == b"vertex_indices" || p.name == b"vertex_index") {
            match f.props[pi].kind {
                PropKind::List { item, .. } if item.is_int() => face = Some((fi, pi)),
                PropKind::List { .. } => {
                    return Err(line_err(FORMAT, f.line, "face indices must have an integer type"))
                }
                PropKind::Scalar(_) => return Err(line_err(FORMAT, f.line, "face indices must be a list property")),
            }
        }
    }
    Ok(Layout { vertex_el, xyz, types, face, n_vertices: v.count as usize })
}

/// Refuses headers whose counts cannot fit in the body: every instance takes at least its
/// fixed bytes (binary) or one character and one separator per property (ASCII).
fn check_counts(h: &Header, body_len: u64) -> Result<()> {
    let mut left = body_len + if h.encoding == Encoding::Ascii { 1 } else { 0 };
    for e in &h.elements {
        let min: u64 = match h.encoding {
            Encoding::Ascii => 2 * e.props.len() as u64,
            _ => e
                .props
                .iter()
                .map(|p| match p.kind {
                    PropKind::Scalar(t) => t.size() as u64,
                    PropKind::List { count, .. } => count.size() as u64,
                })
                .sum(),
        };
        let what = match e.name.as_slice() {
            b"vertex" => "vertices",
            b"face" => "faces",
            _ => "elements",
        };
        check_count(FORMAT, what, e.count, min, left)?;
        left -= e.count * min;
    }
    Ok(())
}

fn index_of(v: i64, n: usize, face: usize) -> Result<u32> {
    if v < 0 || v as u64 >= n as u64 {
        return Err(MeshmarkError::IndexOutOfRange { face, index: v, vertices: n });
    }
    Ok(v as u32)
}

/// What the body readers fill: positions with the byte spans of their coordinates, triangles
/// (polygons fanned), and the scratch list a polygon's indices go through.
struct Parsed {
    positions: Vec<[f64; 3]>,
    coords: Vec<[Span; 3]>,
    /// Whether every vertex's spans are kept (else only the first's).
    keep_spans: bool,
    triangles: Vec<[u32; 3]>,
    poly: Vec<u32>,
}

/// Parses the file's bytes, keeping a copy of them to write the marked file from.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, PlyDoc)> {
    let (mesh, mut doc) = parse(bytes)?;
    doc.bytes = bytes.to_vec();
    Ok((mesh, doc))
}

/// [`read`] taking the bytes, which the document keeps without a copy (on a 10 M-vertex scan,
/// hundreds of megabytes less).
pub fn read_owned(bytes: Vec<u8>) -> Result<(RawMesh, PlyDoc)> {
    let (mesh, mut doc) = parse(&bytes)?;
    doc.bytes = bytes;
    Ok((mesh, doc))
}

/// Parses PLY bytes.
fn parse(bytes: &[u8]) -> Result<(RawMesh, PlyDoc)> {
    let h = parse_header(bytes)?;
    let lay = layout(&h)?;
    check_counts(&h, (bytes.len() - h.body) as u64)?;
    let nv = lay.n_vertices;
    let face_count = lay.face.map(|(fi, _)| h.elements[fi].count as usize).unwrap_or(0);
    let v = &h.elements[lay.vertex_el];
    let stride: Option<usize> = match h.encoding {
        Encoding::Ascii => None,
        _ => v
            .props
            .iter()
            .map(|p| match p.kind {
                PropKind::Scalar(t) => Some(t.size()),
                PropKind::List { .. } => None,
            })
            .sum(),
    };
    let mut out = Parsed {
        positions: Vec::with_capacity(nv),
        // With a fixed stride only the first vertex's spans are kept.
        coords: Vec::with_capacity(if stride.is_some() { 1 } else { nv }),
        keep_spans: stride.is_none(),
        triangles: Vec::with_capacity(face_count),
        poly: Vec::with_capacity(16),
    };
    match h.encoding {
        Encoding::Ascii => read_ascii(bytes, &h, &lay, &mut out)?,
        _ => read_binary(bytes, &h, &lay, &mut out)?,
    }
    let Parsed { positions, coords, triangles, .. } = out;
    let coords = match (stride, coords.first()) {
        (Some(stride), Some(&first)) => Coords::Strided { first, stride, count: positions.len() },
        _ => Coords::Spans(coords),
    };
    Ok((RawMesh { positions, triangles }, PlyDoc { bytes: Vec::new(), encoding: h.encoding, types: lay.types, coords }))
}

/// What the readers do with an element's instances: keep their coordinates (the vertex element)
/// or triangulate the list property `face_prop` (the face element).
#[derive(Clone, Copy)]
struct Role {
    vertex: bool,
    face_prop: Option<usize>,
}

/// Reads every instance of every element with properties, in file order, both encodings alike:
/// `instance(element, i, role, p, s)` reads one instance's properties, filling a vertex's
/// coordinates `p` and their spans `s`; each vertex is then checked and kept.
fn read_elements(
    h: &Header,
    lay: &Layout,
    positions: &mut Vec<[f64; 3]>,
    coords: &mut Vec<[Span; 3]>,
    keep_spans: bool,
    mut instance: impl FnMut(&Element, u64, Role, &mut [f64; 3], &mut [Span; 3]) -> Result<()>,
) -> Result<()> {
    for (ei, e) in h.elements.iter().enumerate() {
        if e.props.is_empty() {
            continue;
        }
        let face_prop = match lay.face {
            Some((fi, pi)) if fi == ei => Some(pi),
            _ => None,
        };
        let role = Role { vertex: ei == lay.vertex_el, face_prop };
        for i in 0..e.count {
            let mut p = [0.0f64; 3];
            let mut s = [Span::default(); 3];
            instance(e, i, role, &mut p, &mut s)?;
            if role.vertex {
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(MeshmarkError::NonFinite { vertex: positions.len() });
                }
                if keep_spans || coords.is_empty() {
                    coords.push(s);
                }
                positions.push(p);
            }
        }
    }
    Ok(())
}

fn read_binary(b: &[u8], h: &Header, lay: &Layout, out: &mut Parsed) -> Result<()> {
    let Parsed { positions, coords, keep_spans, triangles, poly } = out;
    let big = h.encoding == Encoding::BigEndian;
    let mut pos = h.body;
    let truncated = |pos: usize, e: &Element, i: u64| {
        byte_err(
            FORMAT,
            pos,
            format!(
                "truncated: '{}' {} of {} runs past the end of the file ({} bytes)",
                show(&e.name),
                i + 1,
                e.count,
                b.len()
            ),
        )
    };
    read_elements(h, lay, positions, coords, *keep_spans, |e, i, role, p, s| {
        for (pi, prop) in e.props.iter().enumerate() {
            match prop.kind {
                PropKind::Scalar(t) => {
                    let sz = t.size();
                    if pos + sz > b.len() {
                        return Err(truncated(pos, e, i));
                    }
                    if role.vertex {
                        for k in 0..3 {
                            if lay.xyz[k] == pi {
                                p[k] = t.read(&b[pos..], big);
                                s[k] = Span::new(pos, pos + sz);
                            }
                        }
                    }
                    pos += sz;
                }
                PropKind::List { count, item } => {
                    let cs = count.size();
                    if pos + cs > b.len() {
                        return Err(truncated(pos, e, i));
                    }
                    let n = count.read_int(&b[pos..], big);
                    if n < 0 {
                        return Err(byte_err(FORMAT, pos, format!("negative list count {n}")));
                    }
                    pos += cs;
                    let is = item.size();
                    let len = (n as u64).saturating_mul(is as u64);
                    if len > (b.len() - pos) as u64 {
                        return Err(truncated(pos, e, i));
                    }
                    if role.face_prop == Some(pi) {
                        poly.clear();
                        for j in 0..n as usize {
                            let v = item.read_int(&b[pos + j * is..], big);
                            poly.push(index_of(v, lay.n_vertices, i as usize)?);
                        }
                        fan(poly, triangles);
                    }
                    pos += len as usize;
                }
            }
        }
        Ok(())
    })
}

fn read_ascii(b: &[u8], h: &Header, lay: &Layout, out: &mut Parsed) -> Result<()> {
    let Parsed { positions, coords, keep_spans, triangles, poly } = out;
    let header_lines = b[..h.body].iter().filter(|&&c| c == b'\n').count();
    let mut lx = Lexer::new(b, h.body, None);
    lx.line = header_lines + 1;
    read_elements(h, lay, positions, coords, *keep_spans, |e, i, role, p, s| {
        let next = |lx: &mut Lexer| -> Result<Span> {
            lx.next_token().ok_or_else(|| {
                line_err(
                    FORMAT,
                    lx.line,
                    format!("truncated: the file ends inside '{}' {} of {}", show(&e.name), i + 1, e.count),
                )
            })
        };
        for (pi, prop) in e.props.iter().enumerate() {
            match prop.kind {
                PropKind::Scalar(_) => {
                    let t = next(&mut lx)?;
                    if role.vertex {
                        for k in 0..3 {
                            if lay.xyz[k] == pi {
                                let tok = lx.text(t);
                                p[k] = parse_f64(tok).ok_or_else(|| {
                                    line_err(FORMAT, lx.line, format!("bad coordinate '{}'", show(tok)))
                                })?;
                                s[k] = t;
                            }
                        }
                    }
                }
                PropKind::List { .. } => {
                    let t = next(&mut lx)?;
                    let tok = lx.text(t);
                    let n = parse_int_lenient(tok)
                        .filter(|&n| n >= 0)
                        .ok_or_else(|| line_err(FORMAT, lx.line, format!("bad list count '{}'", show(tok))))?;
                    // Each item takes at least two bytes; a count past that is a lie.
                    if n as u64 > ((b.len() - lx.pos) as u64).div_ceil(2) {
                        return Err(line_err(
                            FORMAT,
                            lx.line,
                            format!(
                                "truncated: a list of {n} items does not fit in the {} bytes left",
                                b.len() - lx.pos
                            ),
                        ));
                    }
                    let is_face = role.face_prop == Some(pi);
                    if is_face {
                        poly.clear();
                    }
                    for _ in 0..n {
                        let t = next(&mut lx)?;
                        if is_face {
                            let tok = lx.text(t);
                            let v = parse_int_lenient(tok).ok_or_else(|| {
                                line_err(FORMAT, lx.line, format!("bad vertex index '{}'", show(tok)))
                            })?;
                            poly.push(index_of(v, lay.n_vertices, i as usize)?);
                        }
                    }
                    if is_face {
                        fan(poly, triangles);
                    }
                }
            }
        }
        Ok(())
    })
}

impl PlyDoc {
    /// The file with changed coordinates rewritten in their declared types; all else verbatim.
    pub fn write(&self, original: &[[f64; 3]], positions: &[[f64; 3]]) -> Vec<u8> {
        match self.encoding {
            Encoding::Ascii => {
                let text = self.types.map(|t| if t.is_int() { NumText::Int } else { NumText::Float });
                let mut edits: Vec<Edit> = Vec::new();
                for (i, (o, p)) in original.iter().zip(positions).enumerate().take(self.coords.len()) {
                    if o != p {
                        let s = [0, 1, 2].map(|k| self.coords.span(i, k));
                        push_vertex_edits(&mut edits, &s, o, p, text);
                    }
                }
                apply_edits(&self.bytes, &edits)
            }
            enc => {
                let big = enc == Encoding::BigEndian;
                let mut out = self.bytes.clone();
                for (i, (o, p)) in original.iter().zip(positions).enumerate().take(self.coords.len()) {
                    for k in 0..3 {
                        if o[k] != p[k] {
                            let s = self.coords.span(i, k);
                            self.types[k].write(p[k], &mut out[s.start..s.end], big);
                        }
                    }
                }
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\n\
        property uchar red\nproperty float x\nproperty float nx\nproperty float y\nproperty float z\n\
        element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n\
        element edge 1\nproperty int a\nproperty int b\nend_header\n\
        255 0 0 0 0\n0 1 0 0 0\n7 1 0 1 0\n1 0 0 1 0.5\n4 0 1 2 3 9\n3 0 2 3 1\n0 1\n";

    #[test]
    fn ascii_with_extra_properties() {
        let (m, d) = read(ASCII.as_bytes()).unwrap();
        assert_eq!(m.positions, vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.5]]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
        assert_eq!(d.write(&m.positions, &m.positions), ASCII.as_bytes());
        let mut p = m.positions.clone();
        p[3][2] = 0.25;
        let out = d.write(&m.positions, &p);
        assert_eq!(String::from_utf8(out).unwrap(), ASCII.replace("1 0 0 1 0.5\n", "1 0 0 1 0.25\n"));
    }

    #[test]
    fn header_errors() {
        let e = read(b"plx\n").unwrap_err();
        assert!(e.to_string().contains("wrong magic"), "{e}");
        let e = read(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n").unwrap_err();
        assert!(e.to_string().contains("end_header"), "{e}");
        let e = read(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n").unwrap_err();
        assert!(e.to_string().contains("line 4: unknown property type 'quad'"), "{e}");
        let e = read(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n")
            .unwrap_err();
        assert!(e.to_string().contains("no 'z' property"), "{e}");
    }

    #[test]
    fn huge_counts_are_refused_before_allocating() {
        let src = b"ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\n\
            property float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
        let e = read(src).unwrap_err();
        assert_eq!(
            e,
            MeshmarkError::CountTooLarge { format: "PLY", what: "vertices", declared: 2147483648, possible: 0 }
        );
        let src = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 99999999999\nproperty list uchar int vertex_indices\nend_header\n\
            0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        let e = read(src).unwrap_err();
        assert!(matches!(e, MeshmarkError::CountTooLarge { what: "faces", .. }), "{e}");
    }

    #[test]
    fn binary_both_endians() {
        for big in [false, true] {
            let mut src = format!(
                "ply\nformat {} 1.0\nelement vertex 3\nproperty double z\nproperty short s\n\
                 property float x\nproperty list uchar uchar junk\nproperty float y\n\
                 element face 1\nproperty list int uint vertex_index\nend_header\n",
                if big { "binary_big_endian" } else { "binary_little_endian" }
            )
            .into_bytes();
            let pts = [[1.0f32, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]];
            for (i, q) in pts.iter().enumerate() {
                let e = |x: &[u8]| x.to_vec();
                let z = if big { (q[2] as f64).to_be_bytes() } else { (q[2] as f64).to_le_bytes() };
                src.extend(e(&z));
                src.extend(if big { (-5i16).to_be_bytes() } else { (-5i16).to_le_bytes() });
                src.extend(if big { q[0].to_be_bytes() } else { q[0].to_le_bytes() });
                src.push(i as u8);
                src.extend(std::iter::repeat_n(0xAB, i));
                src.extend(if big { q[1].to_be_bytes() } else { q[1].to_le_bytes() });
            }
            src.extend(if big { 3i32.to_be_bytes() } else { 3i32.to_le_bytes() });
            for j in [2u32, 1, 0] {
                src.extend(if big { j.to_be_bytes() } else { j.to_le_bytes() });
            }
            src.extend(b"trailing");
            let (m, d) = read(&src).unwrap();
            assert_eq!(m.positions, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]);
            assert_eq!(m.triangles, vec![[2, 1, 0]]);
            assert_eq!(d.write(&m.positions, &m.positions), src);
            let mut p = m.positions.clone();
            p[1] = [4.5, 5.0, -6.25];
            let out = d.write(&m.positions, &p);
            let (m2, _) = read(&out).unwrap();
            assert_eq!(m2.positions, p);
            let diff = out.iter().zip(&src).filter(|(a, b)| a != b).count();
            assert!(diff > 0 && diff <= 12, "{diff}");
            // Truncation names the byte offset.
            let e = read(&src[..src.len() - 20]).unwrap_err();
            assert!(e.to_string().contains("byte offset"), "{e}");
            // Out-of-range index.
            let mut bad = src.clone();
            let at = bad.len() - 8 - 12;
            bad[at..at + 4].copy_from_slice(&if big { 3u32.to_be_bytes() } else { 3u32.to_le_bytes() });
            assert!(matches!(read(&bad).unwrap_err(), MeshmarkError::IndexOutOfRange { index: 3, .. }));
        }
    }
}
