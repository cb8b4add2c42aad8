//! The proxy of a mesh too big to decompose whole (a 10 M-vertex scan): its vertices clustered on
//! a uniform grid (`grid`), one proxy vertex per cell at their mean, and the triangles whose
//! corners fall in three distinct cells; and the choice between welding a mesh and reducing it.

use super::grid::{cell_of, coords_of, key_of, slot, triangle_area, CellHasher, CellKey, CellMap, CellSet, Reduction};
use super::raw::RawMesh;
use super::weld::{Structure, WeldedMesh, UNREFERENCED};
use crate::error::{MeshmarkError, Result};
use crate::numeric::vec3::{norm, sub};
use std::hash::Hasher;

/// Welded vertex count above which the robust scheme works on a proxy: the largest mesh it
/// decomposes whole, which in WebAssembly (4 GB) is about 1.5 M vertices at 2 KB each.
pub const REDUCE_ABOVE: usize = 1_500_000;

/// Proxy vertices aimed at. The robust layer lives in the 40 lowest harmonics of 500-vertex
/// patches, so 1,000 patches give it about 40,000 carriers for its 210 coded bits; a proxy this
/// size is marked in seconds and holds well under the memory of the full mesh's arrays.
pub const PROXY_VERTICES: usize = 500_000;

/// A raw vertex count beyond which a mesh is always reduced, without welding it to find out:
/// no file repeats each position more than about six times (an STL soup), so past this many the
/// welded mesh is too big as well, and welding would take more memory than the reduction.
const WELD_AT_MOST: usize = 6 * REDUCE_ABOVE;

/// The welded mesh a computation runs on: the mesh itself when it has at most [`REDUCE_ABOVE`]
/// welded vertices, else its proxy of about [`PROXY_VERTICES`] (see [`WeldedMesh::reduction`]).
pub fn weld_or_reduce(raw: &RawMesh) -> Result<WeldedMesh> {
    weld_or_reduce_as(raw, Structure::Current)
}

/// [`weld_or_reduce`] with the given structure; a proxy is the same under every structure (its
/// cells are numbered by their grid coordinates).
pub fn weld_or_reduce_as(raw: &RawMesh, structure: Structure) -> Result<WeldedMesh> {
    raw.validate()?;
    let referenced = referenced(raw);
    let count = referenced.iter().filter(|&&u| u).count();
    if count <= REDUCE_ABOVE || (count <= WELD_AT_MOST && distinct_positions(raw, &referenced) <= REDUCE_ABOVE) {
        let welded = WeldedMesh::weld_as(raw, structure)?;
        if welded.vertex_count() <= REDUCE_ABOVE {
            return Ok(welded);
        }
    }
    reduce(raw, PROXY_VERTICES)
}

fn referenced(raw: &RawMesh) -> Vec<bool> {
    let mut used = vec![false; raw.positions.len()];
    for t in &raw.triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    used
}

/// Distinct referenced positions, counted by their bits (−0 taken as +0), without the
/// memory a weld takes.
fn distinct_positions(raw: &RawMesh, used: &[bool]) -> usize {
    let mut bits: Vec<u64> = raw
        .positions
        .iter()
        .zip(used)
        .filter(|(_, &u)| u)
        .map(|(p, _)| {
            let mut h = CellHasher::default();
            for x in p {
                h.write_u64((x + 0.0).to_bits());
            }
            h.finish()
        })
        .collect();
    bits.sort_unstable();
    bits.dedup();
    bits.len()
}

/// Clusters the referenced vertices of `raw` on a grid sized for about `target` occupied cells
/// and returns the proxy as a welded mesh whose [`WeldedMesh::reduction`] holds the grid.
///
/// The proxy depends on the positions and triangles as sets, not on their order: cells are
/// numbered by key and triangles canonical and sorted. Fails with [`MeshmarkError::NoFaces`]
/// when no triangle spans three cells.
pub fn reduce(raw: &RawMesh, target: usize) -> Result<WeldedMesh> {
    raw.validate()?;
    let used = referenced(raw);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (p, _) in raw.positions.iter().zip(&used).filter(|(_, &u)| u) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let area: f64 = raw.triangles.iter().map(|&t| triangle_area(&raw.positions, t)).sum();
    let diagonal = norm(sub(hi, lo));
    if !(area > 0.0 && diagonal > 0.0) {
        return Err(MeshmarkError::NoFaces);
    }
    // A surface crosses about 1.5 cells per cell of its own area; one count corrects the guess.
    let occupied = |cell: f64| {
        let mut set = CellSet::default();
        for (p, _) in raw.positions.iter().zip(&used).filter(|(_, &u)| u) {
            if let Some(c) = cell_of(lo, cell, *p) {
                set.insert(key_of(c));
            }
        }
        set.len().max(1)
    };
    let guess = (1.5 * area / target.max(1) as f64).sqrt();
    let cell = (guess * (occupied(guess) as f64 / target.max(1) as f64).sqrt()).max(diagonal / (1u64 << 19) as f64);

    // Cells numbered by key.
    let mut first: CellMap<u32> = CellMap::default();
    let mut raw_cell = vec![u32::MAX; raw.positions.len()];
    let mut keys: Vec<CellKey> = Vec::new();
    for (i, p) in raw.positions.iter().enumerate() {
        if !used[i] {
            continue;
        }
        let key = key_of(cell_of(lo, cell, *p).expect("the box lies inside the keys' range"));
        let next = keys.len() as u32;
        let c = *first.entry(key).or_insert(next);
        if c == next {
            keys.push(key);
        }
        raw_cell[i] = c;
    }
    let mut order: Vec<u32> = (0..keys.len() as u32).collect();
    order.sort_unstable_by_key(|&c| keys[c as usize]);
    let mut renumber = vec![0u32; keys.len()];
    for (new, &old) in order.iter().enumerate() {
        renumber[old as usize] = new as u32;
    }
    keys.sort_unstable();
    for c in raw_cell.iter_mut().filter(|c| **c != u32::MAX) {
        *c = renumber[*c as usize];
    }
    drop(first);

    // Triangles between three distinct cells, canonical (smallest first, orientation kept),
    // sorted; of two with the same corners the one sorted first stays.
    let mut triangles: Vec<[u32; 3]> = raw
        .triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| raw_cell[i as usize]);
            if a == b || b == c || a == c {
                return None;
            }
            let m = a.min(b).min(c);
            Some(if m == a {
                [a, b, c]
            } else if m == b {
                [b, c, a]
            } else {
                [c, a, b]
            })
        })
        .collect();
    triangles.sort_unstable_by_key(|t| {
        let mut s = *t;
        s.sort_unstable();
        (s, *t)
    });
    triangles.dedup_by(|b, a| {
        let (mut x, mut y) = (*a, *b);
        x.sort_unstable();
        y.sort_unstable();
        x == y
    });
    if triangles.is_empty() {
        return Err(MeshmarkError::NoFaces);
    }

    // Proxy vertices: the cells some kept triangle uses, at the mean of their vertices.
    let mut cell_vertex = vec![UNREFERENCED; keys.len()];
    for t in &triangles {
        for &c in t {
            cell_vertex[c as usize] = 0;
        }
    }
    let mut next = 0u32;
    for v in cell_vertex.iter_mut().filter(|v| **v == 0) {
        *v = next;
        next += 1;
    }
    let proxy_count = next as usize;
    let mut sums = vec![[0.0f64; 3]; proxy_count];
    let mut counts = vec![0u32; proxy_count];
    for (p, &c) in raw.positions.iter().zip(&raw_cell) {
        if c == u32::MAX || cell_vertex[c as usize] == UNREFERENCED {
            continue;
        }
        let v = cell_vertex[c as usize] as usize;
        for k in 0..3 {
            sums[v][k] += p[k];
        }
        counts[v] += 1;
    }
    let positions: Vec<[f64; 3]> = sums.iter().zip(&counts).map(|(s, &n)| s.map(|x| x / f64::from(n.max(1)))).collect();
    for t in triangles.iter_mut() {
        *t = t.map(|c| cell_vertex[c as usize]);
    }

    let index: CellMap<u32> = keys.iter().enumerate().map(|(c, &k)| (k, c as u32)).collect();
    let neighbours: Vec<[u32; 27]> = keys
        .iter()
        .map(|&key| {
            let [x, y, z] = coords_of(key);
            let mut row = [u32::MAX; 27];
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(&c) = index.get(&key_of([x + dx, y + dy, z + dz])) {
                            row[slot(dx, dy, dz)] = c;
                        }
                    }
                }
            }
            row
        })
        .collect();
    let raw_to_welded =
        raw_cell.iter().map(|&c| if c == u32::MAX { UNREFERENCED } else { cell_vertex[c as usize] }).collect();
    let raw_vertices = used.iter().filter(|&&u| u).count();
    let reduction =
        Reduction { origin: lo, cell, keys, neighbours, cell_vertex, counts, raw_cell, raw_vertices, raw_area: area };
    Ok(WeldedMesh::from_reduction(positions, triangles, raw_to_welded, reduction))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;

    fn raw_of(w: &WeldedMesh) -> RawMesh {
        RawMesh { positions: w.positions.clone(), triangles: w.triangles.clone() }
    }

    #[test]
    fn a_proxy_has_about_the_cells_asked_for_and_keeps_the_shape() {
        let bunny = fixture("stanford-bunny.obj");
        let proxy = reduce(&raw_of(&bunny), 5_000).unwrap();
        let n = proxy.vertex_count();
        assert!((3_500..=6_500).contains(&n), "{n} proxy vertices");
        let d = bunny.bbox_diagonal();
        assert!((proxy.bbox_diagonal() - d).abs() < 0.02 * d);
        assert!(proxy.triangles.len() > n, "{} triangles", proxy.triangles.len());
    }

    #[test]
    fn the_proxy_does_not_depend_on_vertex_or_triangle_order() {
        let cow = raw_of(&fixture("cow.obj"));
        let n = cow.positions.len();
        let perm: Vec<u32> = (0..n as u32).map(|i| (i * 7919 + 13) % n as u32).collect();
        assert_ne!(n % 7919, 0, "7919 is prime, so i ↦ 7919 i + 13 permutes 0..n");
        let mut positions = vec![[0.0; 3]; n];
        for (old, &new) in perm.iter().enumerate() {
            positions[new as usize] = cow.positions[old];
        }
        let mut triangles: Vec<[u32; 3]> = cow.triangles.iter().map(|t| t.map(|i| perm[i as usize])).collect();
        triangles.reverse();
        let a = reduce(&cow, 600).unwrap();
        let b = reduce(&RawMesh { positions, triangles }, 600).unwrap();
        assert_eq!(a.positions.len(), b.positions.len());
        assert_eq!(a.triangles, b.triangles);
        for (p, q) in a.positions.iter().zip(&b.positions) {
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn a_smooth_change_of_the_proxy_comes_back_smooth_on_every_vertex() {
        let bunny = raw_of(&fixture("stanford-bunny.obj"));
        let proxy = reduce(&bunny, 3_000).unwrap();
        let r = proxy.reduction().unwrap();
        // A change linear in position is reproduced exactly where all eight centres exist.
        let field = |p: [f64; 3]| [1e-3 * p[1], -2e-3 * p[0], 5e-4 * (p[0] + p[2])];
        let after: Vec<[f64; 3]> = proxy
            .positions
            .iter()
            .map(|&p| {
                let f = field(p);
                [p[0] + f[0], p[1] + f[1], p[2] + f[2]]
            })
            .collect();
        let moves = r.transfer(&bunny.positions, &proxy.positions, &after);
        let scale = 2e-3 * proxy.bbox_diagonal();
        let mut worst: f64 = 0.0;
        for (p, m) in bunny.positions.iter().zip(&moves) {
            let f = field(*p);
            worst = worst.max(norm(sub(*m, f)));
        }
        // Cell means and missing centres blur it by at most about a cell's worth of the field.
        assert!(worst < 0.05 * scale + 2e-3 * 2.0 * r.cell_size(), "{worst} vs field scale {scale}");
    }

    #[test]
    fn the_full_mesh_seen_through_its_own_grid_is_the_proxy() {
        let bunny = raw_of(&fixture("stanford-bunny.obj"));
        let proxy = reduce(&bunny, 3_000).unwrap();
        let r = proxy.reduction().unwrap();
        let (means, found) = r.cell_means(&proxy.positions, &bunny.positions, &bunny.triangles, |p| p);
        assert!(found.iter().all(|&f| f));
        for (m, p) in means.iter().zip(&proxy.positions) {
            assert!(norm(sub(*m, *p)) < 1e-12);
        }
        // Half the mesh: the other half's cells are not found.
        let mut xs: Vec<f64> = bunny.positions.iter().map(|p| p[0]).collect();
        xs.sort_by(f64::total_cmp);
        let middle = xs[xs.len() / 2];
        let half: Vec<[u32; 3]> = bunny
            .triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| bunny.positions[i as usize][0] < middle))
            .collect();
        let (_, found) = r.cell_means(&proxy.positions, &bunny.positions, &half, |p| p);
        let share = found.iter().filter(|&&f| f).count() as f64 / found.len() as f64;
        assert!((0.35..0.65).contains(&share), "{share}");
    }

    #[test]
    fn only_big_meshes_are_reduced() {
        let bunny = raw_of(&fixture("stanford-bunny.obj"));
        let w = weld_or_reduce(&bunny).unwrap();
        assert!(w.reduction().is_none());
        assert_eq!(w.vertex_count(), fixture("stanford-bunny.obj").vertex_count());
    }
}
