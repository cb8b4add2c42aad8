//! A suspect's places: the whole file, its named parts, the file without its repeated parts,
//! its other placements and its connected pieces, each read on its own, and the most significant
//! reading kept with its p-values paid for every place read (a union bound fixed before reading).

use super::admit::scheme_name;
use super::extract::{
    adjusted, decisive, prepare_original, prepare_suspect, read_prepared_searching, settled, strength,
};
use super::PreparedSuspect;
use super::{CopyReport, ExtractOptions, ExtractReport};
use crate::error::Result;
use crate::io;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::schemes::payload;
use crate::schemes::robust::blind::Search;
use crate::spectral::Model;
use crate::verify::{copies, pieces};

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
    best_of_parts(None, suspect.mesh(), &places, original.as_ref(), opts, |part| {
        prepare_suspect(part, original.as_ref(), opts.scheme.as_deref())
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
/// without the others. `prepare` prepares the suspect or a piece of it against `original` (blind
/// when `None`); `whole` is the whole suspect prepared when the caller has it already.
///
/// - The whole and each named part (OBJ objects and groups, glTF meshes) are read, and the most
///   significant reading kept.
/// - The `pieces` ([`pieces_of`]) are read one by one until one shows the mark (or the message
///   asked for): after the whole and its parts when those show nothing, or, against an original,
///   before them (a suspect with places shaped like the original is likely a scene). The whole is
///   then skipped when a piece shows the mark with at least half of the original found in it
///   ([`COMPLETE_PIECE`]); a piece that holds less (one part of a multi-part original) may be
///   beaten by the whole.
/// - Once the mark is found in a part or piece, the pieces not read yet that could be other
///   copies of it (apart from it, of 0.5–2 times its triangles) are read too, and every other
///   place that holds this key's mark (the message asked for or another) is listed in `copies`.
/// - Blind, every place but the pieces is first read as it is ([`Search::AsIs`]); only when none
///   of them finds the mark with p < [`DECISIVE_LOG10_P`](super::DECISIVE_LOG10_P) are they read
///   again with the full search, in order, and the places after one that finds it so keep their
///   first reading: they can only add a copy to the list.
///
/// The reading reported names the part or piece it came from, and its p-values pay for the
/// readings of its kind (a weighted union bound fixed before any reading: the whole and its parts
/// share `1 −` [`PIECE_SHARE`] of the level when there are pieces, the pieces share the rest), so
/// the false-positive level holds however many places are read, and for every copy listed. A
/// place read twice pays once: its reading as it is is the first candidate of its full search,
/// at the same weight.
pub fn best_of_parts(
    whole: Option<&PreparedSuspect>,
    raw: &RawMesh,
    places: &Places,
    original: Option<&Model>,
    opts: &ExtractOptions,
    prepare: impl FnMut(&RawMesh) -> Result<PreparedSuspect>,
) -> Result<ExtractReport> {
    let Places { parts, placements, pieces } = *places;
    let mut reader = Reader { raw, whole, original, opts, prepare };
    if parts.is_empty() && pieces.is_empty() && placements.is_empty() {
        return reader.read_whole(Search::Full);
    }
    let expected = opts.message.as_deref().map(payload::parse_message).transpose()?;
    let part_faces: Vec<Vec<u32>> = parts.iter().map(part_faces).collect();
    // Pieces that are named parts are read once, as pieces when those come first, as parts
    // otherwise.
    let piece_is_part: Vec<bool> = pieces.iter().map(|p| part_faces.contains(&p.triangles)).collect();
    let pieces_first = original.is_some();
    let mut places: Vec<Place> = Vec::new();
    let mut piece_read = vec![false; pieces.len()];
    let read_piece = |i: usize, search: Search, reader: &mut Reader<_>, piece_read: &mut [bool]| {
        piece_read[i] = true;
        let p = &pieces[i];
        let site = Site::Faces { name: p.name.clone(), faces: p.triangles.clone(), part: false, always: true };
        let read = reader.prepare(&site).and_then(|prepared| reader.read(&prepared, &site, search));
        read.ok().map(|r| Place {
            report: adjusted(r, pieces.len(), PIECE_SHARE, expected),
            faces: Some(p.triangles.clone()),
        })
    };
    let mut done = false;
    if let Some(model) = original {
        let n = model.mesh.vertex_count();
        let complete =
            |r: &ExtractReport| r.erased_vertices.is_some_and(|e| e as f64 <= (1.0 - COMPLETE_PIECE) * n as f64);
        for i in 0..pieces.len() {
            if let Some(place) = read_piece(i, Search::Full, &mut reader, &mut piece_read) {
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
        // The whole, the parts (but those read as pieces), the file without its repeated parts,
        // the whole with its instances placed otherwise: the places the union counts.
        let mut sites = vec![Site::Whole];
        for (part, faces) in parts.iter().zip(&part_faces) {
            if !(pieces_first && pieces.iter().any(|p| &p.triangles == faces)) {
                sites.push(Site::Faces { name: part.name.clone(), faces: faces.clone(), part: true, always: true });
            }
        }
        for (name, faces, always) in without_repeats(raw, parts, &part_faces) {
            sites.push(Site::Faces { name, faces, part: false, always });
        }
        sites.extend(placements.iter().map(|(name, mesh)| Site::Moved { name: name.clone(), mesh }));
        // Blind, each place as it is first: a model found in one part is then not searched for
        // in full in the whole and in the parts before it, which costs an unmarked part seconds
        // (the turned orders of a part with ties, the smoothing walk, the legacy structure). The
        // places so prepared are kept for the full search while they are small.
        // `None`: not read so; `Some(None)`: the scheme cannot read the place.
        let mut as_is: Vec<Option<Option<Read>>> = Vec::new();
        // The whole alone (a file whose only places are pieces) gains nothing from it: its full
        // search starts with the same reading.
        let mut found_as_is = false;
        if original.is_none() && sites.len() > 1 {
            let mut held = 0usize;
            for site in &sites {
                if found_as_is && !site.read_after_find() {
                    as_is.push(None);
                    continue;
                }
                let mut read = reader.read_site(site, Search::AsIs, None)?;
                if let Some(r) = read.as_mut() {
                    found_as_is |= decisive(&r.report);
                    held += r.prepared.as_ref().map_or(0, PreparedSuspect::vertices);
                    if held > KEPT_VERTICES {
                        r.prepared = None;
                    }
                }
                as_is.push(Some(read));
            }
        }
        as_is.resize_with(sites.len(), || None);
        let mut first: Vec<Place> = Vec::new();
        // The union counts the whole, the parts the scheme can read, and every other place,
        // whether it is read or skipped.
        let mut n = 0usize;
        for (site, earlier) in sites.iter().zip(as_is) {
            let any_decisive = found_as_is || first.iter().any(|p| decisive(&p.report));
            let read = match earlier {
                Some(None) => None,
                // Once a place has found the mark beyond doubt, the others keep their reading as
                // they are, or are skipped if they were.
                Some(Some(r)) if any_decisive => Some(r),
                _ if any_decisive && !site.read_after_find() => {
                    n += 1;
                    continue;
                }
                earlier => {
                    let search = if any_decisive { Search::AsIs } else { Search::Full };
                    reader.read_site(site, search, earlier.flatten().and_then(|r| r.prepared))?
                }
            };
            match read {
                Some(r) => {
                    n += 1;
                    first.push(Place { report: r.report, faces: site.faces() });
                }
                None if !matches!(site, Site::Faces { part: true, .. }) => n += 1,
                None => {}
            }
        }
        let share = if pieces.is_empty() { 1.0 } else { 1.0 - PIECE_SHARE };
        for mut place in first {
            place.report = adjusted(place.report, n, share, expected);
            places.push(place);
        }
        if !pieces_first && !places.iter().any(|p| settled(&p.report)) {
            // The pieces that are parts were read with them.
            for i in (0..pieces.len()).filter(|&i| !piece_is_part[i]) {
                if let Some(place) = read_piece(i, Search::Full, &mut reader, &mut piece_read) {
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
                places.extend(read_piece(i, search, &mut reader, &mut piece_read));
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

/// Most vertices, over the places prepared for their first reading, whose preparations are
/// kept for the full search: a blind model holds about 0.5 kB a vertex (its patches' bases), so
/// this keeps the extra memory near 100 MB, about what the whole of such a file takes, and spares
/// an unmarked file of that size a second decomposition of every place.
const KEPT_VERTICES: usize = 250_000;

/// A place of a suspect that [`best_of_parts`] reads before its pieces.
enum Site<'a> {
    /// The whole suspect.
    Whole,
    /// Some of its triangles, named; `part`: a named part of the file (counted in the union only
    /// when the scheme can read it); `always`: read even once another place found the mark
    /// beyond doubt.
    Faces { name: String, faces: Vec<u32>, part: bool, always: bool },
    /// The whole with its instanced meshes placed otherwise; read only while nothing is found.
    Moved { name: String, mesh: &'a RawMesh },
}

impl Site<'_> {
    /// Whether the place is read once another one found the mark beyond doubt.
    fn read_after_find(&self) -> bool {
        match self {
            Site::Whole => true,
            Site::Faces { always, .. } => *always,
            Site::Moved { .. } => false,
        }
    }

    /// The place's triangles (`None`: the whole, or all of it moved).
    fn faces(&self) -> Option<Vec<u32>> {
        match self {
            Site::Faces { faces, .. } => Some(faces.clone()),
            _ => None,
        }
    }
}

/// A place's reading, with its preparation when it is kept for another reading.
struct Read {
    report: ExtractReport,
    prepared: Option<PreparedSuspect>,
}

/// Prepares and reads the places of one suspect.
struct Reader<'a, F> {
    raw: &'a RawMesh,
    whole: Option<&'a PreparedSuspect>,
    original: Option<&'a Model>,
    opts: &'a ExtractOptions,
    prepare: F,
}

impl<F: FnMut(&RawMesh) -> Result<PreparedSuspect>> Reader<'_, F> {
    /// The whole suspect's reading.
    fn read_whole(&mut self, search: Search) -> Result<ExtractReport> {
        match self.whole {
            Some(prepared) => self.read(prepared, &Site::Whole, search),
            None => {
                let prepared = self.prepare(&Site::Whole)?;
                self.read(&prepared, &Site::Whole, search)
            }
        }
    }

    /// A place prepared on its own; an error where the scheme cannot read it (a part too small
    /// or too flat carries no mark of its own).
    fn prepare(&mut self, site: &Site) -> Result<PreparedSuspect> {
        match site {
            Site::Whole => (self.prepare)(self.raw),
            Site::Faces { faces, .. } => {
                let triangles: Vec<[u32; 3]> = faces.iter().map(|&t| self.raw.triangles[t as usize]).collect();
                (self.prepare)(&RawMesh::compact(&self.raw.positions, &triangles))
            }
            Site::Moved { mesh, .. } => (self.prepare)(mesh),
        }
    }

    /// A prepared place's reading, named for the place.
    fn read(&self, prepared: &PreparedSuspect, site: &Site, search: Search) -> Result<ExtractReport> {
        let mut r = read_prepared_searching(prepared, self.original, self.opts, search)?;
        match site {
            Site::Whole => {}
            Site::Faces { name, .. } | Site::Moved { name, .. } => r.part = Some(name.clone()),
        }
        Ok(r)
    }

    /// A place read (`prepared`, when it was prepared already), its preparation kept with it;
    /// `Ok(None)` when the scheme cannot read it, and an error only from the whole.
    fn read_site(&mut self, site: &Site, search: Search, prepared: Option<PreparedSuspect>) -> Result<Option<Read>> {
        if let (Site::Whole, None) = (site, &prepared) {
            if self.whole.is_some() {
                return self.read_whole(search).map(|report| Some(Read { report, prepared: None }));
            }
        }
        let read = match prepared {
            Some(p) => Ok(p),
            None => self.prepare(site),
        }
        .and_then(|p| Ok(Read { report: self.read(&p, site, search)?, prepared: Some(p) }));
        match (read, site) {
            (Ok(r), _) => Ok(Some(r)),
            (Err(e), Site::Whole) => Err(e),
            (Err(_), _) => Ok(None),
        }
    }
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
            same_corners(a, b, REPEAT_TOLERANCE * diagonal.max(f64::MIN_POSITIVE))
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

/// Whether two parts' centred corners, sorted ([`centred_corners`]), are the same points within
/// `tol` in every coordinate: side by side, or else as sets, every corner of each within `tol`
/// of one of the other's. The sets are needed where a rounding reordered the sort: coordinates
/// that tie in one copy differ by a rounding in the other, and the sort interleaves those corners
/// another way (Blender's OBJ export of GlassVaseFlowers' two vases, whose rings of corners
/// share coordinates, lay up to 0.016 apart side by side, a tenth of their size, and 1e-6 apart as
/// sets).
fn same_corners(a: &[[f64; 3]], b: &[[f64; 3]], tol: f64) -> bool {
    let near = |p: &[f64; 3], q: &[f64; 3]| within(p, q, tol);
    if a.len() != b.len() {
        return false;
    }
    if a.iter().zip(b).all(|(p, q)| near(p, q)) {
        return true;
    }
    let extent = |c: &[[f64; 3]]| {
        c.iter().fold([[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]], |[lo, hi], p| {
            [[0, 1, 2].map(|k| lo[k].min(p[k])), [0, 1, 2].map(|k| hi[k].max(p[k]))]
        })
    };
    let ([la, ha], [lb, hb]) = (extent(a), extent(b));
    near(&la, &lb) && near(&ha, &hb) && covered(a, b, tol) && covered(b, a, tol)
}

/// Whether every point of `a` lies within `tol` in every coordinate of a point of `b`, looked up
/// in a grid of cells `tol` wide over `b`: a point's match lies in its cell or a neighbour.
fn covered(a: &[[f64; 3]], b: &[[f64; 3]], tol: f64) -> bool {
    let cell = |p: &[f64; 3]| p.map(|x| (x / tol).floor() as i64);
    let mut grid: std::collections::HashMap<[i64; 3], Vec<u32>> = std::collections::HashMap::new();
    for (i, q) in b.iter().enumerate() {
        grid.entry(cell(q)).or_default().push(i as u32);
    }
    a.iter().all(|p| {
        let c = cell(p);
        (0..27).any(|n| {
            let at = [n % 3, n / 3 % 3, n / 9].map(|d| d as i64 - 1);
            let key = [0, 1, 2].map(|k| c[k].saturating_add(at[k]));
            grid.get(&key).is_some_and(|v| v.iter().any(|&i| within(p, &b[i as usize], tol)))
        })
    })
}

/// Whether `p` and `q` are within `tol` of each other in every coordinate.
fn within(p: &[f64; 3], q: &[f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (q[k] - p[k]).abs() <= tol)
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

#[cfg(test)]
mod part_tests {
    use super::*;
    use crate::pipeline::{extract_file, extract_mesh};

    fn obj_text(objects: &[(&str, &RawMesh)]) -> Vec<u8> {
        io::fresh::obj_objects(objects)
    }

    /// `mesh` marked under key "k" with the message "owner001".
    fn marked(mesh: &RawMesh) -> RawMesh {
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "owner001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(mesh, &embed).unwrap();
        RawMesh { positions, triangles: mesh.triangles.clone() }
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
        let marked = marked(&truck);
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
        let marked = marked(&fandisk);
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

    #[test]
    fn copies_a_rounding_sorts_apart_are_still_copies() {
        // Two corners tie in x in one copy and, rounded after the shift, not in the other (as
        // a text export's six decimals do): the sort puts them the other way round.
        let one = [[0.1, 0.5, 0.0], [0.1, 0.2, 0.0], [0.6, 0.9, 0.3]];
        let other = [[0.35, 0.5, 0.0], [0.350001, 0.2, 0.0], [0.85, 0.9, 0.3]];
        let mesh =
            RawMesh { positions: one.iter().chain(&other).copied().collect(), triangles: vec![[0, 1, 2], [3, 4, 5]] };
        let (a, diagonal) = centred_corners(&mesh, &[0]);
        let (b, _) = centred_corners(&mesh, &[1]);
        assert!(a.iter().zip(&b).any(|(p, q)| (p[1] - q[1]).abs() > 0.1), "{a:?} {b:?}");
        let tol = REPEAT_TOLERANCE * diagonal;
        assert!(same_corners(&a, &b, tol));
        // A corner moved by more than the tolerance makes it another part.
        let mut moved = mesh.clone();
        moved.positions[5][2] += 100.0 * tol;
        let (c, _) = centred_corners(&moved, &[1]);
        assert!(!same_corners(&a, &c, tol));
    }
}
