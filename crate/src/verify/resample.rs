//! Resampling of a registered suspect onto the original's vertices: for each original vertex the
//! suspect surface point along the original vertex normal (or, failing that, the nearest one when
//! it is close), found with a BVH over the suspect. Vertices with no suspect surface near them are
//! erasures, so the original's own partition and bases apply to any remeshed or cropped suspect.
//! A suspect simplified by a tool that keeps the positions of the vertices it keeps is read at
//! those vertices instead (`read_at_kept_vertices`).

use crate::error::{MeshmarkError, Result};
use crate::mesh::predictable::Predictable;
use crate::mesh::spatial::{spatial_order, KdTree, TriangleBvh};
use crate::mesh::{bbox_diagonal, RawMesh, WeldedMesh};
use crate::numeric::similarity::Similarity;
use crate::numeric::vec3::{cross, dot, norm, sub};
use crate::verify::register::{Reference, RegisterOptions, Registration};

/// Bounds of the search around each original vertex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResampleOptions {
    /// Farthest suspect surface counted along the normal, as a share of the original's
    /// bounding-box diagonal (0.02 = 2 %).
    pub max_distance: f64,
    /// When the normal line finds nothing, the nearest suspect point still counts if its offset
    /// across the normal is at most this many mean edge lengths of the original; farther, the
    /// nearest point is on some other part of the surface (e.g. a crop border), so an erasure.
    pub fallback_edges: f64,
}

impl Default for ResampleOptions {
    fn default() -> Self {
        ResampleOptions { max_distance: 0.02, fallback_edges: 1.0 }
    }
}

/// How an original vertex was resampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Hit of the line along the vertex normal.
    Normal,
    /// Nearest suspect surface point (the line missed or grazed, e.g. near a border, a sharp
    /// edge or a fold).
    Nearest,
    /// A suspect vertex at the original vertex, in a suspect whose vertices are nearly all
    /// original vertices (a simplification that keeps positions, as meshoptimizer's does).
    Vertex,
    /// No suspect surface near the vertex.
    Erased,
}

/// The suspect resampled at the original's vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Resampled {
    /// One position per original vertex, in the original's frame; an erased vertex keeps its
    /// original position (check [`Resampled::found`]).
    pub positions: Vec<[f64; 3]>,
    /// Whether suspect surface was found for each vertex (false = erasure).
    pub found: Vec<bool>,
    /// Signed displacement along the original's unit vertex normal (0 for erasures).
    pub normal_offsets: Vec<f64>,
    /// How each vertex was resampled.
    pub sources: Vec<Source>,
    /// Number of erasures.
    pub erasures: usize,
    /// A second reading, where between [`KEPT_ALONE_SHARE`] and 0.9 (`KEPT_SHARE`) of the
    /// suspect's positions stand for original vertices: the suspect read at those vertices
    /// alone, every other original vertex erased (positions as in `positions`, then `found`).
    /// A simplifier that keeps some vertices where they were and places the rest anew (Blender's decimate)
    /// reads better so; one that places most of those it moves (the suite's) reads better on
    /// its surface, and the two cannot be told apart before reading.
    pub kept_alone: Option<(Vec<[f64; 3]>, Vec<bool>)>,
}

impl Resampled {
    /// Every one of `original_positions` an erasure, at its own position.
    fn all_erased(original_positions: &[[f64; 3]]) -> Resampled {
        let n = original_positions.len();
        Resampled {
            positions: original_positions.to_vec(),
            found: vec![false; n],
            normal_offsets: vec![0.0; n],
            sources: vec![Source::Erased; n],
            erasures: 0,
            kept_alone: None,
        }
    }
}

/// A line hit farther than this many times the nearest surface point counts as grazing (the
/// surface would be tilted by more than about 70° from the normal there).
const GRAZING: f64 = 3.0;

/// A suspect with at most this share of the original's vertex count may be a simplification
/// that kept vertices where they were.
const SIMPLIFIED: f64 = 0.95;

/// A suspect vertex stands for an original vertex when it lies within this share of the
/// vertex's shortest edge: far more than a mark or a 14-bit quantization moves it, far less than
/// the distance to any other vertex.
const KEPT_RADIUS: f64 = 0.25;

/// The share of the suspect's distinct positions that must stand for original vertices before
/// the suspect is read at its vertices. Measured on the marked glTF assets: 0.94–1.00 after
/// gltfpack's `-si 0.5`; about 0.55 after Blender's decimate 0.5 (DamagedHelmet, Duck: its
/// collapses keep an end vertex about half the time and place the rest); below 0.9 in every
/// cell of the robustness suite's simplifier, whose untouched vertices stay (above 0.7 on Duck
/// and the truck at 30 %). Read at its vertices alone from a share of 0.4, Blender's decimated
/// DamagedHelmet gave 0 bit errors instead of 26, but the suite lost fandisk at 70 % and the
/// vase at 50 % (0 → 0.52, 0.56): where many kept vertices were placed anew, erasing their
/// neighbourhoods costs more than their error. Between [`KEPT_ALONE_SHARE`] and this share both
/// readings are made.
const KEPT_SHARE: f64 = 0.9;

/// The share from which the reading at kept vertices alone is a second reading beside the line
/// search (see [`Resampled::kept_alone`]): Blender's decimate 0.5 keeps about 0.55.
pub const KEPT_ALONE_SHARE: f64 = 0.4;

fn face_normal(p: &[[f64; 3]], t: [u32; 3]) -> [f64; 3] {
    let [a, b, c] = t.map(|i| p[i as usize]);
    cross(sub(b, a), sub(c, a))
}

/// Resamples `suspect` (already in the original's frame, e.g. through
/// [`Registration::transform`]) at every original vertex along `normals` (unit vertex normals of
/// the original; a zero normal falls back to the nearest point).
///
/// Hits on suspect faces turned away from the vertex normal (relative to the suspect's dominant
/// orientation, so a suspect with reversed winding still works) are skipped: they are the other
/// side of a thin part, not the surface the vertex belongs to.
///
/// Fails with [`MeshmarkError::InvalidArgument`] when `normals` does not have one entry per
/// original vertex or a triangle refers to a missing vertex.
pub fn resample(
    original_positions: &[[f64; 3]],
    original_triangles: &[[u32; 3]],
    normals: &[[f64; 3]],
    suspect_positions: &[[f64; 3]],
    suspect_triangles: &[[u32; 3]],
    opts: &ResampleOptions,
) -> Result<Resampled> {
    let n = original_positions.len();
    if normals.len() != n {
        return Err(MeshmarkError::InvalidArgument(format!(
            "resampling needs one normal per original vertex ({n}), got {}",
            normals.len()
        )));
    }
    for (what, tris, count) in
        [("original", original_triangles, n), ("suspect", suspect_triangles, suspect_positions.len())]
    {
        if let Some(t) = tris.iter().find(|t| t.iter().any(|&i| i as usize >= count)) {
            return Err(MeshmarkError::InvalidArgument(format!(
                "{what} triangle {t:?} refers to a vertex beyond {count}"
            )));
        }
    }
    let mut used = vec![false; n];
    let mut edge_sum = 0.0;
    let mut edge_count = 0usize;
    // Each vertex's shortest edge, the scale at which a suspect vertex stands for it.
    let mut shortest = vec![f64::INFINITY; n];
    for t in original_triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            used[a] = true;
            let l = norm(sub(original_positions[a], original_positions[b]));
            edge_sum += l;
            edge_count += 1;
            shortest[a] = shortest[a].min(l);
            shortest[b] = shortest[b].min(l);
        }
    }
    let referenced: Vec<[f64; 3]> = original_positions.iter().zip(&used).filter(|(_, &u)| u).map(|(p, _)| *p).collect();
    let diag = bbox_diagonal(&referenced);
    let max_t = opts.max_distance * diag;
    let mean_edge = edge_sum / edge_count.max(1) as f64;
    let tangential = opts.fallback_edges * mean_edge;
    // Closer than this, a surface cannot be "the other side of a thin part"; at folds, half the
    // faces around a vertex may face away from its normal, and the copy of the vertex itself
    // must still count.
    let near = 0.05 * mean_edge;
    // Below this a hit is the vertex's own copy, and no grazing check is needed.
    let tiny = 1e-12 * diag;
    let mut out = Resampled::all_erased(original_positions);
    if let Some((share, mut kept)) =
        read_at_kept_vertices(original_positions, &used, &shortest, normals, suspect_positions, suspect_triangles)
    {
        if share >= KEPT_SHARE {
            kept.erasures = kept.found.iter().filter(|&&f| !f).count();
            return Ok(kept);
        }
        out.kept_alone = Some((kept.positions, kept.found));
    }
    let bvh = TriangleBvh::new(suspect_positions, suspect_triangles);
    if bvh.is_empty() {
        out.erasures = n;
        return Ok(out);
    }
    let facing = |tri: u32, nrm: [f64; 3]| dot(face_normal(suspect_positions, suspect_triangles[tri as usize]), nrm);
    // Pass 1: nearest line hit for every vertex, and the suspect's dominant orientation.
    // Queries in Morton order: consecutive ones open the same nodes, still in cache. Each
    // vertex's answer is its own, so the order changes no result.
    let order = spatial_order(original_positions);
    let mut hits = vec![None; n];
    let mut votes = 0i64;
    for &i in &order {
        let i = i as usize;
        let nrm = normals[i];
        let h = if dot(nrm, nrm) > 0.0 { bvh.line_nearest(original_positions[i], nrm, max_t) } else { None };
        if let Some(h) = h {
            votes += if facing(h.triangle, nrm) >= 0.0 { 1 } else { -1 };
        }
        hits[i] = h;
    }
    let orient = if votes >= 0 { 1.0 } else { -1.0 };
    let faces_ok = |tri: u32, nrm: [f64; 3], dist: f64| dist <= near || orient * facing(tri, nrm) >= 0.0;
    // Pass 2: keep facing hits, look again (facing only) where the nearest hit faced away, and
    // fall back to the nearest point where the line found nothing.
    for &i in &order {
        let i = i as usize;
        if !used[i] {
            continue;
        }
        let p = original_positions[i];
        let nrm = normals[i];
        let has_normal = dot(nrm, nrm) > 0.0;
        let mut hit = hits[i];
        if let Some(h) = hit {
            if !faces_ok(h.triangle, nrm, h.t.abs()) {
                hit = bvh.line_nearest_filtered(p, nrm, max_t, |t, at| faces_ok(t, nrm, at.abs()));
            }
        }
        if let Some(h) = hit {
            // A line that grazes past the vertex's own surface hits something farther away;
            // when the surface is much closer than the hit, the nearest point is the answer.
            let at = h.t.abs();
            let closer = if at > tiny {
                let r = at / GRAZING;
                bvh.closest_point_within(p, r * r).filter(|c| faces_ok(c.triangle, nrm, c.distance2.sqrt()))
            } else {
                None
            };
            match closer {
                None => {
                    out.positions[i] = h.point;
                    out.normal_offsets[i] = h.t;
                    out.sources[i] = Source::Normal;
                }
                Some(c) => {
                    out.positions[i] = c.point;
                    out.normal_offsets[i] = dot(sub(c.point, p), nrm);
                    out.sources[i] = Source::Nearest;
                }
            }
            out.found[i] = true;
            continue;
        }
        if let Some(c) = bvh.closest_point_within(p, max_t * max_t) {
            let d = sub(c.point, p);
            let along = if has_normal { dot(d, nrm) } else { 0.0 };
            let across2 = (dot(d, d) - along * along).max(0.0);
            let dist = c.distance2.sqrt();
            if across2 <= tangential * tangential && (!has_normal || faces_ok(c.triangle, nrm, dist)) {
                out.positions[i] = c.point;
                out.normal_offsets[i] = along;
                out.found[i] = true;
                out.sources[i] = Source::Nearest;
            }
        }
    }
    out.erasures = out.found.iter().filter(|&&f| !f).count();
    Ok(out)
}

/// Reads a suspect simplified by a tool that keeps the positions of the vertices it keeps
/// (meshoptimizer's simplifier, behind gltfpack's `-si` and glTF-Transform's `simplify`) at
/// those vertices. Its coarser surface lies off the original's between them by far more than the
/// mark (the chord of every curve it cut), so the line hits there are mostly the tool's error;
/// at a kept vertex the displacement is exactly the mark's. Where the suspect has at most
/// [`SIMPLIFIED`] of the original's vertex count and at least [`KEPT_ALONE_SHARE`] of its
/// distinct positions stand for original vertices (within [`KEPT_RADIUS`] of their shortest
/// edge, `shortest`), returns that share and the reading in which every original vertex with a
/// suspect vertex is read there and every other one is an erasure. From [`KEPT_SHARE`] that
/// reading replaces the line search (informed bit errors on the four glTF assets after gltfpack
/// `-si 0.5`: 23–34 before, 0 after); below, it is read beside it.
fn read_at_kept_vertices(
    original_positions: &[[f64; 3]],
    used: &[bool],
    shortest: &[f64],
    normals: &[[f64; 3]],
    suspect_positions: &[[f64; 3]],
    suspect_triangles: &[[u32; 3]],
) -> Option<(f64, Resampled)> {
    let originals = used.iter().filter(|&&u| u).count();
    let mut referenced = vec![false; suspect_positions.len()];
    for t in suspect_triangles {
        for &i in t {
            referenced[i as usize] = true;
        }
    }
    let mut distinct: Vec<[f64; 3]> =
        suspect_positions.iter().zip(&referenced).filter(|(_, &r)| r).map(|(p, _)| *p).collect();
    distinct.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])).then(a[2].total_cmp(&b[2])));
    distinct.dedup();
    if distinct.is_empty() || distinct.len() as f64 > SIMPLIFIED * originals as f64 {
        return None;
    }
    let tree = KdTree::new(&distinct);
    let kept: Vec<Option<usize>> = (0..original_positions.len())
        .map(|i| {
            let r = KEPT_RADIUS * shortest[i];
            if used[i] && r > 0.0 {
                tree.nearest_within(original_positions[i], r * r).map(|(j, _)| j)
            } else {
                None
            }
        })
        .collect();
    let mut stands = vec![false; distinct.len()];
    for &j in kept.iter().flatten() {
        stands[j] = true;
    }
    let share = stands.iter().filter(|&&s| s).count() as f64 / distinct.len() as f64;
    if share < KEPT_ALONE_SHARE {
        return None;
    }
    // Every other vertex stays an erasure.
    let mut out = Resampled::all_erased(original_positions);
    for (i, j) in kept.iter().enumerate() {
        if let Some(&j) = j.as_ref() {
            let q = distinct[j];
            out.positions[i] = q;
            out.normal_offsets[i] = dot(sub(q, original_positions[i]), normals[i]);
            out.found[i] = true;
            out.sources[i] = Source::Vertex;
        }
    }
    Some((share, out))
}

/// Informed resampling in one call: registers `suspect` onto `original` (default options), moves
/// it into the original's frame and resamples it at the original's welded vertices. A copy that
/// was smoothed (or subdivided) is then followed (`follow_shape`). To check many suspects
/// against one original, build a [`Reference`] once and call [`resample`].
pub fn register_and_resample(
    original: &WeldedMesh,
    suspect: &RawMesh,
    opts: &ResampleOptions,
) -> Result<(Registration, Resampled)> {
    let reference = Reference::new(&original.positions, &original.triangles)?;
    let reg = reference.register_mesh(suspect, &RegisterOptions::default())?;
    let normals = original.vertex_normals();
    let r = resample_moved(&original.positions, &original.triangles, &normals, suspect, &reg.transform, opts)?;
    Ok(follow_shape(original, &normals, suspect, reg, r, opts))
}

/// Rounds of [`follow_shape`] at most. On the robustness suite (2 trials, smoothing 5 to 50 on
/// six assets, 24 cells), with two free umbrella powers: 9 cells above 0 after one round, 6
/// after three; with the directions of [`Predictable`], 1 after four (the truck's smoothing 50).
/// Each round costs a registration refinement and a resampling.
const SHAPE_ROUNDS: usize = 4;

/// The predicted shape's normal RMS, as a share of the original's diagonal, from which a copy
/// is followed: above what the mark itself (8e-5 at the default strength, nearly orthogonal to
/// the directions) or noise fits, below the smoothing 5 on every mesh of the suite.
const SHAPE_FROM: f64 = 1e-4;

/// How much better than the original the first shape must fit the copy (the ratio of the
/// registration residuals) for the copy to be followed: smoothing the suite's meshes 5 to 50
/// times gave 0.09–0.30; Loop subdivision, noise and Blender's decimate about 1.0–1.1, and
/// following Blender's decimate of the truck lost its read (15 bit errors, found → 33).
const SHAPE_GAIN: f64 = 0.8;

/// A round that changes the predicted shape by less than this share of the diagonal (normal
/// RMS) is the last.
const SHAPE_SETTLED: f64 = 1e-5;

/// Follows a smoothed copy. A smoothed surface lies inside the original by far more than the
/// mark, and registering it with scale grows it back (Spot smoothed 30 times: scale 1.006),
/// which slides every hit along the original's normals by a share of the smoothing's own large
/// and sharply varying displacement: Spot read with 18–34 bit errors although its vertices
/// themselves still carried the mark exactly. So what the original predicts ([`Predictable`])
/// is fitted to the first reading, the original moved as predicted, the copy's pose refined
/// onto that shape and resampled from its vertices along its normals, and again until the shape
/// settles ([`SHAPE_ROUNDS`]); the positions are still the copy's, so the informed read sees the
/// smoothing and removes it again. The fit does not depend on a key, so p-values stand.
fn follow_shape(
    original: &WeldedMesh,
    normals: &[[f64; 3]],
    suspect: &RawMesh,
    mut reg: Registration,
    mut r: Resampled,
    opts: &ResampleOptions,
) -> (Registration, Resampled) {
    let adjacency = original.adjacency();
    let predictable = Predictable::new(&original.positions, &original.triangles, &adjacency, normals);
    let diagonal = bbox_diagonal(&original.positions);
    let mut last: Option<Vec<[f64; 3]>> = None;
    // The residual of the copy's fit, to the original and then to each shape followed.
    let mut residual = reg.rms_percent;
    for _ in 0..SHAPE_ROUNDS {
        let live: Vec<usize> = (0..r.found.len()).filter(|&i| r.found[i]).collect();
        let offsets: Vec<f64> =
            r.positions.iter().zip(&original.positions).zip(normals).map(|((q, p), n)| dot(sub(*q, *p), *n)).collect();
        let Some(fit) = predictable.fit(&live, &offsets) else {
            break;
        };
        let shape = predictable.shape(&fit);
        let from = last.as_deref().unwrap_or(&original.positions);
        let change = normal_rms(&shape, from, normals, &live);
        if change.is_nan() || change < if last.is_none() { SHAPE_FROM } else { SHAPE_SETTLED } * diagonal {
            break;
        }
        let moved: Vec<[f64; 3]> = suspect.positions.iter().map(|&p| reg.transform.apply(p)).collect();
        // Following is a second look: where the shape cannot be registered onto (a fit gone
        // non-finite on a degenerate mesh), the reading made so far stands.
        let Ok(refined) = Reference::new(&shape, &original.triangles)
            .and_then(|r| r.refine(&moved, &suspect.triangles, &RegisterOptions::default()))
        else {
            break;
        };
        // A smoothed copy fits the shape far better than the original (Spot smoothed 30 times:
        // 0.14 % of the diagonal → 0.02 %); a simplified, subdivided or noisy one does not, and
        // following it there only moves its hits.
        let bar = if last.is_none() { SHAPE_GAIN } else { 1.0 };
        if refined.rms_percent >= bar * residual || refined.rms_percent.is_nan() {
            break;
        }
        residual = refined.rms_percent;
        let transform = refined.transform.after(&reg.transform);
        let shape_normals = crate::mesh::vertex_normals(&shape, &original.triangles);
        let Ok(followed) = resample_moved(&shape, &original.triangles, &shape_normals, suspect, &transform, opts)
        else {
            break;
        };
        r = followed;
        reg = Registration { transform, ..reg };
        last = Some(shape);
    }
    (reg, r)
}

/// RMS over `live` of the normal part of `a − b`.
fn normal_rms(a: &[[f64; 3]], b: &[[f64; 3]], normals: &[[f64; 3]], live: &[usize]) -> f64 {
    let sum: f64 = live.iter().map(|&i| dot(sub(a[i], b[i]), normals[i]).powi(2)).sum();
    (sum / live.len().max(1) as f64).sqrt()
}

/// Moves `suspect` into the original's frame by `transform` (what its registration found) and
/// resamples it at the original's welded vertices along their normals.
pub fn resample_registered(
    original: &WeldedMesh,
    suspect: &RawMesh,
    transform: &Similarity,
    opts: &ResampleOptions,
) -> Result<Resampled> {
    let normals = original.vertex_normals();
    resample_moved(&original.positions, &original.triangles, &normals, suspect, transform, opts)
}

/// [`resample`] of `suspect` moved by `transform` at the vertices `positions` (of a mesh with
/// `triangles`) along `normals`.
fn resample_moved(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    normals: &[[f64; 3]],
    suspect: &RawMesh,
    transform: &Similarity,
    opts: &ResampleOptions,
) -> Result<Resampled> {
    let moved: Vec<[f64; 3]> = suspect.positions.iter().map(|&p| transform.apply(p)).collect();
    resample(positions, triangles, normals, &moved, &suspect.triangles, opts)
}
