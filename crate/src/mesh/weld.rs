//! Welding: the canonical mesh every computation runs on, made from a raw one (coincident
//! positions merged, vertices numbered by position so results do not depend on the file's
//! vertex order, unreferenced vertices and bad faces set aside), and the way back to every raw
//! vertex.

use super::adjacency::Adjacency;
use super::geometry::{bbox_diagonal, vertex_normals};
use super::grid::Reduction;
use super::raw::RawMesh;
use crate::error::{MeshmarkError, Result};
use crate::numeric::buckets;
use crate::numeric::vec3::{cross, norm, sub};

/// Sentinel in [`WeldedMesh::raw_to_welded`] for a raw vertex no face uses.
pub const UNREFERENCED: u32 = u32::MAX;

/// How a mesh is welded and numbered: the structure a mark is made on and read with. A reader
/// rebuilds it from a file, so a change to it must leave the old one readable; marks are made
/// with [`Structure::Current`], and reads try [`Structure::Legacy`] when the current one finds no
/// mark (see `docs/algorithm.md`, "Structure versions").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// Copies of a position that reach a common neighbour only through border edges, one face
    /// on each side (a seam's end, or copies a tool merged), weld; vertices are numbered along
    /// [`NUMBERING_DIRECTION`].
    Current,
    /// As releases up to December 2026 welded: copies with a common neighbour stay apart
    /// (a mark then opens a hairline crack at a seam's end), and vertices are numbered by grid
    /// cells of about 1/1024 of the diagonal (a mirror pair on a cell face was ordered by the
    /// mark's noise).
    Legacy,
}

/// The direction along which [`Structure::Current`] numbers welded vertices: generic, so that
/// no axis-aligned plane, diagonal or quarter-turn, the symmetries models are built with, is
/// level along it.
pub const NUMBERING_DIRECTION: [f64; 3] = [1.0, std::f64::consts::SQRT_2, 1.732_050_807_568_877_2];

/// The sort key of a position numbered along `d`: its projection on `d`, then its coordinates.
fn along(p: [f64; 3], d: [f64; 3]) -> [f64; 6] {
    [p[0] * d[0] + p[1] * d[1] + p[2] * d[2], p[0], p[1], p[2], 0.0, 0.0]
}

/// The number each of `positions` (distinct, as a welded mesh's) would get if [`Structure::Current`]
/// numbered along `direction` instead of [`NUMBERING_DIRECTION`]: the numbering of the copy a
/// rotation maps `direction` to.
pub fn numbering_along(positions: &[[f64; 3]], direction: [f64; 3]) -> Vec<u32> {
    let mut keyed: Vec<([u64; 6], u32)> =
        positions.iter().zip(0u32..).map(|(&p, i)| (along(p, direction).map(total_order_key), i)).collect();
    keyed.sort_unstable();
    let mut number = vec![0u32; positions.len()];
    for (k, &(_, i)) in keyed.iter().enumerate() {
        number[i as usize] = k as u32;
    }
    number
}

/// Side of the grid cells that order welded vertices under [`Structure::Legacy`]: about 1/1024
/// of the bounding-box diagonal of the vertices `used`, rounded down to a power of two so that
/// the small change a mark makes to the diagonal leaves it as it is. The grid's origin is the
/// coordinate origin, not the box's corner, which a mark moves.
fn coarse_cell(positions: &[[f64; 3]], used: &[u32]) -> f64 {
    let pts: Vec<[f64; 3]> = used.iter().map(|&i| positions[i as usize]).collect();
    let d = bbox_diagonal(&pts);
    if !(d.is_finite() && d > 0.0) {
        return 1.0;
    }
    2f64.powi((d / 1024.0).log2().floor() as i32)
}

/// The welded, canonical mesh: one vertex per distinct referenced position (copies that only
/// collided stay apart), numbered by position (see [`Structure`]); triangles canonical (smallest
/// index first), sorted, without degenerate or duplicate faces.
#[derive(Debug, Clone)]
pub struct WeldedMesh {
    /// Distinct positions, sorted along [`NUMBERING_DIRECTION`] (or, [`Structure::Legacy`], by
    /// grid cell), then lexicographically.
    pub positions: Vec<[f64; 3]>,
    /// Triangles over `positions`, canonical and sorted.
    pub triangles: Vec<[u32; 3]>,
    /// For each raw vertex its welded vertex, or [`UNREFERENCED`]. In a proxy, the vertex of
    /// the raw vertex's cell.
    pub raw_to_welded: Vec<u32>,
    /// For the proxy of a mesh too big to decompose whole, its grid
    /// (see [`weld_or_reduce`](super::weld_or_reduce)); `None` for a welded mesh.
    reduction: Option<Box<Reduction>>,
}

impl WeldedMesh {
    /// Welds a raw mesh with the [`Structure::Current`] structure. Fails on bad indices,
    /// non-finite coordinates or no usable face.
    pub fn weld(raw: &RawMesh) -> Result<Self> {
        WeldedMesh::weld_as(raw, Structure::Current)
    }

    /// Welds a raw mesh with the given structure.
    pub fn weld_as(raw: &RawMesh, structure: Structure) -> Result<Self> {
        raw.validate()?;
        let n = raw.positions.len();
        let mut used = vec![false; n];
        for t in &raw.triangles {
            for &i in t {
                used[i as usize] = true;
            }
        }
        let mut order: Vec<u32> = (0..n as u32).filter(|&i| used[i as usize]).collect();
        // Ordered along a fixed generic direction first, exact position second. The order is
        // what the structural partition falls back on where connectivity cannot tell vertices
        // apart (a symmetric part, identical components, regular grids), so it must not change
        // under the mark's small moves. Two vertices a symmetry of the graph exchanges are far
        // apart along the direction unless they lie within a mark's move of the symmetry's
        // fixed set. Ordered by grid cells and then coordinates (the legacy structure), a mirror
        // pair shares its x and y: whenever it straddled a cell face (a symmetry plane at 0 lies
        // on one), the mark's noise decided its order and the marked copy got other patches.
        // The whole sort key (projection or cell, position, index), computed once per vertex as
        // integers in the order of the floats (−0 equals +0): comparisons then touch no other
        // memory and take no float branches. The index makes every key distinct, so an unstable
        // sort gives the one order.
        let (cell, at) = match structure {
            Structure::Current => (0.0, 1),
            Structure::Legacy => (coarse_cell(&raw.positions, &order), 3),
        };
        let mut keyed: Vec<([u64; 6], u32)> = order
            .iter()
            .map(|&i| {
                let p = raw.positions[i as usize];
                let key = match structure {
                    Structure::Current => along(p, NUMBERING_DIRECTION),
                    Structure::Legacy => {
                        let c = p.map(|x| (x / cell).floor());
                        [c[0], c[1], c[2], p[0], p[1], p[2]]
                    }
                };
                (key.map(total_order_key), i)
            })
            .collect();
        keyed.sort_unstable();
        order.clear();
        order.extend(keyed.iter().map(|&(_, i)| i));
        // Equal positions compare by their keys, which lie in sorted order: the positions
        // themselves, in that order, were a cache miss each on a big mesh.
        let same_position = |a: usize, b: usize| keyed[a].0[at..at + 3] == keyed[b].0[at..at + 3];
        let mut raw_to_welded = vec![UNREFERENCED; n];
        let mut positions: Vec<[f64; 3]> = Vec::with_capacity(order.len());
        // Raw vertices that share their position with another: only they need the two-edge
        // test below, so only their rings are collected.
        let mut shared = vec![false; n];
        for j in 1..order.len() {
            if same_position(j - 1, j) {
                shared[order[j - 1] as usize] = true;
                shared[order[j] as usize] = true;
            }
        }
        let near = RawNeighbours::new(raw, &shared);
        let mut start = 0;
        while start < order.len() {
            // The keys hold `x + 0.0` exactly: the position the group welds to.
            let p: [f64; 3] = std::array::from_fn(|k| from_order_key(keyed[start].0[at + k]));
            let mut end = start + 1;
            while end < order.len() && same_position(start, end) {
                end += 1;
            }
            if end == start + 1 {
                raw_to_welded[order[start] as usize] = positions.len() as u32;
                positions.push(p);
                start = end;
                continue;
            }
            // Copies of one vertex (seams, STL facets) are not joined by an edge and meet a
            // common neighbour, if at all, only across a split edge (see `RawNeighbours::close`);
            // vertices that are closer were distinct and only collided (e.g. after quantization):
            // they stay apart, so the connectivity, and with it the patches, survive.
            let mut classes: Vec<Vec<u32>> = Vec::new();
            for &r in &order[start..end] {
                match classes.iter_mut().find(|c| c.iter().all(|&m| !near.close(m, r, structure))) {
                    Some(c) => c.push(r),
                    None => classes.push(vec![r]),
                }
            }
            for class in classes {
                positions.push(p);
                for r in class {
                    raw_to_welded[r as usize] = (positions.len() - 1) as u32;
                }
            }
            start = end;
        }
        // The keys are as large as the raw positions and no longer needed: freed before the
        // faces are built, they do not add to the peak.
        drop(keyed);
        let mut faces: Vec<[u32; 3]> = Vec::with_capacity(raw.triangles.len());
        for t in &raw.triangles {
            let w = [raw_to_welded[t[0] as usize], raw_to_welded[t[1] as usize], raw_to_welded[t[2] as usize]];
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                continue;
            }
            faces.push(canonical_rotation(w));
        }
        let mut triangles = sorted_triangles(positions.len(), faces);
        triangles.dedup();
        let repeated = repeated_faces(&triangles);
        let mut index = 0;
        triangles.retain(|_| {
            index += 1;
            !repeated[index - 1]
        });
        let has_area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            norm(cross(sub(b, a), sub(c, a))) > 0.0
        };
        if !triangles.iter().any(has_area) {
            return Err(MeshmarkError::NoFaces);
        }
        // Vertices only used by degenerate faces stay in `positions` (they have no neighbours);
        // drop them so every welded vertex belongs to a face.
        let mut has_face = vec![false; positions.len()];
        for t in &triangles {
            for &i in t {
                has_face[i as usize] = true;
            }
        }
        if has_face.iter().any(|&h| !h) {
            let mut remap = vec![UNREFERENCED; positions.len()];
            let mut kept = Vec::with_capacity(positions.len());
            for (i, p) in positions.iter().enumerate() {
                if has_face[i] {
                    remap[i] = kept.len() as u32;
                    kept.push(*p);
                }
            }
            for t in &mut triangles {
                *t = [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]];
            }
            for w in &mut raw_to_welded {
                if *w != UNREFERENCED {
                    *w = remap[*w as usize];
                }
            }
            positions = kept;
        }
        Ok(WeldedMesh { positions, triangles, raw_to_welded, reduction: None })
    }

    /// A proxy made by [`reduce`](super::reduce).
    pub(super) fn from_reduction(
        positions: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
        raw_to_welded: Vec<u32>,
        reduction: Reduction,
    ) -> WeldedMesh {
        WeldedMesh { positions, triangles, raw_to_welded, reduction: Some(Box::new(reduction)) }
    }

    /// The grid of a proxy, `None` for a mesh welded whole.
    pub fn reduction(&self) -> Option<&Reduction> {
        self.reduction.as_deref()
    }

    /// Number of welded vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Writes welded positions back to every raw vertex; unreferenced raw vertices keep theirs.
    /// Every duplicate of a seam vertex gets the same new position, so no crack opens. A proxy's
    /// change is carried to every raw vertex by [`Reduction::transfer`].
    pub fn unweld(&self, raw_positions: &[[f64; 3]], welded: &[[f64; 3]]) -> Vec<[f64; 3]> {
        if let Some(r) = &self.reduction {
            let mut out = vec![[0.0; 3]; raw_positions.len()];
            r.transfer_into(raw_positions, &self.positions, welded, &mut out, |p, m| {
                [p[0] + m[0], p[1] + m[1], p[2] + m[2]]
            });
            return out;
        }
        raw_positions
            .iter()
            .zip(&self.raw_to_welded)
            .map(|(p, &w)| if w == UNREFERENCED { *p } else { welded[w as usize] })
            .collect()
    }

    /// Vertex adjacency in compressed rows, each row sorted.
    pub fn adjacency(&self) -> Adjacency {
        Adjacency::from_triangles(self.positions.len(), &self.triangles)
    }

    /// Length of the diagonal of the axis-aligned bounding box.
    pub fn bbox_diagonal(&self) -> f64 {
        bbox_diagonal(&self.positions)
    }

    /// Area-weighted vertex normals (unit length; zero where undefined).
    pub fn vertex_normals(&self) -> Vec<[f64; 3]> {
        vertex_normals(&self.positions, &self.triangles)
    }
}

/// Raw vertex neighbourhoods, built only for vertices that share a position with another: each
/// neighbour with the number of faces using the edge to it.
struct RawNeighbours {
    rows: std::collections::HashMap<u32, Vec<(u32, u32)>>,
}

impl RawNeighbours {
    /// Rings of the raw vertices marked in `shared`.
    fn new(raw: &RawMesh, shared: &[bool]) -> RawNeighbours {
        let mut ends: std::collections::HashMap<u32, Vec<u32>> = std::collections::HashMap::new();
        for t in &raw.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                if shared[a as usize] {
                    ends.entry(a).or_default().push(b);
                }
                if shared[b as usize] {
                    ends.entry(b).or_default().push(a);
                }
            }
        }
        // A face holds an edge once, so a neighbour's repeats count the faces on that edge.
        let rows = ends
            .into_iter()
            .map(|(v, mut r)| {
                r.sort_unstable();
                let mut counted: Vec<(u32, u32)> = Vec::with_capacity(r.len());
                for x in r {
                    match counted.last_mut() {
                        Some((y, n)) if *y == x => *n += 1,
                        _ => counted.push((x, 1)),
                    }
                }
                (v, counted)
            })
            .collect();
        RawNeighbours { rows }
    }

    /// Whether raw vertices `a` and `b`, at one position, are distinct vertices that collided
    /// rather than copies of one: joined by an edge, or with a neighbour in common, under
    /// [`Structure::Current`] only through an edge other than a border on each side. Copies of a
    /// seam vertex that share a neighbour (a seam's end, or a file whose identical copies were
    /// merged, as `gltf-transform weld` does) reach it through one face each, the two sides of
    /// the split edge.
    fn close(&self, a: u32, b: u32, structure: Structure) -> bool {
        let (Some(ra), Some(rb)) = (self.rows.get(&a), self.rows.get(&b)) else {
            return false;
        };
        let find = |r: &[(u32, u32)], x: u32| r.binary_search_by_key(&x, |e| e.0).ok().map(|i| r[i].1);
        if find(ra, b).is_some() {
            return true;
        }
        ra.iter().any(|&(x, na)| find(rb, x).is_some_and(|nb| structure == Structure::Legacy || na != 1 || nb != 1))
    }
}

/// Canonically rotated triangles over `n` vertices in lexicographic order: a counting sort on
/// the first (smallest) index, then a sort of each bucket, whose few faces share that vertex.
/// Linear, where a comparison sort of all faces was the largest part of a big mesh's weld.
/// Takes the faces by value so the unsorted list is freed once grouped.
fn sorted_triangles(n: usize, triangles: Vec<[u32; 3]>) -> Vec<[u32; 3]> {
    let mut out = Vec::new();
    let starts = buckets::group_by_key(&triangles, n, |t| t[0] as usize, &mut out);
    drop(triangles);
    for w in starts.windows(2) {
        if w[1] - w[0] > 1 {
            // As one integer, the rest of a face compares in one step.
            out[w[0]..w[1]].sort_unstable_by_key(|t| u64::from(t[1]) << 32 | u64::from(t[2]));
        }
    }
    out
}

/// Which faces of a sorted, deduplicated canonical list repeat an earlier face's vertex set
/// (the same face listed with the other orientation): all but the first in sorted order. A
/// face's smallest vertex comes first, so equal sets share a run of equal first indices and
/// each run is checked on its own.
fn repeated_faces(triangles: &[[u32; 3]]) -> Vec<bool> {
    let mut repeated = vec![false; triangles.len()];
    let mut sets: Vec<(u64, u32)> = Vec::new();
    let mut start = 0;
    while start < triangles.len() {
        let first = triangles[start][0];
        let end = start + triangles[start..].iter().take_while(|t| t[0] == first).count();
        if end - start > 1 {
            sets.clear();
            sets.extend((start..end).map(|i| {
                let s = sorted3(triangles[i]);
                (u64::from(s[1]) << 32 | u64::from(s[2]), i as u32)
            }));
            sets.sort_unstable();
            for pair in sets.windows(2) {
                if pair[0].0 == pair[1].0 {
                    repeated[pair[1].1 as usize] = true;
                }
            }
        }
        start = end;
    }
    repeated
}

/// Rotates a triangle so its smallest index comes first, keeping orientation.
fn canonical_rotation(t: [u32; 3]) -> [u32; 3] {
    if t[0] <= t[1] && t[0] <= t[2] {
        t
    } else if t[1] <= t[2] {
        [t[1], t[2], t[0]]
    } else {
        [t[2], t[0], t[1]]
    }
}

/// An integer whose order is the order welding sorts one coordinate by: `total_cmp` of
/// `x + 0.0` (so −0 and +0 are one value).
fn total_order_key(x: f64) -> u64 {
    let bits = (x + 0.0).to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// The coordinate `x + 0.0` back from its [`total_order_key`].
fn from_order_key(key: u64) -> f64 {
    f64::from_bits(if key >> 63 == 1 { key & !(1 << 63) } else { !key })
}

/// `t` with its entries in ascending order.
fn sorted3(mut t: [u32; 3]) -> [u32; 3] {
    t.sort_unstable();
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_with_seam() -> RawMesh {
        // Two triangles sharing an edge whose vertices are listed twice (a UV seam).
        RawMesh {
            positions: vec![
                [0., 0., 0.],
                [1., 0., 0.],
                [1., 1., 0.],
                [1., 1., 0.],
                [0., 1., 0.],
                [0., 0., 0.],
                [9., 9., 9.],
            ],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
        }
    }

    #[test]
    fn welds_seams_and_keeps_unreferenced() {
        let raw = quad_with_seam();
        let w = WeldedMesh::weld(&raw).unwrap();
        assert_eq!(w.vertex_count(), 4);
        assert_eq!(w.triangles.len(), 2);
        assert_eq!(w.raw_to_welded[6], UNREFERENCED);
        assert_eq!(w.raw_to_welded[2], w.raw_to_welded[3]);
        let moved: Vec<[f64; 3]> = w.positions.iter().map(|p| [p[0], p[1], p[2] + 0.5]).collect();
        let out = w.unweld(&raw.positions, &moved);
        assert_eq!(out[2], out[3]);
        assert_eq!(out[0], out[5]);
        assert_eq!(out[6], [9., 9., 9.]);
    }

    #[test]
    fn drops_degenerate_and_duplicate_faces() {
        let mut raw = quad_with_seam();
        raw.triangles.push([0, 1, 1]);
        raw.triangles.push([1, 2, 0]);
        raw.triangles.push([2, 1, 0]);
        let w = WeldedMesh::weld(&raw).unwrap();
        assert_eq!(w.triangles.len(), 2);
    }

    #[test]
    fn rejects_bad_input() {
        let mut raw = quad_with_seam();
        raw.triangles.push([0, 1, 99]);
        assert!(matches!(WeldedMesh::weld(&raw), Err(MeshmarkError::IndexOutOfRange { .. })));
        let mut raw = quad_with_seam();
        raw.positions[1][0] = f64::NAN;
        assert!(matches!(WeldedMesh::weld(&raw), Err(MeshmarkError::NonFinite { vertex: 1 })));
        let raw = RawMesh { positions: vec![[0.; 3]; 3], triangles: vec![[0, 1, 2]] };
        assert_eq!(WeldedMesh::weld(&raw).unwrap_err(), MeshmarkError::NoFaces);
    }

    #[test]
    fn collided_neighbours_stay_apart() {
        // A strip of four triangles whose middle edge collapsed to a point (as quantization does):
        // the two vertices are neighbours, so they are not one vertex, and no face is lost.
        let raw = RawMesh {
            positions: vec![[0., 0., 0.], [1., 0., 0.], [1., 0., 0.], [2., 0., 0.], [1., 1., 0.], [1., -1., 0.]],
            triangles: vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [0, 5, 1], [1, 5, 2], [2, 5, 3]],
        };
        let w = WeldedMesh::weld(&raw).unwrap();
        assert_eq!(w.vertex_count(), 6);
        assert_eq!(w.triangles.len(), 6);
    }

    #[test]
    fn copies_meeting_at_a_seams_end_weld() {
        // A seam that ends inside the surface: its point at (1, 0) is listed twice (1 above, 2
        // below), and both copies reach the seam's unsplit end (0) and far point (3) through one
        // face each. They are one vertex; left apart (the legacy structure), a mark opens a
        // crack between them.
        let raw = RawMesh {
            positions: vec![[0., 0., 0.], [1., 0., 0.], [1., 0., 0.], [2., 0., 0.], [0.5, 1., 0.], [0.5, -1., 0.]],
            triangles: vec![[0, 1, 4], [1, 3, 4], [0, 5, 2], [2, 5, 3]],
        };
        let w = WeldedMesh::weld(&raw).unwrap();
        assert_eq!(w.vertex_count(), 5);
        assert_eq!(w.raw_to_welded[1], w.raw_to_welded[2]);
        assert_eq!(w.triangles.len(), 4);
        let legacy = WeldedMesh::weld_as(&raw, Structure::Legacy).unwrap();
        assert_eq!(legacy.vertex_count(), 6);
    }

    #[test]
    fn collided_vertices_around_a_common_neighbour_stay_apart() {
        // A closed fan around vertex 0 whose ring vertices 1 and 3 collided: they reach 0
        // through edges of two faces each, so they are distinct vertices under both structures.
        let ring = [[1., 0., 0.], [0.5, 0.8, 0.], [1., 0., 0.], [-1., 0., 0.], [-0.5, -0.8, 0.], [0.5, -0.8, 0.]];
        let mut positions = vec![[0., 0., 0.]];
        positions.extend(ring);
        let triangles: Vec<[u32; 3]> = (0..6u32).map(|i| [0, 1 + i, 1 + (i + 1) % 6]).collect();
        let raw = RawMesh { positions, triangles };
        for s in [Structure::Current, Structure::Legacy] {
            assert_eq!(WeldedMesh::weld_as(&raw, s).unwrap().vertex_count(), 7);
        }
    }

    #[test]
    fn a_mirror_pair_on_a_cell_face_keeps_its_order_under_small_moves() {
        // Two vertices mirrored in z whose x lies on a face of the legacy grid (x = 0): a mark's
        // noise moving them to either side of it reordered them under the legacy structure,
        // never along the numbering direction.
        let welded = |e: f64, s: Structure| {
            let raw = RawMesh {
                positions: vec![[-e, 0.3, -0.2], [e, 0.3, 0.2], [0.5, 1.0, 0.0]],
                triangles: vec![[0, 1, 2]],
            };
            WeldedMesh::weld_as(&raw, s).unwrap().raw_to_welded
        };
        assert_eq!(welded(1e-6, Structure::Current), welded(-1e-6, Structure::Current));
        assert_ne!(welded(1e-6, Structure::Legacy), welded(-1e-6, Structure::Legacy));
    }

    #[test]
    fn welding_is_independent_of_vertex_order() {
        let raw = quad_with_seam();
        let perm = [4u32, 6, 0, 2, 5, 1, 3];
        let mut positions = vec![[0.0; 3]; 7];
        for (old, &new) in perm.iter().enumerate() {
            positions[new as usize] = raw.positions[old];
        }
        let triangles = raw.triangles.iter().map(|t| t.map(|i| perm[i as usize])).collect();
        let a = WeldedMesh::weld(&raw).unwrap();
        let b = WeldedMesh::weld(&RawMesh { positions, triangles }).unwrap();
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.triangles, b.triangles);
    }

    #[test]
    fn integer_sort_keys_keep_the_comparison_order() {
        let xs = [-1e300, -2.5, -1e-310, -0.0, 0.0, 1e-310, 3.0, 1e300, f64::INFINITY, f64::NEG_INFINITY];
        for &a in &xs {
            for &b in &xs {
                let by_float = (a + 0.0).total_cmp(&(b + 0.0));
                assert_eq!(total_order_key(a).cmp(&total_order_key(b)), by_float, "{a} vs {b}");
            }
            assert_eq!(from_order_key(total_order_key(a)).to_bits(), (a + 0.0).to_bits(), "{a}");
        }
    }

    #[test]
    fn faces_sort_and_repeats_match_a_plain_sort() {
        // Faces over few vertices, so that shared first vertices, duplicates and both
        // orientations of one set all occur.
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as u32 % 9
        };
        let faces: Vec<[u32; 3]> = (0..400).map(|_| canonical_rotation([next(), next(), next()])).collect();
        let mut expected = faces.clone();
        expected.sort_unstable();
        let sorted = sorted_triangles(9, faces.clone());
        assert_eq!(sorted, expected);
        let mut unique = sorted;
        unique.dedup();
        let repeated = repeated_faces(&unique);
        for (i, t) in unique.iter().enumerate() {
            let earlier = unique[..i].iter().any(|u| sorted3(*u) == sorted3(*t));
            assert_eq!(repeated[i], earlier, "{t:?}");
        }
        assert!(repeated.iter().any(|&r| r), "the input has faces of both orientations");
    }
}
