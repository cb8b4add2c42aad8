//! Partition of a welded mesh into connected, balanced patches of about a target size, decided
//! from connectivity alone: vertices are ranked by colour refinement (Weisfeiler–Lehman) of the
//! vertex graph ([`structural_rank`]), and seeds, growth and ties use hop distances and those
//! ranks. So a renumbered copy, or one whose positions were moved (marked, noisy, smoothed,
//! quantized, rotated), gets exactly the same patches.
//!
//! The steps run on renumberings of the graph that keep neighbours near each other in memory
//! (`numbering`); every decision is by hop distance and rank, never by number.

mod colours;
mod growth;
mod numbering;
mod rotated;

use crate::mesh::Adjacency;
use colours::{ranks, refined_colours};
use growth::{centres, farthest_point_seeds, grow, Scratch};
use numbering::{breadth_first, patch_major};
use std::cmp::Reverse;

pub use colours::structural_rank;
pub use rotated::{Ties, ROTATED_DIRECTIONS};

/// Patches of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    /// Patch of each vertex.
    pub labels: Vec<u32>,
    /// Vertices of each patch, ascending.
    pub patches: Vec<Vec<u32>>,
}

const LLOYD_ROUNDS: usize = 6;

/// Splits the mesh into connected patches of about `target` vertices: each connected component
/// gets `max(1, round(n / target))` patches.
pub fn partition(adj: &Adjacency, target: usize) -> Partition {
    let (old_of, local) = breadth_first(adj);
    let rank = ranks(&to_old_numbers(&old_of, &refined_colours(&local)), None);
    partition_ranked(old_of, local, target, &rank)
}

/// The colours colour refinement settles on, per vertex: the part of every vertex's rank that
/// depends on the graph alone. Vertices that share a colour are ordered by their numbers.
pub fn structural_colours(adj: &Adjacency) -> Vec<u64> {
    let (old_of, local) = breadth_first(adj);
    to_old_numbers(&old_of, &refined_colours(&local))
}

/// The patches [`partition`] would give if the vertices were numbered `number` (a permutation),
/// from the graph's [`structural_colours`]: the number only breaks ties between vertices of one
/// colour, where a symmetry of the graph exchanges them (identical parts, mirror halves), and
/// the welded numbering, which follows the positions, decides which of them comes first.
pub fn partition_numbered(adj: &Adjacency, target: usize, colours: &[u64], number: &[u32]) -> Partition {
    let (old_of, local) = breadth_first(adj);
    partition_ranked(old_of, local, target, &ranks(colours, Some(number)))
}

/// The partition from each vertex's rank (distinct, indexed by the graph's own numbers), run on
/// its breadth-first renumbering `local` (`old_of[new]`, from [`breadth_first`]).
fn partition_ranked(old_of: Vec<u32>, local: Adjacency, target: usize, rank_of_old: &[u32]) -> Partition {
    let n = local.len();
    let target = target.max(1);
    // Everything below runs on a breadth-first renumbering, where a vertex's neighbours sit
    // near it in memory: on a mesh whose numbering scatters neighbours (a subdivided one numbers
    // edge midpoints after the old vertices) the passes were bound by cache misses. Every
    // decision is by hop distance and rank, never by number, so the patches are the same.
    let rank: Vec<u32> = old_of.iter().map(|&old| rank_of_old[old as usize]).collect();
    let mut comps = components(&local);
    // Components in an order fixed by structure: larger first, then by their best-ranked vertex.
    comps.sort_by_key(|c| (Reverse(c.len()), c.iter().map(|&v| rank[v as usize]).min()));
    let mut labels = vec![u32::MAX; n];
    let mut scratch = Scratch::new(&local, &rank);
    let mut groups = Vec::with_capacity(comps.len());
    let mut next_label = 0u32;
    for comp in &comps {
        let k = ((comp.len() as f64 / target as f64).round() as usize).clamp(1, comp.len());
        let seeds = farthest_point_seeds(&local, comp, k, &rank, &mut scratch);
        grow(&local, comp, &seeds, &mut labels, next_label, &mut scratch);
        groups.push((next_label, seeds));
        next_label += k as u32;
    }
    // The Lloyd rounds run on a second renumbering, patch by patch: growing takes one vertex
    // from each patch in turn, and in breadth-first order a patch's frontier is spread over the
    // whole of memory, so on a large mesh nearly every vertex it touched was a cache miss.
    let seeds: Vec<u32> = groups.iter().flat_map(|(_, s)| s.iter().copied()).collect();
    let (local_of, new_of, graph) = patch_major(&local, &labels, &seeds);
    drop(local);
    let rank: Vec<u32> = local_of.iter().map(|&v| rank[v as usize]).collect();
    let mut labels: Vec<u32> = local_of.iter().map(|&v| labels[v as usize]).collect();
    let mut scratch = Scratch::new(&graph, &rank);
    // Each component's patches are consecutive labels, so its vertices are one run.
    let mut start = 0usize;
    for ((base, seeds), comp) in groups.iter().zip(&comps) {
        let members: Vec<u32> = (start as u32..(start + comp.len()) as u32).collect();
        start += comp.len();
        let mut seeds: Vec<u32> = seeds.iter().map(|&s| new_of[s as usize]).collect();
        for _ in 0..LLOYD_ROUNDS {
            let moved = centres(&graph, &members, &seeds, &rank, &labels, *base, &mut scratch);
            if moved == seeds {
                break;
            }
            seeds = moved;
            grow(&graph, &members, &seeds, &mut labels, *base, &mut scratch);
        }
    }
    let old_of: Vec<u32> = local_of.iter().map(|&v| old_of[v as usize]).collect();
    let labels = to_old_numbers(&old_of, &labels);
    let mut patches = vec![Vec::new(); next_label as usize];
    for (v, &l) in labels.iter().enumerate() {
        patches[l as usize].push(v as u32);
    }
    Partition { labels, patches }
}

/// Per-vertex `values` of the renumbered graph, indexed by the original numbers instead.
fn to_old_numbers<T: Copy + Default>(old_of: &[u32], values: &[T]) -> Vec<T> {
    let mut out = vec![T::default(); values.len()];
    for (&old, &v) in old_of.iter().zip(values) {
        out[old as usize] = v;
    }
    out
}

/// Connected components, each sorted, in order of their smallest vertex.
pub fn components(adj: &Adjacency) -> Vec<Vec<u32>> {
    let n = adj.len();
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for s in 0..n {
        if seen[s] {
            continue;
        }
        seen[s] = true;
        stack.push(s as u32);
        let mut comp = Vec::new();
        while let Some(v) = stack.pop() {
            comp.push(v);
            for &u in adj.row(v as usize) {
                if !seen[u as usize] {
                    seen[u as usize] = true;
                    stack.push(u);
                }
            }
        }
        comp.sort_unstable();
        out.push(comp);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;
    use crate::mesh::{RawMesh, WeldedMesh};

    /// A `w × h` grid of squares split into triangles, with a little relief.
    fn grid(w: usize, h: usize) -> RawMesh {
        let mut g = RawMesh::grid(w, h);
        for p in &mut g.positions {
            p[2] = 0.05 * (p[0] * 0.7).sin() * (p[1] * 0.3).cos();
        }
        g
    }

    fn assert_connected(adj: &Adjacency, patch: &[u32]) {
        let set: std::collections::HashSet<u32> = patch.iter().copied().collect();
        let mut seen = std::collections::HashSet::from([patch[0]]);
        let mut stack = vec![patch[0]];
        while let Some(v) = stack.pop() {
            for &u in adj.row(v as usize) {
                if set.contains(&u) && seen.insert(u) {
                    stack.push(u);
                }
            }
        }
        assert_eq!(seen.len(), patch.len(), "patch is not connected");
    }

    #[test]
    fn patches_are_connected_balanced_and_cover_everything() {
        for m in [WeldedMesh::weld(&grid(60, 40)).unwrap(), fixture("cow.obj"), fixture("fandisk.obj")] {
            let adj = m.adjacency();
            let p = partition(&adj, 500);
            assert_eq!(p.patches.len(), ((m.vertex_count() as f64) / 500.0).round() as usize);
            assert_eq!(p.patches.iter().map(|x| x.len()).sum::<usize>(), m.vertex_count());
            let mean = m.vertex_count() as f64 / p.patches.len() as f64;
            for patch in &p.patches {
                assert_connected(&adj, patch);
                assert!(
                    (patch.len() as f64) > 0.5 * mean && (patch.len() as f64) < 1.5 * mean,
                    "unbalanced: {} vs mean {mean}",
                    patch.len()
                );
            }
        }
    }

    #[test]
    fn renumbering_and_moving_vertices_give_the_same_patches() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let raw = crate::io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let n = raw.positions.len();
        // A fixed scramble of vertex numbers, and a rotation plus wobble that reorders the welded
        // (position-sorted) numbering completely.
        let perm: Vec<u32> = (0..n as u32).map(|i| ((i as u64 * 7919 + 13) % n as u64) as u32).collect();
        let mut positions = vec![[0.0; 3]; n];
        for (old, &new) in perm.iter().enumerate() {
            let p = raw.positions[old];
            positions[new as usize] = [p[1] * 0.9 + 0.001 * (old as f64).sin(), -p[0], p[2] + 3.0];
        }
        let triangles = raw.triangles.iter().map(|t| t.map(|i| perm[i as usize])).collect();
        let a = WeldedMesh::weld(&raw).unwrap();
        let b = WeldedMesh::weld(&RawMesh { positions, triangles }).unwrap();
        let pa = partition(&a.adjacency(), 500);
        let pb = partition(&b.adjacency(), 500);
        let mut a_to_b = vec![0u32; a.vertex_count()];
        for old in 0..n {
            if a.raw_to_welded[old] != crate::mesh::UNREFERENCED {
                a_to_b[a.raw_to_welded[old] as usize] = b.raw_to_welded[perm[old] as usize];
            }
        }
        for (v, &w) in a_to_b.iter().enumerate() {
            assert_eq!(pa.labels[v], pb.labels[w as usize], "vertex {v} changed patch");
        }
    }
}
