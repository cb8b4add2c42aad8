//! 3MF packages (3D Manufacturing Format): finds the model part through the package's
//! relationships, reads every mesh object the build prints into one world-space mesh (build item
//! and component transforms applied, each object once, placed by its first use), and writes the
//! package back with only vertex coordinates of the model part changed, that one ZIP entry
//! re-deflated and every other entry, attribute and the unit kept byte for byte.

use super::common::{apply_edits, placed_again, plain_err, push_vertex_edits, Edit, NumText, Span, OTHER_PLACEMENTS};
use crate::error::MeshmarkError;
use crate::mesh::RawMesh;
use xml::{Event, Reader};

mod xml;
mod zip;

#[cfg(test)]
mod tests;

const FORMAT: &str = "3MF";
type Result<T> = crate::error::Result<T>;

/// The relationship type that names a package's 3D model part.
const MODEL_REL: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
/// Most build items and components one file may expand to (a chain of components that each
/// use the next twice would otherwise expand to 2^depth instances).
const MAX_INSTANCES: usize = 1 << 20;

fn err(detail: impl std::fmt::Display) -> MeshmarkError {
    plain_err(FORMAT, detail)
}

/// True if the bytes look like a 3MF package: a ZIP whose directory names a `.model` part.
pub fn sniff(bytes: &[u8]) -> bool {
    if !bytes.starts_with(b"PK\x03\x04") {
        return false;
    }
    let tail = &bytes[bytes.len().saturating_sub(1 << 16)..];
    tail.windows(6).any(|w| w.eq_ignore_ascii_case(b".model"))
}

/// A 3MF transform in the spec's row-vector form: `p' = p · L + t`, `l[r]` being row `r`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Affine {
    l: [[f64; 3]; 3],
    t: [f64; 3],
}

const IDENTITY: Affine = Affine { l: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], t: [0.0; 3] };

impl Affine {
    fn apply(&self, p: &[f64; 3]) -> [f64; 3] {
        let mut o = self.t;
        for (c, oc) in o.iter_mut().enumerate() {
            *oc += p[0] * self.l[0][c] + p[1] * self.l[1][c] + p[2] * self.l[2][c];
        }
        o
    }

    /// `self` then `outer`.
    fn then(&self, outer: &Affine) -> Affine {
        let mut l = [[0.0; 3]; 3];
        for (r, lr) in l.iter_mut().enumerate() {
            for (c, v) in lr.iter_mut().enumerate() {
                *v = (0..3).map(|k| self.l[r][k] * outer.l[k][c]).sum();
            }
        }
        Affine { l, t: outer.apply(&self.t) }
    }

    /// The inverse, `None` when the linear part is singular (or nearly: it flattens the object).
    fn inverse(&self) -> Option<Affine> {
        let m = &self.l;
        let cof = |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
        let det = m[0][0] * cof(1, 2, 1, 2) - m[0][1] * cof(1, 2, 0, 2) + m[0][2] * cof(1, 2, 0, 1);
        let scale = m.iter().flatten().fold(0.0f64, |a, &v| a.max(v.abs()));
        if !det.is_finite() || det.abs() <= 1e-12 * scale.powi(3) || scale == 0.0 {
            return None;
        }
        let mut inv = [[0.0; 3]; 3];
        for (r, row) in inv.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                // inverse[r][c] = cofactor(c, r) / det
                let (rs, cs) = (others(c), others(r));
                let sign = if (r + c) % 2 == 0 { 1.0 } else { -1.0 };
                *v = sign * cof(rs.0, rs.1, cs.0, cs.1) / det;
            }
        }
        let lin = Affine { l: inv, t: [0.0; 3] };
        let t = lin.apply(&self.t);
        Some(Affine { l: inv, t: [-t[0], -t[1], -t[2]] })
    }
}

fn others(i: usize) -> (usize, usize) {
    match i {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// A `transform` attribute: twelve finite numbers.
fn parse_transform(raw: &[u8], whose: &str) -> Result<Affine> {
    let text = std::str::from_utf8(raw).map_err(|_| err(format!("the transform of {whose} is not text")))?;
    let nums: Vec<f64> = text
        .split_ascii_whitespace()
        .take(13)
        .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| err(format!("the transform of {whose} has a value that is not a finite number")))?;
    if nums.len() != 12 {
        return Err(err(format!(
            "the transform of {whose} has {} numbers; a 3MF transform has 12",
            if nums.len() > 12 { "more than 12".to_string() } else { nums.len().to_string() }
        )));
    }
    let r = |k: usize| [nums[3 * k], nums[3 * k + 1], nums[3 * k + 2]];
    Ok(Affine { l: [r(0), r(1), r(2)], t: r(3) })
}

/// One `<object>` of the model's resources.
#[derive(Debug, Clone)]
enum Object {
    /// A mesh: its vertices' coordinate spans (in the model part) and values, its triangles.
    Mesh { spans: Vec<[Span; 3]>, local: Vec<[f64; 3]>, triangles: Vec<[u32; 3]> },
    /// An assembly: (object id, transform) per component.
    Components(Vec<(u64, Affine)>),
}

/// One mesh object as it joins the mesh: its first raw vertex, its transform to world space and
/// back.
#[derive(Debug, Clone)]
struct Placed {
    first: usize,
    count: usize,
    inverse: Affine,
    spans: Vec<[Span; 3]>,
    local: Vec<[f64; 3]>,
    /// The object's name (its `name` attribute is not read: `object <id>`) and the transforms
    /// of its other uses, in build order (for [`ThreeMfDoc::other_placements`]).
    name: String,
    others: Vec<Affine>,
}

/// What a write needs: the package, its directory, the model part inflated and where each raw
/// vertex's coordinates are in it.
#[derive(Debug, Clone)]
pub struct ThreeMfDoc {
    bytes: Vec<u8>,
    archive: zip::Archive,
    model_entry: usize,
    model: Vec<u8>,
    placed: Vec<Placed>,
    unit: String,
    /// Its mesh objects, when it has two or more.
    pub(crate) parts: Vec<crate::io::common::Part>,
}

impl ThreeMfDoc {
    /// The raw positions again with every mesh object used more than once placed by its use
    /// `j + 1` instead of its first (where it has that many), for `j` = 1, 2, 3, with a name for
    /// each; empty when no object is used twice. An object joins the mesh where its first use
    /// puts it, and a tool that writes the build in another order (lib3mf's components list the
    /// truck's other axle first) makes another use the first.
    pub fn other_placements(&self, raw: &RawMesh) -> Vec<(String, Vec<[f64; 3]>)> {
        let most = self.placed.iter().map(|p| p.others.len()).max().unwrap_or(0);
        (0..most)
            .filter_map(|j| {
                let moves = self
                    .placed
                    .iter()
                    .filter(|p| p.others.len() > j)
                    .map(|p| (p.name.as_str(), p.first, p.local.iter().map(|l| p.others[j].apply(l)).collect()));
                placed_again(&raw.positions, &format!("use {}", j + 2), moves)
            })
            .collect()
    }

    /// The model's `unit` attribute (`millimeter` when absent), kept as it is on a write.
    pub fn unit(&self) -> &str {
        &self.unit
    }

    /// The name of the model part inside the package, e.g. `3D/3dmodel.model`.
    pub fn model_part(&self) -> &str {
        &self.archive.entries[self.model_entry].name
    }

    /// The package with `positions` (world space, one per raw vertex) in place of `original`:
    /// each changed vertex goes back through its object's inverse transform and only the
    /// coordinates that differ are rewritten (shortest exact decimal); the model part is
    /// re-deflated, every other byte of the package is the input's.
    pub fn write(&self, original: &[[f64; 3]], positions: &[[f64; 3]]) -> Result<Vec<u8>> {
        let mut edits: Vec<Edit> = Vec::new();
        for p in &self.placed {
            for k in 0..p.count {
                let v = p.first + k;
                if original[v] == positions[v] {
                    continue;
                }
                let new_local = p.inverse.apply(&positions[v]);
                if !new_local.iter().all(|c| c.is_finite()) {
                    return Err(MeshmarkError::NonFinite { vertex: v });
                }
                push_vertex_edits(&mut edits, &p.spans[k], &p.local[k], &new_local, [NumText::Float; 3]);
            }
        }
        if edits.is_empty() {
            return Ok(self.bytes.clone());
        }
        edits.sort_by_key(|e| e.span.start);
        let model = apply_edits(&self.model, &edits);
        self.archive.splice(&self.bytes, &[(self.model_entry, model)])
    }
}

/// The model part's name from `_rels/.rels` (leading '/' dropped).
fn model_part_name(bytes: &[u8], archive: &zip::Archive) -> Result<String> {
    let rels = archive
        .find("_rels/.rels")
        .ok_or_else(|| err("the package has no '_rels/.rels' (a 3MF package names its model part there)"))?;
    let data = archive.inflate(bytes, rels)?;
    let mut r = Reader::new(&data, "_rels/.rels");
    loop {
        match r.next()? {
            Event::Eof => break,
            Event::Start { local, .. } if r.text(local) == b"Relationship" => {
                let ty = r.attr(b"Type").map(|s| xml::unescape(r.text(s))).transpose()?;
                if ty.as_deref().map(str::trim) == Some(MODEL_REL) {
                    let target = r
                        .attr(b"Target")
                        .ok_or_else(|| err("the model relationship in '_rels/.rels' has no Target"))?;
                    let t = xml::unescape(r.text(target))?;
                    return Ok(t.trim().trim_start_matches('/').to_string());
                }
            }
            _ => {}
        }
    }
    Err(err("'_rels/.rels' names no 3D model part (no relationship of the 3dmodel type)"))
}

fn parse_u64(raw: &[u8]) -> Option<u64> {
    let s = std::str::from_utf8(raw).ok()?.trim();
    if s.is_empty() || !s.bytes().all(|c| c.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// Where the reader is in the model's element tree (only the elements it reads).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ctx {
    Model,
    Resources,
    Object,
    Mesh,
    Vertices,
    Triangles,
    Components,
    Build,
    Other,
}

/// The parsed model part: objects in file order (id, object), build items, unit.
struct Model {
    objects: Vec<(u64, Object)>,
    items: Vec<(u64, Affine)>,
    unit: String,
}

fn required(r: &Reader, name: &[u8], what: &str) -> Result<Span> {
    r.attr(name).ok_or_else(|| err(format!("{what} has no '{}' attribute", String::from_utf8_lossy(name))))
}

fn no_external(r: &Reader, what: &str) -> Result<()> {
    if r.attr(b"path").is_some() {
        return Err(err(format!(
            "{what} refers to another model part (p:path, 3MF production extension); meshmark reads \
             single-part models only: re-save the file as one model part"
        )));
    }
    Ok(())
}

fn parse_model(data: &[u8], part: &str) -> Result<Model> {
    let mut r = Reader::new(data, part);
    let mut stack: Vec<Ctx> = Vec::new();
    let mut objects: Vec<(u64, Object)> = Vec::new();
    let mut items = Vec::new();
    let mut unit = String::from("millimeter");
    let mut seen_root = false;
    loop {
        let ev = r.next()?;
        let (local, empty) = match ev {
            Event::Eof => break,
            Event::End => {
                stack.pop();
                continue;
            }
            Event::Start { local, empty } => (local, empty),
        };
        let name = r.text(local);
        let parent = stack.last().copied();
        let ctx = match (parent, name) {
            (None, b"model") => {
                seen_root = true;
                if let Some(u) = r.attr(b"unit") {
                    unit = xml::unescape(r.text(u))?;
                }
                Ctx::Model
            }
            (None, other) => {
                return Err(err(format!(
                    "the model part's root element is <{}>, not <model>",
                    String::from_utf8_lossy(other)
                )))
            }
            (Some(Ctx::Model), b"resources") => Ctx::Resources,
            (Some(Ctx::Model), b"build") => Ctx::Build,
            (Some(Ctx::Resources), b"object") => {
                let id = parse_u64(r.text(required(&r, b"id", "an <object>")?))
                    .ok_or_else(|| err("an <object> has an id that is not a whole number"))?;
                if objects.iter().any(|(o, _)| *o == id) {
                    return Err(err(format!("two objects have the id {id}")));
                }
                objects.push((id, Object::Components(Vec::new())));
                Ctx::Object
            }
            (Some(Ctx::Object), b"mesh") => {
                if let Some((_, o)) = objects.last_mut() {
                    *o = Object::Mesh { spans: Vec::new(), local: Vec::new(), triangles: Vec::new() };
                }
                Ctx::Mesh
            }
            (Some(Ctx::Object), b"components") => Ctx::Components,
            (Some(Ctx::Mesh), b"vertices") => Ctx::Vertices,
            (Some(Ctx::Mesh), b"triangles") => Ctx::Triangles,
            (Some(Ctx::Vertices), b"vertex") => {
                let Some((_, Object::Mesh { spans, local, .. })) = objects.last_mut() else { unreachable!() };
                let mut s = [Span::default(); 3];
                let mut p = [0.0; 3];
                for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
                    s[k] = r
                        .attr(axis.as_bytes())
                        .ok_or_else(|| err(format!("vertex {} has no '{axis}' coordinate", local.len())))?;
                    p[k] = std::str::from_utf8(r.text(s[k]))
                        .ok()
                        .and_then(|t| t.trim().parse::<f64>().ok())
                        .ok_or_else(|| {
                            err(format!(
                                "vertex {} has a coordinate '{}' that is not a number",
                                local.len(),
                                super::common::show(r.text(s[k]))
                            ))
                        })?;
                }
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(MeshmarkError::NonFinite { vertex: local.len() });
                }
                if local.len() >= u32::MAX as usize {
                    return Err(err("an object has more vertices than meshmark numbers"));
                }
                spans.push(s);
                local.push(p);
                Ctx::Other
            }
            (Some(Ctx::Triangles), b"triangle") => {
                let Some((_, Object::Mesh { triangles, local, .. })) = objects.last_mut() else { unreachable!() };
                let mut t = [0u32; 3];
                for (k, key) in [b"v1", b"v2", b"v3"].iter().enumerate() {
                    let s = r
                        .attr(*key)
                        .ok_or_else(|| err(format!("triangle {} lacks a vertex index", triangles.len())))?;
                    let v = parse_u64(r.text(s)).ok_or_else(|| {
                        err(format!("triangle {} has a vertex index that is not a whole number", triangles.len()))
                    })?;
                    if v >= local.len() as u64 {
                        return Err(MeshmarkError::IndexOutOfRange {
                            face: triangles.len(),
                            index: v.min(i64::MAX as u64) as i64,
                            vertices: local.len(),
                        });
                    }
                    t[k] = v as u32;
                }
                triangles.push(t);
                Ctx::Other
            }
            (Some(Ctx::Components), b"component") => {
                no_external(&r, "a component")?;
                let id = parse_u64(r.text(required(&r, b"objectid", "a <component>")?))
                    .ok_or_else(|| err("a component's objectid is not a whole number"))?;
                let tr = match r.attr(b"transform") {
                    Some(s) => parse_transform(r.text(s), &format!("a component of object {id}"))?,
                    None => IDENTITY,
                };
                if let Some((_, Object::Components(list))) = objects.last_mut() {
                    list.push((id, tr));
                }
                Ctx::Other
            }
            (Some(Ctx::Build), b"item") => {
                no_external(&r, "a build item")?;
                let id = parse_u64(r.text(required(&r, b"objectid", "a build <item>")?))
                    .ok_or_else(|| err("a build item's objectid is not a whole number"))?;
                let tr = match r.attr(b"transform") {
                    Some(s) => parse_transform(r.text(s), &format!("the build item of object {id}"))?,
                    None => IDENTITY,
                };
                items.push((id, tr));
                Ctx::Other
            }
            _ => Ctx::Other,
        };
        if !empty {
            stack.push(ctx);
        }
    }
    if !seen_root {
        return Err(err(format!("the model part '{part}' has no <model> element")));
    }
    Ok(Model { objects, items, unit })
}

/// A new 3MF package holding `mesh` as one object printed once (for attack outputs, which have
/// no source file to patch): the core's three parts, millimetres, coordinates as the shortest
/// decimal that reads back as the exact `f64`.
pub fn write_new(mesh: &RawMesh) -> Vec<u8> {
    use std::fmt::Write as _;
    let mut m = String::with_capacity(mesh.positions.len() * 64 + mesh.triangles.len() * 48);
    m.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    m.push_str(
        "<model unit=\"millimeter\" xml:lang=\"en-US\" \
         xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n",
    );
    m.push_str(" <resources>\n  <object id=\"1\" type=\"model\">\n   <mesh>\n    <vertices>\n");
    for p in &mesh.positions {
        let _ = writeln!(m, "     <vertex x=\"{}\" y=\"{}\" z=\"{}\"/>", p[0], p[1], p[2]);
    }
    m.push_str("    </vertices>\n    <triangles>\n");
    for t in &mesh.triangles {
        let _ = writeln!(m, "     <triangle v1=\"{}\" v2=\"{}\" v3=\"{}\"/>", t[0], t[1], t[2]);
    }
    m.push_str("    </triangles>\n   </mesh>\n  </object>\n </resources>\n <build>\n  <item objectid=\"1\"/>\n </build>\n</model>\n");
    package(m.as_bytes())
}

/// A new package around the model part `model`: the content types, the relationship naming
/// `3D/3dmodel.model`, and the part.
fn package(model: &[u8]) -> Vec<u8> {
    let types = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\
<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\
<Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/></Types>\n";
    let rels = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\
<Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" Type=\"{MODEL_REL}\"/></Relationships>\n"
    );
    zip::write_new(&[
        ("[Content_Types].xml", types.as_bytes()),
        ("_rels/.rels", rels.as_bytes()),
        ("3D/3dmodel.model", model),
    ])
}

/// Parses a 3MF package.
pub fn read(bytes: &[u8]) -> Result<(RawMesh, ThreeMfDoc)> {
    let archive = zip::Archive::read(bytes)?;
    let name = model_part_name(bytes, &archive)?;
    let model_entry = archive
        .find(&name)
        .ok_or_else(|| err(format!("the model part '{name}' that '_rels/.rels' names is not in the package")))?;
    let model_bytes = archive.inflate(bytes, model_entry)?;
    let model = parse_model(&model_bytes, &name)?;
    if model.items.is_empty() {
        return Err(err("the model's <build> lists no item (nothing to print)"));
    }
    // Expand build items through components, depth first; each mesh object's first use places it.
    let index = |id: u64| model.objects.iter().position(|(o, _)| *o == id);
    // Every use of each mesh object, the first placing it, the next few kept for other readings.
    let mut uses: Vec<Vec<Affine>> = vec![Vec::new(); model.objects.len()];
    let mut expanded = 0usize;
    for &(id, tr) in &model.items {
        let root = index(id).ok_or_else(|| err(format!("a build item names object {id}, which does not exist")))?;
        // (object, transform to world, path of objects above it for cycle detection)
        let mut todo: Vec<(usize, Affine, Vec<usize>)> = vec![(root, tr, Vec::new())];
        while let Some((o, world, path)) = todo.pop() {
            expanded += 1;
            if expanded > MAX_INSTANCES {
                return Err(err(format!("the build expands to more than {MAX_INSTANCES} object instances; refused")));
            }
            match &model.objects[o].1 {
                Object::Mesh { .. } => {
                    if uses[o].len() <= OTHER_PLACEMENTS && !uses[o].contains(&world) {
                        uses[o].push(world);
                    }
                }
                Object::Components(list) => {
                    let mut below = path.clone();
                    below.push(o);
                    for &(cid, ctr) in list.iter().rev() {
                        let c = index(cid).ok_or_else(|| {
                            err(format!(
                                "object {} has a component naming object {cid}, which does not exist",
                                model.objects[o].0
                            ))
                        })?;
                        if below.contains(&c) {
                            return Err(err(format!(
                                "object {cid} contains itself through its components (a cycle); refused"
                            )));
                        }
                        todo.push((c, ctr.then(&world), below.clone()));
                    }
                }
            }
        }
    }
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut placed = Vec::new();
    let mut starts: Vec<(String, usize)> = Vec::new();
    for (o, (id, obj)) in model.objects.into_iter().enumerate() {
        let (Some(&world), Object::Mesh { spans, local, triangles: tris }) = (uses[o].first(), obj) else { continue };
        let inverse = world
            .inverse()
            .ok_or_else(|| err(format!("object {id} is placed by a transform that flattens it (singular)")))?;
        let first = positions.len();
        if first + local.len() > u32::MAX as usize {
            return Err(err("the model has more vertices than meshmark numbers"));
        }
        for p in &local {
            let w = world.apply(p);
            if !w.iter().all(|c| c.is_finite()) {
                return Err(MeshmarkError::NonFinite { vertex: positions.len() });
            }
            positions.push(w);
        }
        let name = format!("object {id}");
        starts.push((name.clone(), triangles.len()));
        triangles.extend(tris.iter().map(|t| t.map(|i| i + first as u32)));
        let others = uses[o][1..].to_vec();
        placed.push(Placed { first, count: local.len(), inverse, spans, local, name, others });
    }
    if triangles.is_empty() {
        return Err(MeshmarkError::NoFaces);
    }
    let parts = crate::io::common::parts_from_starts(&starts, triangles.len());
    let doc =
        ThreeMfDoc { bytes: bytes.to_vec(), archive, model_entry, model: model_bytes, placed, unit: model.unit, parts };
    Ok((RawMesh { positions, triangles }, doc))
}
