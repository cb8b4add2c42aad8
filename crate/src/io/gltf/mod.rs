//! glTF 2.0, binary (`.glb`) and JSON (`.gltf`, buffers as data URIs or sibling `.bin` files):
//! reads every triangle primitive the scene shows into one world-space mesh, and writes the file
//! back with only POSITION bytes and those accessors' `min`/`max` text changed.
//!
//! Submodules: `container` (GLB chunks, buffer sources), `json` (span-keeping JSON reader),
//! `schema` (the serde model), `accessor` (element layout), `scene` (node transforms).

mod accessor;
mod container;
mod json;
mod scene;
mod schema;
#[cfg(test)]
mod tests;

use crate::error::{MeshmarkError, Result};
use crate::io::common::{placed_again, write_f64, write_int, Span, OTHER_PLACEMENTS};
use crate::mesh::RawMesh;
use accessor::{Comp, Layout};
use container::{BufferData, Source};
use json::JNode;
use std::collections::{HashMap, HashSet};

pub(crate) const FORMAT_GLB: &str = "GLB";
pub(crate) const FORMAT_GLTF: &str = "glTF";

/// Extensions whose geometry the core cannot decode (the JS layer decodes them first).
pub const COMPRESSION_EXTENSIONS: [&str; 2] = ["KHR_draco_mesh_compression", "EXT_meshopt_compression"];

pub(crate) fn err(format: &'static str, detail: impl std::fmt::Display) -> MeshmarkError {
    MeshmarkError::Parse { format, detail: detail.to_string() }
}

/// One file of a multi-file output: its name and bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// File name (no folder), e.g. `duck.marked.bin`.
    pub name: String,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

/// One POSITION accessor included in the mesh, placed by its first instance's transform.
#[derive(Debug, Clone)]
struct Target {
    accessor: usize,
    layout: Layout,
    /// Index of its element 0 among the raw vertices.
    first: usize,
    /// World matrix of the first instance, and the inverse of its linear part.
    world: scene::Mat4,
    inverse: [[f64; 3]; 3],
    /// Spans of the `min` and `max` numbers in the JSON text (absent when the file has none).
    min: Vec<Span>,
    max: Vec<Span>,
    /// The name of the mesh that first showed it, and the world matrices of its next few other
    /// instances ([`OTHER_PLACEMENTS`]), in traversal order (for [`GltfDoc::other_placements`]).
    mesh_name: String,
    others: Vec<scene::Mat4>,
}

/// A read glTF: the original bytes, the JSON's spans, the buffers, and where every vertex lives.
#[derive(Debug, Clone)]
pub struct GltfDoc {
    file: Vec<u8>,
    glb: Option<container::Glb>,
    /// Offset of the JSON text in `file`, and its length.
    json_at: usize,
    json_len: usize,
    buffers: Vec<Option<BufferData>>,
    targets: Vec<Target>,
    /// Its meshes, when the scene shows two or more.
    pub(crate) parts: Vec<crate::io::common::Part>,
}

/// Reads a `.glb` (`binary`) or `.gltf` file; `siblings` are the files its buffer URIs name.
pub fn read(bytes: &[u8], binary: bool, siblings: &[(String, Vec<u8>)]) -> Result<(RawMesh, GltfDoc)> {
    let format = if binary { FORMAT_GLB } else { FORMAT_GLTF };
    let glb = if binary { Some(container::parse_glb(bytes)?) } else { None };
    let (json_at, json_len) = match &glb {
        Some(g) => (g.json.start, g.json.end - g.json.start),
        None => {
            let bom = crate::io::common::bom_len(bytes);
            (bom, bytes.len() - bom)
        }
    };
    let text = &bytes[json_at..json_at + json_len];
    match text.iter().find(|c| !c.is_ascii_whitespace()) {
        Some(b'{') => {}
        None => return Err(err(format, "the JSON is empty")),
        Some(_) => return Err(err(format, "the JSON is not an object (a glTF's JSON starts with '{')")),
    }
    let root: schema::Root = serde_json::from_slice(text).map_err(|e| err(format, format!("JSON: {e}")))?;
    let tree = json::parse(text).map_err(|e| err(format, format!("JSON: {e}")))?;
    for ext in COMPRESSION_EXTENSIONS {
        if root.extensions_used.iter().chain(&root.extensions_required).any(|e| e == ext) {
            return Err(MeshmarkError::Compressed { extension: ext.to_string() });
        }
    }

    // Which primitives the scene shows, and so which accessors and buffers are needed.
    let mut instances = scene::mesh_instances(&root)?;
    if instances.is_empty() {
        // No node places a mesh (a bare mesh library): take every mesh as it is.
        instances = (0..root.meshes.len()).map(|m| (m, scene::IDENTITY)).collect();
    }
    struct Prim {
        mesh: usize,
        position: usize,
        indices: Option<usize>,
        mode: u32,
        world: scene::Mat4,
    }
    let mut prims = Vec::new();
    for (m, world) in &instances {
        for (p, prim) in root.meshes[*m].primitives.iter().enumerate() {
            let mode = prim.mode.unwrap_or(4);
            if mode > 6 {
                return Err(err(format, format!("mesh {m} primitive {p}: unknown mode {mode}")));
            }
            if mode < 4 {
                continue; // points and lines carry no surface
            }
            let Some(pos) = prim.attributes.get("POSITION") else { continue };
            let position = pos
                .as_u64()
                .ok_or_else(|| err(format, format!("mesh {m} primitive {p}: POSITION is not an accessor index")))?
                as usize;
            prims.push(Prim { mesh: *m, position, indices: prim.indices.map(|i| i as usize), mode, world: *world });
        }
    }
    let mut needed: HashSet<usize> = HashSet::new();
    let mut need_view = |v: u64| {
        if let Some(bv) = root.buffer_views.get(v as usize) {
            needed.insert(bv.buffer as usize);
        }
    };
    for p in &prims {
        for a in std::iter::once(p.position).chain(p.indices) {
            if let Some(acc) = root.accessors.get(a) {
                acc.buffer_view.into_iter().for_each(&mut need_view);
                if let Some(s) = &acc.sparse {
                    need_view(s.indices.buffer_view);
                    need_view(s.values.buffer_view);
                }
            }
        }
    }
    let bin = glb.as_ref().and_then(|g| g.bin).map(|s| &bytes[s.start..s.end]);
    let mut buffers: Vec<Option<BufferData>> = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        if !needed.contains(&i) {
            buffers.push(None);
            continue;
        }
        let uri_span = tree.get("buffers").and_then(|bs| bs.at(i)).and_then(|b| b.get("uri")).and_then(|u| match u {
            JNode::Str(s) => Some(Span::new(s.start + json_at, s.end + json_at)),
            _ => None,
        });
        buffers.push(Some(container::load_buffer(
            i,
            b.uri.as_deref(),
            uri_span,
            b.byte_length,
            bin,
            siblings,
            format,
        )?));
    }

    // Element counts are bounded by the bytes present: an accessor needs at least one byte per
    // element, so accessors aliasing one buffer or implicit zeros cannot make giant meshes.
    let budget = bytes.len() as u64 + siblings.iter().map(|s| s.1.len() as u64).sum::<u64>();
    let mut targets: Vec<Target> = Vec::new();
    let mut by_accessor: HashMap<usize, usize> = HashMap::new();
    let mut seen_prims: HashSet<(usize, Option<usize>, u32)> = HashSet::new();
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    // Every index read counts against four per byte of input, before its memory is taken: what a
    // hostile file declares cannot outgrow what it could hold.
    let mut index_total = 0u64;
    let mut count_indices = |n: u64| {
        index_total += n;
        if index_total > 4 * budget {
            return Err(MeshmarkError::CountTooLarge {
                format,
                what: "indices",
                declared: index_total,
                possible: 4 * budget,
            });
        }
        Ok(())
    };
    let mut indices: Vec<u32> = Vec::new();
    let mut starts: Vec<(String, usize)> = Vec::new();
    let mut index_layouts: Vec<(usize, Layout)> = Vec::new();
    for p in &prims {
        if !seen_prims.insert((p.position, p.indices, p.mode)) {
            // Another instance of a primitive already read: kept as a place it could have been
            // read at, for tools that reorder the nodes.
            if let Some(t) = by_accessor.get(&p.position).map(|&t| &mut targets[t]) {
                if t.others.len() < OTHER_PLACEMENTS
                    && p.world != t.world
                    && !t.others.contains(&p.world)
                    && scene::inverse_linear(&p.world).is_some()
                {
                    t.others.push(p.world);
                }
            }
            continue;
        }
        // A mesh shown by several nodes has one set of vertices, which can move one way only:
        // the accessor joins the mesh once, where its first instance puts it. Adding every
        // instance would have the embedder plan separate displacements for copies that must
        // move together, and the copies would then carry contradicting marks.
        let t = match by_accessor.get(&p.position) {
            Some(&t) => t,
            None => {
                let Some(inverse) = scene::inverse_linear(&p.world) else {
                    // A zero-scale instance shows nothing; a later instance may place the accessor.
                    seen_prims.remove(&(p.position, p.indices, p.mode));
                    continue;
                };
                let layout = accessor::layout(&root, p.position, &buffers, "VEC3")?;
                let total = positions.len() as u64 + layout.count as u64;
                if total > budget || total >= u32::MAX as u64 {
                    return Err(MeshmarkError::CountTooLarge {
                        format,
                        what: "vertices",
                        declared: total,
                        possible: budget.min(u32::MAX as u64 - 1),
                    });
                }
                let first = positions.len();
                positions.reserve(layout.count);
                for i in 0..layout.count {
                    let w = scene::apply(&p.world, layout.vec3(&buffers, i));
                    if !w.iter().all(|c| c.is_finite()) {
                        return Err(MeshmarkError::NonFinite { vertex: positions.len() });
                    }
                    positions.push(w);
                }
                let spans = |key: &str| -> Vec<Span> {
                    tree.get("accessors")
                        .and_then(|a| a.at(p.position))
                        .and_then(|a| a.get(key))
                        .map(|m| {
                            m.items()
                                .iter()
                                .filter(|n| matches!(n, JNode::Number(_)))
                                .map(|n| Span::new(n.span().start + json_at, n.span().end + json_at))
                                .collect()
                        })
                        .unwrap_or_default()
                };
                let (min, max) = (spans("min"), spans("max"));
                let mesh_name = mesh_name(&root, p.mesh);
                let others = Vec::new();
                targets.push(Target {
                    accessor: p.position,
                    layout,
                    first,
                    world: p.world,
                    inverse,
                    min,
                    max,
                    mesh_name,
                    others,
                });
                by_accessor.insert(p.position, targets.len() - 1);
                targets.len() - 1
            }
        };
        let (first, count) = (targets[t].first, targets[t].layout.count);
        let name = mesh_name(&root, p.mesh);
        if starts.last().is_none_or(|s| s.0 != name) {
            starts.push((name, triangles.len()));
        }
        indices.clear();
        match p.indices {
            Some(ia) => {
                let l = accessor::layout(&root, ia, &buffers, "SCALAR")?;
                if !matches!(l.comp, Comp::U8 | Comp::U16 | Comp::U32) {
                    return Err(err(format, format!("accessor {ia}: indices must be unsigned integers")));
                }
                if !index_layouts.iter().any(|(a, _)| *a == ia) {
                    index_layouts.push((ia, l.clone()));
                }
                count_indices(l.count as u64)?;
                indices.reserve(l.count);
                for k in 0..l.count {
                    let v = l.raw(&buffers, k, 0) as u64;
                    if v >= count as u64 {
                        return Err(MeshmarkError::IndexOutOfRange {
                            face: triangles.len(),
                            index: v as i64,
                            vertices: count,
                        });
                    }
                    indices.push((first as u64 + v) as u32);
                }
            }
            None => {
                count_indices(count as u64)?;
                indices.extend((first..first + count).map(|i| i as u32));
            }
        }
        match p.mode {
            4 => triangles.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]])),
            5 => {
                for k in 2..indices.len() {
                    let (a, b, c) = (indices[k - 2], indices[k - 1], indices[k]);
                    // Every other strip triangle is flipped to keep one winding.
                    triangles.push(if k % 2 == 0 { [a, b, c] } else { [b, a, c] });
                }
            }
            _ => {
                for k in 2..indices.len() {
                    triangles.push([indices[0], indices[k - 1], indices[k]]);
                }
            }
        }
    }
    if positions.is_empty() {
        return Err(err(format, "no triangle mesh in the scene (no primitive with POSITION in triangle mode)"));
    }
    check_no_shared_bytes(&targets, &index_layouts, &buffers, format)?;
    let parts = crate::io::common::parts_from_starts(&starts, triangles.len());
    let doc = GltfDoc { file: bytes.to_vec(), glb, json_at, json_len, buffers, targets, parts };
    Ok((RawMesh { positions, triangles }, doc))
}

/// The name a file gives mesh `m`, or one made from its number.
fn mesh_name(root: &schema::Root, m: usize) -> String {
    root.meshes[m].name.clone().filter(|n| !n.is_empty()).unwrap_or_else(|| format!("mesh {m}"))
}

/// A write changes POSITION bytes, so those bytes must belong to one POSITION element and to
/// nothing else that is read (indices, sparse indices): else the written file would read back
/// as another mesh. Valid files never share them; hostile ones may.
fn check_no_shared_bytes(
    targets: &[Target],
    index_layouts: &[(usize, Layout)],
    buffers: &[Option<BufferData>],
    format: &'static str,
) -> Result<()> {
    // One bit per byte of each buffer POSITION data lives in: an eighth of the buffer's size.
    let mut taken: Vec<Vec<u64>> = vec![Vec::new(); buffers.len()];
    let is_set = |t: &[u64], i: usize| t.get(i / 64).is_some_and(|w| w >> (i % 64) & 1 == 1);
    for t in targets {
        let width = 3 * t.layout.comp.size();
        for i in 0..t.layout.count {
            let Some((b, off)) = t.layout.location(i) else { continue };
            let bits = &mut taken[b];
            if bits.is_empty() {
                bits.resize(buffers[b].as_ref().map_or(0, |d| d.bytes.len()).div_ceil(64), 0);
            }
            for k in off..off + width {
                if is_set(bits, k) {
                    return Err(err(
                        format,
                        format!("POSITION accessor {} shares bytes in buffer {b} with other POSITION data; each vertex needs its own", t.accessor),
                    ));
                }
                bits[k / 64] |= 1 << (k % 64);
            }
        }
    }
    let clash = |b: usize, range: std::ops::Range<usize>, what: String| -> Result<()> {
        if range.clone().any(|k| is_set(&taken[b], k)) {
            return Err(err(format, format!("{what} shares bytes with POSITION data")));
        }
        Ok(())
    };
    for t in targets {
        for (b, start, len) in t.layout.index_bytes() {
            clash(b, start..start + len, format!("the sparse indices of accessor {}", t.accessor))?;
        }
    }
    for (a, l) in index_layouts {
        for (b, start, len) in l.index_bytes() {
            clash(b, start..start + len, format!("the sparse indices of accessor {a}"))?;
        }
        for k in 0..l.count {
            if let Some((b, off)) = l.location(k) {
                clash(b, off..off + l.comp.size(), format!("index accessor {a}"))?;
            }
        }
    }
    Ok(())
}

/// The text of a replacement `min`/`max` entry: the stored value exactly (an `f32` as the
/// shortest `f64` text equal to it, so a validator comparing it with the data sees equality).
fn number_text(value: f64, comp: Comp) -> Vec<u8> {
    let mut out = Vec::new();
    if comp == Comp::F32 {
        write_f64(&mut out, value);
    } else {
        write_int(&mut out, value);
    }
    out
}

impl GltfDoc {
    /// Bits per coordinate when POSITION is stored quantized (`KHR_mesh_quantization`), the
    /// smallest over the accessors; `None` when every POSITION is float.
    pub fn quantized_bits(&self) -> Option<u32> {
        self.targets.iter().filter(|t| t.layout.comp != Comp::F32).map(|t| t.layout.comp.bits()).min()
    }

    /// Vertices a write cannot move: elements of a sparse POSITION accessor without base data
    /// that the sparse values do not cover (implicit zeros have no bytes to rewrite).
    pub fn fixed_vertices(&self) -> usize {
        self.targets.iter().map(|t| (0..t.layout.count).filter(|&i| t.layout.location(i).is_none()).count()).sum()
    }

    /// Whether the file's buffers include external files (a write may then give several files).
    pub fn has_external_buffers(&self) -> bool {
        self.buffers.iter().flatten().any(|b| matches!(b.source, Source::External { .. }))
    }

    /// The file(s) with `positions` in place of the original ones (`original`). The first
    /// output is the main file, named `main_name`; then one rewritten `.bin` per external buffer
    /// that changed, named after `main_name`'s stem (`stem.bin`, or `stem_N.bin` for buffer N
    /// when several change). Unchanged positions give back the input byte for byte.
    pub fn write_files(
        &self,
        original: &[[f64; 3]],
        positions: &[[f64; 3]],
        main_name: &str,
    ) -> Result<Vec<OutputFile>> {
        let mut changed: Vec<Option<Vec<u8>>> = vec![None; self.buffers.len()];
        let mut touched: Vec<&Target> = Vec::new();
        for t in &self.targets {
            let (comp, norm) = (t.layout.comp, t.layout.normalized);
            let mut any = false;
            for i in 0..t.layout.count {
                let v = t.first + i;
                if original[v] == positions[v] {
                    continue;
                }
                // Implicit zeros (a sparse accessor without base data) have nowhere to go.
                let Some((b, off)) = t.layout.location(i) else { continue };
                let d = [0, 1, 2].map(|k| positions[v][k] - original[v][k]);
                let data = changed[b].get_or_insert_with(|| self.buffers[b].as_ref().unwrap().bytes.clone());
                for c in 0..3 {
                    let at = off + c * comp.size();
                    let old = comp.decode(comp.read(&data[at..]), norm);
                    // The displacement is in world space; the accessor is local to its first
                    // instance, so it goes back through that instance's inverse linear part.
                    let local = old + (0..3).map(|k| t.inverse[c][k] * d[k]).sum::<f64>();
                    comp.write(comp.encode(local, norm), &mut data[at..]);
                }
                any = true;
            }
            if any {
                touched.push(t);
            }
        }
        if changed.iter().all(Option::is_none) {
            return Ok(vec![OutputFile { name: main_name.to_string(), bytes: self.file.clone() }]);
        }
        let view: Vec<Option<BufferData>> = self
            .buffers
            .iter()
            .zip(&changed)
            .map(|(b, c)| match (b, c) {
                (Some(b), Some(bytes)) => Some(BufferData { bytes: bytes.clone(), source: b.source.clone() }),
                (b, _) => b.clone(),
            })
            .collect();
        // Replacements in the JSON text: (span in `file`, new text), never overlapping.
        let mut reps: Vec<(Span, Vec<u8>)> = Vec::new();
        for t in touched {
            let bounds = |bufs: &[Option<BufferData>]| {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for i in 0..t.layout.count {
                    for c in 0..3 {
                        let v = t.layout.raw(bufs, i, c);
                        lo[c] = lo[c].min(v);
                        hi[c] = hi[c].max(v);
                    }
                }
                (lo, hi)
            };
            // glTF: min/max are the values as stored, normalized or not.
            let (lo, hi) = bounds(&view);
            let (old_lo, old_hi) = bounds(&self.buffers);
            for (spans, new, old) in [(&t.min, lo, old_lo), (&t.max, hi, old_hi)] {
                for (c, s) in spans.iter().enumerate().take(3) {
                    // An entry whose bound the data did not move keeps its text.
                    if new[c] != old[c] {
                        reps.push((*s, number_text(new[c], t.layout.comp)));
                    }
                }
            }
        }
        let stem = main_name.rsplit_once('.').map_or(main_name, |(s, _)| s);
        let external: Vec<usize> = (0..changed.len())
            .filter(|&b| {
                changed[b].is_some() && matches!(self.buffers[b].as_ref().unwrap().source, Source::External { .. })
            })
            .collect();
        let mut extra = Vec::new();
        for (b, data) in changed.iter().enumerate() {
            let Some(data) = data else { continue };
            match &self.buffers[b].as_ref().unwrap().source {
                Source::Bin => {}
                Source::DataUri { span, head, pad } => {
                    let uri =
                        format!("{head}{}", String::from_utf8(container::base64_encode(data, *pad)).expect("ASCII"));
                    reps.push((*span, serde_json::to_string(&uri).expect("a string serialises").into_bytes()));
                }
                Source::External { span, uri } => {
                    let name = if external.len() == 1 { format!("{stem}.bin") } else { format!("{stem}_{b}.bin") };
                    let taken = self.buffers.iter().flatten().any(|o| match &o.source {
                        Source::External { uri, .. } => container::percent_decode(uri) == name,
                        _ => false,
                    });
                    if taken || name == main_name {
                        return Err(MeshmarkError::InvalidArgument(format!(
                            "the rewritten buffer '{uri}' would be saved as '{name}', a file this glTF reads; choose another output name"
                        )));
                    }
                    let encoded = container::percent_encode(&name);
                    reps.push((*span, serde_json::to_string(&encoded).expect("a string serialises").into_bytes()));
                    extra.push(OutputFile { name, bytes: data.clone() });
                }
            }
        }
        reps.sort_by_key(|r| r.0.start);
        let region = match &self.glb {
            Some(_) => Span::new(self.json_at, self.json_at + self.json_len),
            None => Span::new(0, self.file.len()),
        };
        let mut json_out: Vec<u8> = Vec::with_capacity(region.end - region.start + 64);
        let mut last = region.start;
        for (s, text) in &reps {
            json_out.extend_from_slice(&self.file[last..s.start]);
            json_out.extend_from_slice(text);
            last = s.end;
        }
        json_out.extend_from_slice(&self.file[last..region.end]);
        let main = match &self.glb {
            None => json_out,
            Some(g) => {
                // Same length: the JSON chunk keeps its own padding bytes; else pad with spaces.
                let padding = (json_out.len() == self.json_len).then(|| &self.file[g.json.end..g.json_chunk.end]);
                let bin = match (&self.buffers.first(), changed.first()) {
                    (Some(Some(BufferData { source: Source::Bin, .. })), Some(Some(d))) => Some(d.as_slice()),
                    _ => None,
                };
                let chunks: Vec<(u32, &[u8])> = g
                    .chunks
                    .iter()
                    .enumerate()
                    .map(|(k, (kind, s))| match bin {
                        Some(d) if k == 0 && g.bin.is_some() => (*kind, d),
                        _ => (*kind, &self.file[s.start..s.end]),
                    })
                    .collect();
                container::write_glb(&json_out, padding, &chunks)
            }
        };
        let mut files = vec![OutputFile { name: main_name.to_string(), bytes: main }];
        files.extend(extra);
        Ok(files)
    }

    /// Accessor indices of the POSITION data read, in raw-vertex order (for tests and reports).
    pub fn position_accessors(&self) -> Vec<usize> {
        self.targets.iter().map(|t| t.accessor).collect()
    }

    /// World matrix of the instance that placed each POSITION accessor (column-major).
    pub fn placements(&self) -> Vec<[f64; 16]> {
        self.targets.iter().map(|t| t.world).collect()
    }

    /// The raw positions again with every mesh shown more than once placed by its instance
    /// `j + 1` instead of its first (where it has that many), for `j` = 1, 2, 3, with a name
    /// for each; empty when no mesh is shown twice. The mesh was read where its first instance
    /// puts it, and a tool that reorders the nodes (Blender's export sorts them) makes another
    /// instance the first: the file read with that placement is the model as it was marked.
    pub fn other_placements(&self, raw: &RawMesh) -> Vec<(String, Vec<[f64; 3]>)> {
        let most = self.targets.iter().map(|t| t.others.len()).max().unwrap_or(0);
        (0..most)
            .filter_map(|j| {
                let moves = self.targets.iter().filter(|t| t.others.len() > j).map(|t| {
                    let moved =
                        (0..t.layout.count).map(|i| scene::apply(&t.others[j], t.layout.vec3(&self.buffers, i)));
                    (t.mesh_name.as_str(), t.first, moved.collect())
                });
                placed_again(&raw.positions, &format!("instance {}", j + 2), moves)
            })
            .collect()
    }
}

/// The JSON of a minimal glTF holding `mesh`: one node, one triangle primitive, `f32`
/// positions (accessor 0, with min/max) and `u32` indices (accessor 1) in one buffer of `len`
/// bytes at `uri` (none for a GLB's BIN chunk).
fn new_json(mesh: &RawMesh, len: usize, uri: Option<String>) -> Vec<u8> {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &mesh.positions {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c] as f32);
            hi[c] = hi[c].max(p[c] as f32);
        }
    }
    let (lo, hi) = if mesh.positions.is_empty() { ([0.0; 3], [0.0; 3]) } else { (lo, hi) };
    let pos_len = mesh.positions.len() * 12;
    let mut buffer = serde_json::json!({ "byteLength": len });
    if let Some(u) = uri {
        buffer["uri"] = serde_json::Value::String(u);
    }
    let json = serde_json::json!({
        "asset": { "version": "2.0", "generator": "meshmark" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "mode": 4 }] }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": mesh.positions.len(), "type": "VEC3",
              "min": lo.map(f64::from), "max": hi.map(f64::from) },
            { "bufferView": 1, "componentType": 5125, "count": mesh.triangles.len() * 3, "type": "SCALAR" }
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": pos_len, "target": 34962 },
            { "buffer": 0, "byteOffset": pos_len, "byteLength": mesh.triangles.len() * 12, "target": 34963 }
        ],
        "buffers": [buffer]
    });
    serde_json::to_vec(&json).expect("a JSON value serialises")
}

fn new_buffer(mesh: &RawMesh) -> Vec<u8> {
    let mut bin = Vec::with_capacity(mesh.positions.len() * 12 + mesh.triangles.len() * 12);
    bin.extend(mesh.positions.iter().flatten().flat_map(|&c| (c as f32).to_le_bytes()));
    bin.extend(mesh.triangles.iter().flatten().flat_map(|i| i.to_le_bytes()));
    bin
}

/// A new GLB holding `mesh` alone (no source file to patch, e.g. an attack that changes the
/// faces): one node, `f32` positions (which round the coordinates), `u32` indices.
pub fn new_glb(mesh: &RawMesh) -> Vec<u8> {
    let mut bin = new_buffer(mesh);
    let json = new_json(mesh, bin.len(), None);
    bin.resize(bin.len().div_ceil(4) * 4, 0);
    container::write_glb(&json, None, &[(0x004E_4942, &bin)])
}

/// A new `.gltf` holding `mesh` alone, its buffer embedded as a base64 data URI.
pub fn new_gltf(mesh: &RawMesh) -> Vec<u8> {
    let bin = new_buffer(mesh);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        String::from_utf8(container::base64_encode(&bin, true)).expect("base64 is ASCII")
    );
    new_json(mesh, bin.len(), Some(uri))
}
