//! Extraction: a suspect (file or mesh) read blind or against the original, in two steps so a
//! batch can share the first: the key-independent preparation (weld and decompose, or register
//! and resample) and the keyed read that becomes the report.

use super::admit::{admit, legacy_for, model_for, scheme_name, weld_for};
use super::{CopyReport, ExtractOptions, ExtractReport, SoftReport, TransformReport};
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::{weld_or_reduce, RawMesh, Reduction, WeldedMesh};
use crate::numeric::similarity::Similarity;
use crate::schemes::classic;
use crate::schemes::key::Key;
use crate::schemes::payload::{self, PAYLOAD_BITS};
use crate::schemes::robust::{self, blind, blind::Search};
use crate::schemes::trace::Evidence;
use crate::spectral::Model;
use crate::verify::register::{Reference, RegisterOptions};
use crate::verify::{copies, correspond, pieces, resample};

/// What a scheme's reader found, before it becomes a report.
struct Reading {
    payload: u64,
    ln_p: f64,
    ln_p_message: Option<f64>,
    carriers: usize,
    erased_bits: usize,
    evidence: &'static str,
    soft: Option<SoftReport>,
}

/// Reads a mark from a suspect file, optionally against the original (`opts.original`).
pub fn extract_file(name: &str, bytes: &[u8], opts: &ExtractOptions) -> Result<ExtractReport> {
    extract_files(name, bytes, &[], &[], opts)
}

/// [`extract_file`] for files with siblings: `siblings` are the suspect's referenced files,
/// `original_siblings` those of `opts.original`.
pub fn extract_files(
    name: &str,
    bytes: &[u8],
    siblings: &[(String, Vec<u8>)],
    original_siblings: &[(String, Vec<u8>)],
    opts: &ExtractOptions,
) -> Result<ExtractReport> {
    let scheme = scheme_name(opts.scheme.as_deref())?;
    // The original first, so only its model is held while the suspect is read.
    let original = match &opts.original {
        Some((oname, obytes)) => {
            Some(prepare_original(io::read_set(oname, obytes, original_siblings)?.mesh(), Some(scheme))?)
        }
        None => None,
    };
    let suspect = io::read_set(name, bytes, siblings)?;
    let welded = original.as_ref().map(|m| &m.mesh);
    let pieces = pieces_of(suspect.mesh(), suspect.parts(), welded);
    // Another placement of an instanced mesh matters to a blind read only: against the
    // original, registration finds the mesh wherever it is.
    let placements = if original.is_none() { suspect.other_placements() } else { Vec::new() };
    let places = Places { parts: suspect.parts(), placements: &placements, pieces: &pieces };
    best_of_parts(None, suspect.mesh(), &places, welded.map(|w| w.vertex_count()), opts, |part, search| {
        extract_prepared_searching(part, original.as_ref(), opts, search)
    })
}

/// Share of the false-positive level spent on the connected pieces of a suspect (read only when
/// the whole file and its named parts show no mark): the whole and its parts keep the rest, so
/// a file whose pieces are never needed loses almost nothing to them.
pub const PIECE_SHARE: f64 = 0.05;

/// Share of the original's vertices a piece read first must hold (not erased in resampling) for
/// its reading to stand without reading the whole suspect.
pub const COMPLETE_PIECE: f64 = 0.5;

/// The places of a suspect worth reading on their own besides the whole: blind, its largest
/// connected pieces; against an original (its welded mesh), the places shaped and sized like it
/// ([`pieces::informed_pieces`]). A piece that is a named part takes the part's name, and one
/// inside a named part is named with it.
pub fn pieces_of(raw: &RawMesh, parts: &[io::Part], original: Option<&WeldedMesh>) -> Vec<pieces::Piece> {
    // A suspect the size of a scan is read whole: joining its pieces by position would take the
    // memory its proxy saves.
    if raw.positions.len() > crate::mesh::REDUCE_ABOVE {
        return Vec::new();
    }
    let mut found = match original {
        Some(o) => pieces::informed_pieces(&raw.positions, &raw.triangles, &o.positions, &o.triangles),
        None => pieces::blind_pieces(&raw.positions, &raw.triangles),
    };
    if found.is_empty() || parts.is_empty() {
        return found;
    }
    let mut part_of = vec![u32::MAX; raw.triangles.len()];
    for (i, part) in parts.iter().enumerate() {
        for t in part.triangles.iter().flat_map(|r| r.clone()) {
            part_of[t] = i as u32;
        }
    }
    for piece in &mut found {
        let first = part_of[piece.triangles[0] as usize];
        if first == u32::MAX || piece.triangles.iter().any(|&t| part_of[t as usize] != first) {
            continue;
        }
        let part = &parts[first as usize];
        piece.name = if part_faces(part) == piece.triangles {
            part.name.clone()
        } else {
            format!("{}: {}", part.name, piece.name)
        };
    }
    found
}

/// The triangles of a part, ascending.
fn part_faces(part: &io::Part) -> Vec<u32> {
    let mut f: Vec<u32> = part.triangles.iter().flat_map(|r| r.clone().map(|t| t as u32)).collect();
    f.sort_unstable();
    f
}

/// A read of a suspect that may hold more than the model: a marked model packed beside others in
/// one file keeps its own patches only when read alone, and registers onto the original only
/// without the others. `read` reads the suspect or a piece of it, a blind read searching as
/// told; `whole` is the whole suspect's report when the caller has it already.
///
/// - The whole and each named part (OBJ objects and groups, glTF meshes) are read, and the most
///   significant reading kept.
/// - The `pieces` ([`pieces_of`]) are read one by one until one shows the mark (or the message
///   asked for): after the whole and its parts when those show nothing, or, against an original
///   of `original_vertices` vertices, before them (a suspect with places shaped like the
///   original is likely a scene). The whole is then skipped when a piece shows the mark with at
///   least half of the original found in it ([`COMPLETE_PIECE`]); a piece that holds less (one
///   part of a multi-part original) may be beaten by the whole.
/// - Once the mark is found in a part or piece, the pieces not read yet that could be other
///   copies of it (apart from it, of 0.5–2 times its triangles) are read too, and every other
///   place that holds this key's mark (the message asked for or another) is listed in `copies`.
/// - Places read after one found the mark with p < [`DECISIVE_LOG10_P`] are read as they are
///   ([`Search::AsIs`]): they can only add a copy to the list.
///
/// The reading reported names the part or piece it came from, and its p-values pay for the
/// readings of its kind (a weighted union bound fixed before any reading: the whole and its parts
/// share `1 −` [`PIECE_SHARE`] of the level when there are pieces, the pieces share the rest), so
/// the false-positive level holds however many places are read, and for every copy listed.
pub fn best_of_parts(
    whole: Option<ExtractReport>,
    raw: &RawMesh,
    places: &Places,
    original_vertices: Option<usize>,
    opts: &ExtractOptions,
    mut read: impl FnMut(&RawMesh, Search) -> Result<ExtractReport>,
) -> Result<ExtractReport> {
    let Places { parts, placements, pieces } = *places;
    if parts.is_empty() && pieces.is_empty() && placements.is_empty() {
        return match whole {
            Some(r) => Ok(r),
            None => read(raw, Search::Full),
        };
    }
    let expected = opts.message.as_deref().map(payload::parse_message).transpose()?;
    let part_faces: Vec<Vec<u32>> = parts.iter().map(part_faces).collect();
    // Pieces that are named parts are read once, as pieces when those come first, as parts
    // otherwise.
    let piece_is_part: Vec<bool> = pieces.iter().map(|p| part_faces.contains(&p.triangles)).collect();
    let pieces_first = original_vertices.is_some();
    let mut places: Vec<Place> = Vec::new();
    let mut piece_read = vec![false; pieces.len()];
    let read_piece = |i: usize,
                      search: Search,
                      read: &mut dyn FnMut(&RawMesh, Search) -> Result<ExtractReport>,
                      piece_read: &mut [bool]| {
        piece_read[i] = true;
        let p = &pieces[i];
        read_place(raw, &p.name, &p.triangles, search, read).map(|r| Place {
            report: adjusted(r, pieces.len(), PIECE_SHARE, expected),
            faces: Some(p.triangles.clone()),
        })
    };
    let mut done = false;
    if let Some(n) = original_vertices {
        let complete =
            |r: &ExtractReport| r.erased_vertices.is_some_and(|e| e as f64 <= (1.0 - COMPLETE_PIECE) * n as f64);
        for i in 0..pieces.len() {
            if let Some(place) = read_piece(i, Search::Full, &mut read, &mut piece_read) {
                let found = settled(&place.report);
                done = found && complete(&place.report);
                places.push(place);
                if found {
                    break;
                }
            }
        }
    }
    if !done {
        let any_decisive = |first: &[Place]| first.iter().any(|p| decisive(&p.report));
        // Once a place has found the mark beyond doubt, the parts after it are still read (each
        // may hold a copy to list), but only as they are: the search for a turned or smoothed
        // copy costs an unmarked part seconds and could only add a copy to the list.
        let search = |first: &[Place]| if any_decisive(first) { Search::AsIs } else { Search::Full };
        let mut first = vec![Place {
            report: match whole {
                Some(r) => r,
                None => read(raw, Search::Full)?,
            },
            faces: None,
        }];
        for (part, faces) in parts.iter().zip(&part_faces) {
            if !(pieces_first && pieces.iter().any(|p| &p.triangles == faces)) {
                let s = search(&first);
                first.extend(
                    read_place(raw, &part.name, faces, s, &mut read)
                        .map(|r| Place { report: r, faces: Some(faces.clone()) }),
                );
            }
        }
        // Beyond the first copy kept, another copy kept or another placement is a read more, so
        // it is skipped once a place has found the mark beyond doubt; it is counted in the union
        // all the same, so skipping costs nothing.
        let mut n = first.len();
        for (name, faces, always) in without_repeats(raw, parts, &part_faces) {
            n += 1;
            if !always && any_decisive(&first) {
                continue;
            }
            let s = search(&first);
            first.extend(read_place(raw, &name, &faces, s, &mut read).map(|r| Place { report: r, faces: Some(faces) }));
        }
        for (name, moved) in placements {
            n += 1;
            if any_decisive(&first) {
                continue;
            }
            first.extend(read(moved, Search::Full).ok().map(|mut r| {
                r.part = Some(name.clone());
                Place { report: r, faces: None }
            }));
        }
        let share = if pieces.is_empty() { 1.0 } else { 1.0 - PIECE_SHARE };
        for mut place in first {
            place.report = adjusted(place.report, n, share, expected);
            places.push(place);
        }
        if !pieces_first && !places.iter().any(|p| settled(&p.report)) {
            // The pieces that are parts were read with them.
            for i in (0..pieces.len()).filter(|&i| !piece_is_part[i]) {
                if let Some(place) = read_piece(i, Search::Full, &mut read, &mut piece_read) {
                    let found = settled(&place.report);
                    places.push(place);
                    if found {
                        break;
                    }
                }
            }
        }
    }
    // Other copies: the unread pieces apart from the best find and of a size like it.
    places.sort_by(|a, b| strength(&a.report).total_cmp(&strength(&b.report)));
    if let Some(faces) = places.first().filter(|p| settled(&p.report)).and_then(|p| p.faces.clone()) {
        // Read for the list of copies only, so as they are once the find is beyond doubt.
        let search = if decisive(&places[0].report) { Search::AsIs } else { Search::Full };
        for i in 0..pieces.len() {
            let size = pieces[i].triangles.len() as f64 / faces.len() as f64;
            // Apart from every part or piece the mark was found in (the whole holds them all).
            let apart = places
                .iter()
                .filter_map(|p| p.faces.as_ref().filter(|_| p.report.detected))
                .all(|f| disjoint(f, &pieces[i].triangles));
            // A piece that is a part was read with the parts unless pieces came first.
            let unread = !piece_read[i] && (pieces_first || !piece_is_part[i]);
            if unread && (0.5..=2.0).contains(&size) && apart {
                places.extend(read_piece(i, search, &mut read, &mut piece_read));
            }
        }
        places.sort_by(|a, b| strength(&a.report).total_cmp(&strength(&b.report)));
    }
    let mut places = places.into_iter();
    let best = places.next().expect("a place was read");
    let mut report = best.report;
    if settled(&report) {
        // Copies: each further place with this key's mark (the message asked for or another),
        // apart from the reported one and from the copies before it.
        let mut taken: Vec<Vec<u32>> = best.faces.into_iter().collect();
        for place in places {
            let Some(faces) = place.faces else { continue };
            if place.report.detected && !taken.is_empty() && taken.iter().all(|t| disjoint(t, &faces)) {
                report.copies.push(CopyReport::from(&place.report));
                taken.push(faces);
            }
        }
    }
    Ok(report)
}

/// The suspect without the parts that repeat another part moved (the same corners shifted by
/// one translation, in any order), each with its name and whether it is read even once the mark
/// is found beyond doubt (the first only); empty when no part repeats another.
/// A glTF mesh shown twice through one accessor is read once, where its first instance puts it;
/// a tool that gives each instance its own copy of the accessor (glTF-Transform's `weld` and
/// `optimize`, gltfpack, Blender's export) makes it two parts, and the whole then holds a copy
/// the marked model did not. Read as one more place, the file without those copies is the model
/// as it was marked. The corners are compared as sets because a tool may order each copy's
/// triangles its own way (gltfpack optimises every mesh for the vertex cache apart).
///
/// Which copy is the marked one the file does not say (an exporter may list the instances in
/// another order: the truck's USD, FBX and 3DS exports list the other axle's wheels first), so
/// the first place keeps the first copy of each, and up to [`OTHER_COPIES`] more keep the second,
/// third and fourth (or the last a part has).
///
/// A tool may also join the instances into one part (glTF-Transform's `optimize` joins the two
/// vases of GlassVaseFlowers into one primitive per material), which no part-level comparison
/// can split: then two more places keep the first and the last of the copies side by side
/// ([`copies::joined_copies`]), each with the part copies that lie on its side of their shift,
/// read only while no place has found the mark beyond doubt.
fn without_repeats(raw: &RawMesh, parts: &[io::Part], part_faces: &[Vec<u32>]) -> Vec<(String, Vec<u32>, bool)> {
    // Each part's corners centred on their centroid and sorted, gathered once and only for parts
    // whose triangle count another part shares (no other part can repeat them).
    let corners: Vec<Option<(Vec<[f64; 3]>, f64)>> = part_faces
        .iter()
        .enumerate()
        .map(|(i, faces)| {
            let shared = part_faces.iter().enumerate().any(|(j, f)| j != i && f.len() == faces.len());
            shared.then(|| centred_corners(raw, faces))
        })
        .collect();
    // Copies grouped with the first part they repeat, in file order.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for j in 0..parts.len() {
        let Some((b, _)) = &corners[j] else { continue };
        let same = |i: usize| {
            let Some((a, diagonal)) = corners[i].as_ref().filter(|(a, _)| a.len() == b.len()) else { return false };
            let tol = REPEAT_TOLERANCE * diagonal.max(f64::MIN_POSITIVE);
            a.iter().zip(b).all(|(p, q)| (0..3).all(|k| (q[k] - p[k]).abs() <= tol))
        };
        match groups.iter_mut().find(|g| same(g[0])) {
            Some(g) => g.push(j),
            None => groups.push(vec![j]),
        }
    }
    groups.retain(|g| g.len() > 1);
    let most = groups.iter().map(Vec::len).max().unwrap_or(0).min(1 + OTHER_COPIES);
    // The whole without some parts and triangles, named for the parts it leaves out.
    let without = |dropped_parts: &[usize], dropped_faces: &[u32]| {
        let mut dropped = vec![false; raw.triangles.len()];
        for &t in dropped_parts.iter().flat_map(|&j| &part_faces[j]).chain(dropped_faces) {
            dropped[t as usize] = true;
        }
        let names: Vec<&str> = dropped_parts.iter().map(|&j| parts[j].name.as_str()).collect();
        let faces: Vec<u32> = (0..raw.triangles.len() as u32).filter(|&t| !dropped[t as usize]).collect();
        (names.join(", "), faces)
    };
    let mut places: Vec<(String, Vec<u32>, bool)> = (0..most)
        .map(|kept| {
            let dropped_parts: Vec<usize> = groups
                .iter()
                .flat_map(|g| {
                    let keep = g[kept.min(g.len() - 1)];
                    g.iter().copied().filter(move |&j| j != keep)
                })
                .collect();
            let (names, faces) = without(&dropped_parts, &[]);
            (format!("all but repeated copies ({names})"), faces, kept == 0)
        })
        .collect();
    // Copies a tool joined into one part (glTF-Transform's `join` merges the instances of a
    // mesh that share a material): the first copy along their shift and the last, each with
    // the part copies above that lie on its side (a draco round trip unshares GlassVaseFlowers'
    // glass, which `optimize` left one accessor, so its copies are parts).
    if raw.positions.len() <= crate::mesh::REDUCE_ABOVE {
        if let Some(joined) = copies::joined_copies(&raw.positions, &raw.triangles, part_faces) {
            // Where each part lies along the shift: its corners' centroid projected on it.
            let along: Vec<f64> = part_faces
                .iter()
                .map(|faces| {
                    let corners: Vec<[f64; 3]> = faces
                        .iter()
                        .flat_map(|&t| raw.triangles[t as usize])
                        .map(|v| raw.positions[v as usize])
                        .collect();
                    let centre = crate::mesh::centroid(&corners);
                    (0..3).map(|k| centre[k] * joined.shift[k]).sum::<f64>()
                })
                .collect();
            for (which, dropped_faces) in [("first", &joined.repeats), ("last", &joined.repeated)] {
                let dropped_parts: Vec<usize> = groups
                    .iter()
                    .flat_map(|g| {
                        let by_place = |a: &&usize, b: &&usize| along[**a].total_cmp(&along[**b]);
                        let keep = if which == "first" { g.iter().min_by(by_place) } else { g.iter().max_by(by_place) };
                        let keep = keep.copied();
                        g.iter().copied().filter(move |&j| Some(j) != keep)
                    })
                    .collect();
                let (names, faces) = without(&dropped_parts, dropped_faces);
                let also = if names.is_empty() { String::new() } else { format!(", without {names}") };
                places.push((format!("the {which} of copies side by side{also}"), faces, false));
            }
        }
    }
    places
}

/// Most places [`without_repeats`] gives besides the one keeping every first copy: each is a read
/// more.
const OTHER_COPIES: usize = 3;

/// How far, in parts of its diagonal, a copy's corners may lie from the part they repeat. Text
/// formats round each copy on its own: Blender's OBJ export writes six decimals, 1e-6 off on
/// GlassVaseFlowers' 0.2-unit vase (5e-6 of its diagonal), and a part a hundredth of a unit
/// across would be 1e-4 off. A part that close to another everywhere is a copy of it.
const REPEAT_TOLERANCE: f64 = 1e-4;

/// The corners of `faces`, less their centroid, in lexicographic order, and their bounding-box
/// diagonal. Equal coordinates stay equal under a translation, so two copies sort alike but for
/// corners whose coordinates differ by a rounding, which the tolerance covers only when they are
/// also next to each other.
fn centred_corners(raw: &RawMesh, faces: &[u32]) -> (Vec<[f64; 3]>, f64) {
    let mut c: Vec<[f64; 3]> =
        faces.iter().flat_map(|&t| raw.triangles[t as usize]).map(|v| raw.positions[v as usize]).collect();
    let centre = crate::mesh::centroid(&c);
    for p in &mut c {
        *p = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
    }
    c.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])).then(a[2].total_cmp(&b[2])));
    let diagonal = crate::mesh::bbox_diagonal(&c);
    (c, diagonal)
}

/// The places of a suspect [`best_of_parts`] reads besides the whole.
#[derive(Debug, Clone, Copy)]
pub struct Places<'a> {
    /// The file's named parts ([`io::Document::parts`]).
    pub parts: &'a [io::Part],
    /// The whole again with its instanced meshes placed by other instances
    /// ([`io::Document::other_placements`]; blind reads only).
    pub placements: &'a [(String, RawMesh)],
    /// Its connected pieces ([`pieces_of`]).
    pub pieces: &'a [pieces::Piece],
}

/// A place of a suspect read on its own: its reading (p-values already paid for) and its
/// triangles (`None`: the whole suspect).
struct Place {
    report: ExtractReport,
    faces: Option<Vec<u32>>,
}

/// Whether two ascending triangle lists share no triangle.
fn disjoint(a: &[u32], b: &[u32]) -> bool {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => return false,
        }
    }
    true
}

/// Whether a reading answers the question: a mark found, and the message asked for if any.
fn settled(r: &ExtractReport) -> bool {
    r.detected && r.message_found != Some(false)
}

/// Whether a reading found the mark beyond doubt ([`DECISIVE_LOG10_P`]): no other candidate
/// could matter but as a copy to list.
fn decisive(r: &ExtractReport) -> bool {
    settled(r) && r.log10_p_value < DECISIVE_LOG10_P
}

/// Reads the triangles `faces` of `raw` on their own, named `name`; `None` when the scheme cannot
/// read them (a part too small or too flat carries no mark of its own).
fn read_place(
    raw: &RawMesh,
    name: &str,
    faces: &[u32],
    search: Search,
    read: &mut dyn FnMut(&RawMesh, Search) -> Result<ExtractReport>,
) -> Option<ExtractReport> {
    let triangles: Vec<[u32; 3]> = faces.iter().map(|&t| raw.triangles[t as usize]).collect();
    read(&RawMesh::compact(&raw.positions, &triangles), search).ok().map(|mut r| {
        r.part = Some(name.to_string());
        r
    })
}

/// How significant a reading is: the smaller `ln` of its p-value and its message's bound.
fn strength(r: &ExtractReport) -> f64 {
    let message = r.message_p_value.map_or(0.0, |p| p.ln());
    (r.log10_p_value * std::f64::consts::LN_10).min(message)
}

/// A reading with its p-values multiplied by `count / share` (the readings that share `share`
/// of the level) and its verdict taken again from them.
fn adjusted(mut r: ExtractReport, count: usize, share: f64, expected: Option<u64>) -> ExtractReport {
    let factor = count as f64 / share;
    if factor == 1.0 {
        return r;
    }
    let ln_p = (r.log10_p_value * std::f64::consts::LN_10 + factor.ln()).min(0.0);
    r.log10_p_value = ln_p / std::f64::consts::LN_10;
    r.p_value = ln_p.exp().max(f64::MIN_POSITIVE);
    r.message_p_value = r.message_p_value.map(|p| (p * factor).clamp(f64::MIN_POSITIVE, 1.0));
    let read = u64::from_str_radix(&r.payload, 16).unwrap_or(0);
    (r.detected, r.message_found) = verdict(ln_p, r.message_p_value.map(f64::ln), expected, read);
    // A place is named only where a mark was found in it: the best of several unmarked places
    // is not a place.
    if !r.detected {
        r.part = None;
    }
    r
}

/// Reads a mark from a suspect mesh, optionally against the original mesh (`opts.original` is
/// not read here: the caller passes the mesh).
pub fn extract_mesh(suspect: &RawMesh, original: Option<&RawMesh>, opts: &ExtractOptions) -> Result<ExtractReport> {
    let scheme = scheme_name(opts.scheme.as_deref())?;
    let original = match original {
        Some(raw) => Some(prepare_original(raw, Some(scheme))?),
        None => None,
    };
    extract_prepared(suspect, original.as_ref(), opts)
}

/// The original prepared once for many informed extractions with `scheme` (batch verification,
/// benchmarks): its welded mesh, patches and bases, and its legacy structure (decomposed when a
/// read first needs it).
pub fn prepare_original(raw: &RawMesh, scheme: Option<&str>) -> Result<Model> {
    let scheme = scheme_name(scheme)?;
    let welded = weld_for(scheme, raw)?;
    let legacy = legacy_for(scheme, raw, &welded);
    model_for(scheme, welded, legacy)
}

/// [`extract_mesh`] with the original already prepared by [`prepare_original`] for the same scheme.
pub fn extract_prepared(suspect: &RawMesh, original: Option<&Model>, opts: &ExtractOptions) -> Result<ExtractReport> {
    extract_prepared_searching(suspect, original, opts, Search::Full)
}

/// [`extract_prepared`] with a blind read's `search` chosen (informed reads have none).
pub(crate) fn extract_prepared_searching(
    suspect: &RawMesh,
    original: Option<&Model>,
    opts: &ExtractOptions,
    search: Search,
) -> Result<ExtractReport> {
    let prepared = prepare_suspect(suspect, original, opts.scheme.as_deref())?;
    read_prepared_searching(&prepared, original, opts, search)
}

/// A suspect with everything that does not depend on the key done: welded and decomposed (blind)
/// or registered and resampled onto the original (informed). [`read_prepared`] then reads it
/// under any number of keys, as the false-positive measurement does.
pub struct PreparedSuspect {
    pub(super) scheme: &'static str,
    pub(super) evidence: SuspectEvidence,
    /// Informed: the welded suspect, kept to be registered onto the original's legacy structure
    /// when the current one shows no mark.
    welded: Option<RawMesh>,
    /// That evidence, made the first time it is needed (`None`: it could not be).
    legacy: std::sync::OnceLock<Option<SuspectEvidence>>,
}

impl PreparedSuspect {
    pub(super) fn new(scheme: &'static str, evidence: SuspectEvidence, welded: Option<RawMesh>) -> PreparedSuspect {
        PreparedSuspect { scheme, evidence, welded, legacy: std::sync::OnceLock::new() }
    }

    /// The evidence against `original`'s legacy structure (informed reads only).
    fn legacy_evidence(&self, original: &Model) -> Option<&SuspectEvidence> {
        let welded = self.welded.as_ref()?;
        self.legacy.get_or_init(|| evidence_against(self.scheme, welded, &original.mesh).ok()).as_ref()
    }
}

pub(super) enum SuspectEvidence {
    /// The suspect's own model, for a blind read.
    Blind(Box<Model>),
    /// Classic informed: the suspect's vertex nearest each original vertex.
    Corresponded(Vec<[f64; 3]>),
    /// Robust informed: positions resampled onto the original's vertices, which ones were found,
    /// the registration's residual (% of diagonal), overlap and erased vertices, and the
    /// similarity it found; and where the suspect keeps part of the original's vertices, the
    /// second reading at those alone ([`resample::Resampled::kept_alone`]).
    Resampled {
        positions: Vec<[f64; 3]>,
        found: Vec<bool>,
        registration: (f64, f64, usize, Similarity),
        kept_alone: Option<(Vec<[f64; 3]>, Vec<bool>)>,
    },
}

/// Does the key-independent part of an extraction (see [`PreparedSuspect`]).
pub fn prepare_suspect(suspect: &RawMesh, original: Option<&Model>, scheme: Option<&str>) -> Result<PreparedSuspect> {
    prepare_suspect_against(suspect, original.map(|m| &m.mesh), scheme_name(scheme)?)
}

/// [`prepare_suspect`] against the original's welded mesh alone (its bases are not needed).
pub(super) fn prepare_suspect_against(
    suspect: &RawMesh,
    original: Option<&WeldedMesh>,
    scheme: &'static str,
) -> Result<PreparedSuspect> {
    if let (Some(mesh), Some(grid)) = (original, original.and_then(|m| m.reduction())) {
        return Ok(PreparedSuspect::new(scheme, through_grid(mesh, grid, suspect)?, None));
    }
    let welded = weld_for(scheme, suspect)?;
    Ok(match original {
        Some(mesh) => {
            let welded = RawMesh { positions: welded.positions, triangles: welded.triangles };
            PreparedSuspect::new(scheme, evidence_against(scheme, &welded, mesh)?, Some(welded))
        }
        None => {
            let legacy = legacy_for(scheme, suspect, &welded);
            PreparedSuspect::new(scheme, SuspectEvidence::Blind(Box::new(model_for(scheme, welded, legacy)?)), None)
        }
    })
}

/// The informed evidence of a welded suspect against the original's welded `mesh`.
fn evidence_against(scheme: &'static str, suspect: &RawMesh, mesh: &WeldedMesh) -> Result<SuspectEvidence> {
    Ok(match scheme {
        "classic" => SuspectEvidence::Corresponded(correspond::nearest_vertices(&mesh.positions, &suspect.positions)),
        _ => {
            admit(scheme, suspect.positions.len())?;
            let (reg, resampled) =
                resample::register_and_resample(mesh, suspect, &resample::ResampleOptions::default())?;
            SuspectEvidence::Resampled {
                positions: resampled.positions,
                found: resampled.found,
                registration: (reg.rms_percent, reg.overlap, resampled.erasures, reg.transform),
                kept_alone: resampled.kept_alone,
            }
        }
    })
}

/// A suspect seen by the proxy of a big original: registered onto the proxy (itself through its
/// own proxy when it is big too), then every one of its vertices moved into the original's frame
/// and averaged per cell of the original's grid ([`Reduction::cell_means`]). Averaging keeps what
/// the mark moved (it is smooth over a cell) and lowers what an attack adds per vertex.
fn through_grid(original: &WeldedMesh, grid: &Reduction, suspect: &RawMesh) -> Result<SuspectEvidence> {
    let small = weld_or_reduce(suspect)?;
    let small = RawMesh { positions: small.positions, triangles: small.triangles };
    let reference = Reference::new(&original.positions, &original.triangles)?;
    let reg = reference.register_mesh(&small, &RegisterOptions::default())?;
    drop(small);
    let (positions, found) =
        grid.cell_means(&original.positions, &suspect.positions, &suspect.triangles, |p| reg.transform.apply(p));
    let erased = found.iter().filter(|&&f| !f).count();
    Ok(SuspectEvidence::Resampled {
        positions,
        found,
        registration: (reg.rms_percent, reg.overlap, erased, reg.transform),
        kept_alone: None,
    })
}

/// `log10` of the p-value below which a reading under the current structure stands without the
/// legacy one. A mark made with the legacy structure can still be found through the current one
/// (its message's test passes at a few bit errors), but its legacy reading is far stronger
/// evidence (DamagedHelmet: 1e-2 against 1e-220), so a weaker reading does not stop the search.
pub const DECISIVE_LOG10_P: f64 = -20.0;

/// Reads a prepared suspect under `opts.key` (and `opts.message`); `original` must be the model
/// the suspect was prepared against, if any. `opts.original` and `opts.scheme` are not used.
///
/// Where the mesh read (blind, the suspect; informed, the original) has a legacy structure as
/// well, marks made before it changed are read with that one too unless the current one found
/// the mark decisively ([`DECISIVE_LOG10_P`]), the stronger reading is reported, and the
/// p-values pay for both (each is doubled, a union bound fixed before either is read).
pub fn read_prepared(
    prepared: &PreparedSuspect,
    original: Option<&Model>,
    opts: &ExtractOptions,
) -> Result<ExtractReport> {
    read_prepared_searching(prepared, original, opts, Search::Full)
}

/// [`read_prepared`] with a blind read's `search` chosen: [`Search::AsIs`] reads a blind
/// suspect through its current structure only (the legacy one, like the turned orders and the
/// smoothing walk, is a search for a copy the current reading missed).
pub(crate) fn read_prepared_searching(
    prepared: &PreparedSuspect,
    original: Option<&Model>,
    opts: &ExtractOptions,
    search: Search,
) -> Result<ExtractReport> {
    let expected = opts.message.as_deref().map(payload::parse_message).transpose()?;
    let scheme = prepared.scheme;
    let first = read_evidence(scheme, &prepared.evidence, original, opts, expected, search)?;
    let has_legacy = match (&prepared.evidence, original) {
        (SuspectEvidence::Blind(model), _) => model.has_legacy() && search == Search::Full,
        (_, Some(model)) => model.has_legacy() && prepared.welded.is_some(),
        (_, None) => false,
    };
    if !has_legacy {
        return Ok(first);
    }
    let first = chosen_among_two(adjusted(first, 2, 1.0, expected));
    if decisive(&first) {
        return Ok(first);
    }
    let second = match (&prepared.evidence, original) {
        (SuspectEvidence::Blind(model), _) => {
            model.legacy().map(|legacy| read_blind(scheme, legacy, opts, expected, search))
        }
        (_, Some(model)) => model.legacy().and_then(|legacy| {
            let evidence = prepared.legacy_evidence(legacy)?;
            Some(read_evidence(scheme, evidence, Some(legacy), opts, expected, search))
        }),
        (_, None) => None,
    };
    Ok(match second {
        Some(Ok(r)) => {
            let second = chosen_among_two(adjusted(r, 2, 1.0, expected));
            if strength(&second) < strength(&first) {
                second
            } else {
                first
            }
        }
        _ => first,
    })
}

/// A reading of one of two structures: its soft evidence says so, for tracing to pay.
fn chosen_among_two(r: ExtractReport) -> ExtractReport {
    among_readings(r, 2)
}

/// A reading chosen among `count` (two structures, or two resamplings of one suspect): its soft
/// evidence says so, for tracing to pay, on top of any choice made before.
fn among_readings(mut r: ExtractReport, count: usize) -> ExtractReport {
    if let Some(soft) = r.soft.as_mut() {
        soft.structures = soft.structures.max(1) * count;
    }
    r
}

/// Reads one piece of evidence (see [`read_prepared`]).
fn read_evidence(
    scheme: &'static str,
    evidence: &SuspectEvidence,
    original: Option<&Model>,
    opts: &ExtractOptions,
    expected: Option<u64>,
    search: Search,
) -> Result<ExtractReport> {
    let key = Key::from_passphrase(&opts.key);
    let r = match (evidence, original) {
        (SuspectEvidence::Corresponded(mapped), Some(model)) => {
            classic_reading(classic::extract(model, mapped, &key, true, None), expected, "informed")
        }
        (SuspectEvidence::Resampled { positions, found, registration: reg, kept_alone }, Some(model)) => {
            let first = report_of(
                informed_reading(model, &key, positions, found, expected),
                scheme,
                Some(*reg),
                original,
                expected,
            );
            let Some((kept_positions, kept_found)) = kept_alone else {
                return Ok(first);
            };
            // Two readings of one suspect, fixed before either is read: each pays a factor of
            // 2, and tracing pays it too.
            let erased = kept_found.iter().filter(|&&f| !f).count();
            let second = report_of(
                informed_reading(model, &key, kept_positions, kept_found, expected),
                scheme,
                Some((reg.0, reg.1, erased, reg.3)),
                original,
                expected,
            );
            let [first, second] = [first, second].map(|r| among_readings(adjusted(r, 2, 1.0, expected), 2));
            return Ok(if strength(&second) < strength(&first) { second } else { first });
        }
        (SuspectEvidence::Blind(model), _) => return read_blind(scheme, model, opts, expected, search),
        (_, None) => {
            return Err(MeshmarkError::InvalidArgument(
                "this suspect was prepared against an original; pass the same original to read it".into(),
            ))
        }
    };
    Ok(report_of(r, scheme, None, original, expected))
}

/// The informed layer's reading of resampled `positions` (those not `found` erased).
fn informed_reading(
    model: &Model,
    key: &Key,
    positions: &[[f64; 3]],
    found: &[bool],
    expected: Option<u64>,
) -> Reading {
    let soft = robust::informed::read(model, key, positions, found);
    Reading {
        payload: soft.payload(),
        ln_p: soft.ln_p_value(),
        ln_p_message: expected.map(|m| soft.ln_p_value_for(m)),
        carriers: soft.carriers,
        erased_bits: soft.erased_bits,
        evidence: "informed",
        soft: Some(SoftReport {
            layer: "informed".into(),
            values: soft.normalized(),
            weight: 1.0,
            alternate: Vec::new(),
            structures: 1,
        }),
    }
}

/// Reads a suspect's own `model` blind, searching as `search` says.
fn read_blind(
    scheme: &'static str,
    model: &Model,
    opts: &ExtractOptions,
    expected: Option<u64>,
    search: Search,
) -> Result<ExtractReport> {
    let key = Key::from_passphrase(&opts.key);
    let r = if scheme == "classic" {
        let positions = model.mesh.positions.clone();
        classic_reading(classic::extract(model, &positions, &key, false, None), expected, "blind")
    } else {
        let (read, _level, ln_p) = blind::read(model, &key, &model.mesh.positions, search);
        let values = read.soft();
        // The candidate is tested at the reading the decoder chose, which was picked among
        // several: the bound pays that choice's prior weight.
        let candidate = |m: u64| (Evidence::Uncoded(values.clone()).ln_p_unmarked(m) - read.prior_weight.ln()).min(0.0);
        Reading {
            payload: read.payload,
            ln_p,
            ln_p_message: expected.map(candidate),
            carriers: read.features,
            erased_bits: 0,
            evidence: "blind",
            soft: Some(SoftReport {
                layer: "blind".into(),
                alternate: if read.default_soft == values { Vec::new() } else { read.default_soft.clone() },
                values,
                weight: read.prior_weight,
                structures: 1,
            }),
        }
    };
    Ok(report_of(r, scheme, None, None, expected))
}

/// The report of a reading.
fn report_of(
    r: Reading,
    scheme: &'static str,
    registration: Option<(f64, f64, usize, Similarity)>,
    original: Option<&Model>,
    expected: Option<u64>,
) -> ExtractReport {
    let bit_errors = expected.map(|m| (m ^ r.payload).count_ones());
    let p_value = r.ln_p.exp().max(f64::MIN_POSITIVE);
    let (detected, message_found) = verdict(r.ln_p, r.ln_p_message, expected, r.payload);
    ExtractReport {
        payload: payload::payload_hex(r.payload),
        message: payload::payload_text(r.payload),
        detected,
        p_value,
        bit_errors,
        message_p_value: r.ln_p_message.map(|l| l.exp().max(f64::MIN_POSITIVE)),
        message_found,
        evidence: r.evidence.to_string(),
        scheme: scheme.to_string(),
        carriers: r.carriers,
        erased_bits: r.erased_bits,
        log10_p_value: r.ln_p / std::f64::consts::LN_10,
        registration_rms_percent: registration.map(|r| r.0),
        overlap: registration.map(|r| r.1),
        erased_vertices: registration.map(|r| r.2),
        original_found: registration.zip(original).map(|(r, m)| {
            let n = m.mesh.vertex_count().max(1);
            1.0 - r.2.min(n) as f64 / n as f64
        }),
        transform: registration.map(|r| TransformReport::from(&r.3)),
        soft: r.soft,
        part: None,
        copies: Vec::new(),
    }
}

/// `detected` and `messageFound` from a reading's `ln` p-value and its message's candidate bound:
/// the message's test passes at the detection level, unless the read itself decoded, with
/// conviction, a different payload (`read`): then the file carries another mark under this key
/// (a near message, such as another buyer's, would score well too).
fn verdict(ln_p: f64, ln_p_message: Option<f64>, expected: Option<u64>, read: u64) -> (bool, Option<bool>) {
    let level = payload::DETECTION_P.ln();
    let decoded = ln_p < level;
    let message_found = ln_p_message.map(|l| l < level && !(decoded && expected != Some(read)));
    (decoded || message_found == Some(true), message_found)
}

/// `ln P(at least this many of 64 fair coin bits match the message)`.
fn match_ln_p(message: u64, read: u64) -> f64 {
    let matches = PAYLOAD_BITS as u64 - (message ^ read).count_ones() as u64;
    payload::binomial_tail_half(PAYLOAD_BITS as u64, matches).max(f64::MIN_POSITIVE).ln()
}

fn classic_reading(read: classic::ClassicRead, expected: Option<u64>, evidence: &'static str) -> Reading {
    let (bits, erased) = read.tally.decide();
    let value = payload::from_bits(&bits);
    Reading {
        payload: value,
        ln_p: read.p_value.max(f64::MIN_POSITIVE).ln(),
        ln_p_message: expected.map(|m| match_ln_p(m, value)),
        carriers: read.tally.total() as usize,
        erased_bits: erased,
        evidence,
        soft: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_informed_report_carries_the_transform_that_takes_the_suspect_home() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let original = io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let (c, s) = (0.6_f64.cos(), 0.6_f64.sin());
        let moved: Vec<[f64; 3]> = original
            .positions
            .iter()
            .map(|p| [2.0 * (c * p[0] - s * p[1]) + 5.0, 2.0 * (s * p[0] + c * p[1]) - 1.0, 2.0 * p[2] + 0.5])
            .collect();
        let suspect = RawMesh { positions: moved.clone(), triangles: original.triangles.clone() };
        let opts = ExtractOptions { key: "k".into(), ..Default::default() };
        let report = extract_mesh(&suspect, Some(&original), &opts).unwrap();
        let m = report.transform.expect("an informed read reports its transform").matrix;
        let diag = WeldedMesh::weld(&original).unwrap().bbox_diagonal();
        for (q, p) in moved.iter().zip(&original.positions) {
            let back = [0, 1, 2].map(|r| m[r] * q[0] + m[4 + r] * q[1] + m[8 + r] * q[2] + m[12 + r]);
            let d = (0..3).map(|i| (back[i] - p[i]).powi(2)).sum::<f64>().sqrt();
            assert!(d < 1e-4 * diag, "vertex off by {d}");
        }
        assert!(extract_mesh(&suspect, None, &opts).unwrap().transform.is_none());
    }

    #[test]
    fn a_near_message_is_not_found_where_another_one_decodes() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let original = io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "buyer001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&original, &embed).unwrap();
        let marked = RawMesh { positions, triangles: original.triangles.clone() };
        let read = |m: &str| {
            let opts = ExtractOptions { key: "k".into(), message: Some(m.into()), ..Default::default() };
            extract_mesh(&marked, Some(&original), &opts).unwrap()
        };
        assert_eq!(read("buyer001").message_found, Some(true));
        // "buyer011" differs in one payload bit and scores high on this codeword, but the read
        // decodes buyer001 with conviction.
        let near = read("buyer011");
        assert_eq!(near.message_found, Some(false));
        assert_eq!(near.message.as_deref(), Some("buyer001"));
    }
}

#[cfg(test)]
mod part_tests {
    use super::*;

    fn obj_text(objects: &[(&str, &RawMesh)]) -> Vec<u8> {
        io::fresh::obj_objects(objects)
    }

    fn fixture(name: &str) -> RawMesh {
        let path = format!("{}/../tests/fixtures/meshes/{name}", env!("CARGO_MANIFEST_DIR"));
        io::read(name, &std::fs::read(path).unwrap()).unwrap().mesh().clone()
    }

    #[test]
    fn a_turned_copy_of_a_model_with_identical_parts_reads_blind() {
        // The truck's wheels are identical parts: the welded numbering orders them by position,
        // so a copy turned before it was welded has its patches in another order.
        let truck = fixture("CesiumMilkTruck.glb");
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "owner001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&truck, &embed).unwrap();
        let marked = RawMesh { positions, triangles: truck.triangles.clone() };
        let opts = ExtractOptions { key: "k".into(), message: Some("owner001".into()), ..Default::default() };
        // Before the reader tried the orders a turn can give, the first of these read with 33
        // bit errors and no mark found (the wheels' patches swapped).
        for seed in 1..=4 {
            let (turned, _) = crate::attack::similarity::similarity(&marked, seed);
            let report = extract_mesh(&turned, None, &opts).unwrap();
            assert_eq!((report.bit_errors, report.detected), (Some(0), true), "seed {seed}");
        }
    }

    #[test]
    fn a_marked_object_beside_another_reads_blind_on_its_own() {
        let fandisk = fixture("fandisk.obj");
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "owner001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&fandisk, &embed).unwrap();
        let marked = RawMesh { positions, triangles: fandisk.triangles.clone() };
        // The other model sits apart, 3 times the size: together they make other patches.
        let cow = fixture("cow.obj");
        let other = RawMesh {
            positions: cow.positions.iter().map(|p| [3.0 * p[0] + 10.0, 3.0 * p[1], 3.0 * p[2]]).collect(),
            triangles: cow.triangles.clone(),
        };
        let scene = obj_text(&[("the other model", &other), ("marked", &marked)]);
        let opts = ExtractOptions { key: "k".into(), message: Some("owner001".into()), ..Default::default() };
        let doc = io::read("scene.obj", &scene).unwrap();
        assert_eq!(doc.parts().len(), 2);
        let report = extract_file("scene.obj", &scene, &opts).unwrap();
        assert!(report.detected);
        assert_eq!(report.bit_errors, Some(0));
        assert_eq!(report.part.as_deref(), Some("marked"));
        // Against the original, the marked part registers on its own.
        let original = obj_text(&[("original", &fandisk)]);
        let informed = ExtractOptions { original: Some(("fandisk.obj".into(), original)), ..opts.clone() };
        let report = extract_file("scene.obj", &scene, &informed).unwrap();
        assert_eq!((report.bit_errors, report.part.as_deref()), (Some(0), Some("marked")));
        assert!(report.registration_rms_percent.unwrap() < 0.1);
        // Unmarked, the same scene reports no mark.
        let clean = obj_text(&[("the other model", &other), ("unmarked", &fandisk)]);
        let report = extract_file("clean.obj", &clean, &opts).unwrap();
        assert!(!report.detected);
        assert_eq!(report.message_found, Some(false));
    }

    #[test]
    fn a_marked_model_merged_into_another_objects_mesh_is_found_among_its_pieces() {
        let fandisk = fixture("fandisk.obj");
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "owner001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&fandisk, &embed).unwrap();
        // Kit-bashed: the marked model turned, moved and joined to a cow 3 times its size in one
        // object, so the file names no part of it.
        let (c, s) = (0.8_f64.cos(), 0.8_f64.sin());
        let mut scene = RawMesh {
            positions: positions.iter().map(|p| [c * p[0] - s * p[2] + 4.0, p[1] + 1.0, s * p[0] + c * p[2]]).collect(),
            triangles: fandisk.triangles.clone(),
        };
        let cow = fixture("cow.obj");
        let base = scene.positions.len() as u32;
        scene.positions.extend(cow.positions.iter().map(|p| [3.0 * p[0] - 6.0, 3.0 * p[1], 3.0 * p[2]]));
        scene.triangles.extend(cow.triangles.iter().map(|t| t.map(|i| i + base)));
        let file = obj_text(&[("kitbash", &scene)]);
        assert!(io::read("scene.obj", &file).unwrap().parts().is_empty());
        let opts = ExtractOptions { key: "k".into(), message: Some("owner001".into()), ..Default::default() };
        let original = obj_text(&[("original", &fandisk)]);
        let informed = ExtractOptions { original: Some(("fandisk.obj".into(), original)), ..opts.clone() };
        let report = extract_file("scene.obj", &file, &informed).unwrap();
        assert_eq!(report.bit_errors, Some(0), "{report:?}");
        assert_eq!(report.message_found, Some(true));
        assert!(report.part.as_deref().is_some_and(|p| p.starts_with("connected piece around (")), "{:?}", report.part);
        assert!(report.overlap.unwrap() > 0.95);
        assert!(report.original_found.unwrap() > 0.95, "{:?}", report.original_found);
        // Blind, the marked piece is read on its own too.
        let report = extract_file("scene.obj", &file, &opts).unwrap();
        assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
        assert!(report.part.as_deref().is_some_and(|p| p.starts_with("connected piece ")), "{:?}", report.part);
        // The same scene unmarked: nothing found either way.
        let clean_positions: Vec<[f64; 3]> = fandisk
            .positions
            .iter()
            .map(|p| [c * p[0] - s * p[2] + 4.0, p[1] + 1.0, s * p[0] + c * p[2]])
            .chain(cow.positions.iter().map(|p| [3.0 * p[0] - 6.0, 3.0 * p[1], 3.0 * p[2]]))
            .collect();
        let clean =
            obj_text(&[("kitbash", &RawMesh { positions: clean_positions, triangles: scene.triangles.clone() })]);
        for o in [&opts, &informed] {
            let report = extract_file("clean.obj", &clean, o).unwrap();
            assert!(!report.detected && report.part.is_none(), "{report:?}");
        }
    }

    /// A model of two objects, fandisk and a half-size cow beside it, marked as one mesh with
    /// key `k` and message `owner001`: the objects unmarked, then marked.
    fn two_object_model() -> (RawMesh, RawMesh, RawMesh, RawMesh) {
        let fandisk = fixture("fandisk.obj");
        let cow = fixture("cow.obj");
        let cow = RawMesh {
            positions: cow.positions.iter().map(|p| [0.5 * p[0] + 3.0, 0.5 * p[1], 0.5 * p[2]]).collect(),
            triangles: cow.triangles.clone(),
        };
        let mut model = fandisk.clone();
        let base = model.positions.len() as u32;
        model.positions.extend(&cow.positions);
        model.triangles.extend(cow.triangles.iter().map(|t| t.map(|v| v + base)));
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "owner001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&model, &embed).unwrap();
        let a = RawMesh { positions: positions[..base as usize].to_vec(), triangles: fandisk.triangles.clone() };
        let b = RawMesh { positions: positions[base as usize..].to_vec(), triangles: cow.triangles.clone() };
        (fandisk, cow, a, b)
    }

    #[test]
    fn a_part_copied_by_a_tool_is_left_out_of_one_more_place() {
        // The model marked is two objects, one mesh; a tool then gave the second object a moved
        // copy of its own (as glTF tools unshare an accessor two instances show). The whole
        // holds a copy the mark was not made with, and neither object carries the mark alone.
        let (_, _, a, b) = two_object_model();
        let copy = RawMesh {
            positions: b.positions.iter().map(|p| [p[0] + 2.0, p[1] - 1.0, p[2]]).collect(),
            triangles: b.triangles.clone(),
        };
        let opts = ExtractOptions { key: "k".into(), message: Some("owner001".into()), ..Default::default() };
        let file = obj_text(&[("body", &a), ("cow", &b), ("cow copy", &copy)]);
        let report = extract_file("copied.obj", &file, &opts).unwrap();
        assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
        assert_eq!(report.part.as_deref(), Some("all but repeated copies (cow copy)"));
        // A tool that orders the copy's triangles and corners its own way (gltfpack optimises
        // each mesh for the vertex cache) still leaves a copy.
        let reordered = RawMesh {
            positions: copy.positions.clone(),
            triangles: copy.triangles.iter().rev().map(|t| [t[1], t[2], t[0]]).collect(),
        };
        let file = obj_text(&[("body", &a), ("cow", &b), ("cow copy", &reordered)]);
        let report = extract_file("reordered.obj", &file, &opts).unwrap();
        assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
        assert_eq!(report.part.as_deref(), Some("all but repeated copies (cow copy)"));
        // An exporter that lists the copy first: the place keeping the second copy has the mark.
        let file = obj_text(&[("body", &a), ("cow copy", &copy), ("cow", &b)]);
        let report = extract_file("copy-first.obj", &file, &opts).unwrap();
        assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
        assert_eq!(report.part.as_deref(), Some("all but repeated copies (cow copy)"));
        // Without the copy the whole is the model, and no such place is read.
        let file = obj_text(&[("body", &a), ("cow", &b)]);
        let report = extract_file("model.obj", &file, &opts).unwrap();
        assert_eq!((report.bit_errors, report.part.as_deref()), (Some(0), None), "{report:?}");
    }

    #[test]
    fn copies_joined_into_the_same_parts_are_read_one_at_a_time() {
        // The model marked is two objects; a tool showing it twice then joined each object's
        // two instances into one part (glTF-Transform's `join`), so no part and not the whole
        // is the model the mark was made on.
        let (fandisk, cow, a, b) = two_object_model();
        // Each object with a copy of itself `shift` away, listed before or after it.
        let joined = |m: &RawMesh, shift: [f64; 3], copy_first: bool| {
            let moved: Vec<[f64; 3]> =
                m.positions.iter().map(|p| [p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]]).collect();
            let (first, second) = if copy_first { (&moved, &m.positions) } else { (&m.positions, &moved) };
            let n = m.positions.len() as u32;
            RawMesh {
                positions: first.iter().chain(second).copied().collect(),
                triangles: m.triangles.iter().copied().chain(m.triangles.iter().map(|t| t.map(|v| v + n))).collect(),
            }
        };
        let opts = ExtractOptions { key: "k".into(), message: Some("owner001".into()), ..Default::default() };
        for (shift, copy_first, place) in [
            ([6.0, 0.5, 0.0], false, "the first of copies side by side"),
            ([6.0, 0.5, 0.0], true, "the first of copies side by side"),
            // The copy lies first along the shift: it reads as well as the one marked where it was.
            ([-6.0, 0.0, 1.0], false, "the first of copies side by side"),
        ] {
            let file = obj_text(&[("body", &joined(&a, shift, copy_first)), ("cow", &joined(&b, shift, copy_first))]);
            let report = extract_file("joined.obj", &file, &opts).unwrap();
            assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{shift:?}: {report:?}");
            assert_eq!(report.part.as_deref(), Some(place));
        }
        // One object's copies joined, the other's left apart as two parts (a draco round trip
        // unshares an accessor the join did not merge): the place keeping the first copy
        // keeps the part copy on its side.
        let moved = |m: &RawMesh, shift: [f64; 3]| RawMesh {
            positions: m.positions.iter().map(|p| [p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]]).collect(),
            triangles: m.triangles.clone(),
        };
        let shift = [6.0, 0.5, 0.0];
        let file = obj_text(&[("cow copy", &moved(&b, shift)), ("body", &joined(&a, shift, false)), ("cow", &b)]);
        let report = extract_file("joined.obj", &file, &opts).unwrap();
        assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
        assert_eq!(report.part.as_deref(), Some("the first of copies side by side, without cow copy"));
        // The same file unmarked shows nothing.
        let a = RawMesh { positions: fandisk.positions.clone(), triangles: fandisk.triangles.clone() };
        let file =
            obj_text(&[("body", &joined(&a, [6.0, 0.5, 0.0], false)), ("cow", &joined(&cow, [6.0, 0.5, 0.0], false))]);
        let report = extract_file("clean.obj", &file, &opts).unwrap();
        assert!(!report.detected && report.message_found == Some(false), "{report:?}");
    }

    #[test]
    fn every_copy_in_a_scene_is_reported() {
        let fandisk = fixture("fandisk.obj");
        let mark = |message: &str| {
            let embed =
                crate::pipeline::EmbedOptions { key: "k".into(), message: message.into(), ..Default::default() };
            crate::pipeline::embed_mesh(&fandisk, &embed).unwrap().0
        };
        // Two buyers' copies of one owner's model, moved apart and joined with a cow in one
        // object.
        let cow = fixture("cow.obj");
        let mut scene = RawMesh::default();
        let copies: [(Vec<[f64; 3]>, [f64; 3]); 3] = [
            (mark("buyer001"), [4.0, 0.0, 0.0]),
            (cow.positions.iter().map(|p| [3.0 * p[0], 3.0 * p[1], 3.0 * p[2]]).collect(), [-6.0, 0.0, 0.0]),
            (mark("buyer002"), [0.0, 0.0, 5.0]),
        ];
        for (i, (positions, at)) in copies.iter().enumerate() {
            let base = scene.positions.len() as u32;
            scene.positions.extend(positions.iter().map(|p| [p[0] + at[0], p[1] + at[1], p[2] + at[2]]));
            let triangles = if i == 1 { &cow.triangles } else { &fandisk.triangles };
            scene.triangles.extend(triangles.iter().map(|t| t.map(|v| v + base)));
        }
        let file = obj_text(&[("scene", &scene)]);
        let opts = ExtractOptions { key: "k".into(), message: Some("buyer002".into()), ..Default::default() };
        let original = obj_text(&[("original", &fandisk)]);
        let informed = ExtractOptions { original: Some(("fandisk.obj".into(), original)), ..opts.clone() };
        for o in [&informed, &opts] {
            let report = extract_file("scene.obj", &file, o).unwrap();
            assert_eq!((report.message.as_deref(), report.message_found), (Some("buyer002"), Some(true)), "{report:?}");
            assert_eq!(report.copies.len(), 1, "{:?}", report.copies);
            let copy = &report.copies[0];
            assert_eq!((copy.message.as_deref(), copy.message_found), (Some("buyer001"), Some(false)));
            assert!(copy.part.starts_with("connected piece") && Some(&copy.part) != report.part.as_ref());
        }
    }
}
