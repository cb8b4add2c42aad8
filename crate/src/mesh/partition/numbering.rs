//! Renumberings of the vertex graph that put neighbours near each other in memory: breadth-first
//! over the whole graph, and patch by patch from each patch's seed. On a mesh whose numbering
//! scatters neighbours (a subdivided one numbers edge midpoints after the old vertices) the
//! partition's passes were bound by cache misses.

use crate::mesh::Adjacency;

/// A breadth-first numbering of the graph (components in order of their smallest vertex) as
/// `old_of[new]`, and the graph renumbered by it, rows sorted.
pub(super) fn breadth_first(adj: &Adjacency) -> (Vec<u32>, Adjacency) {
    let n = adj.len();
    let mut new_of = vec![u32::MAX; n];
    let mut old_of: Vec<u32> = Vec::with_capacity(n);
    for s in 0..n {
        if new_of[s] != u32::MAX {
            continue;
        }
        new_of[s] = old_of.len() as u32;
        old_of.push(s as u32);
        let mut head = old_of.len() - 1;
        while head < old_of.len() {
            let v = old_of[head] as usize;
            head += 1;
            for &u in adj.row(v) {
                if new_of[u as usize] == u32::MAX {
                    new_of[u as usize] = old_of.len() as u32;
                    old_of.push(u);
                }
            }
        }
    }
    let graph = renumbered(adj, &old_of, &new_of);
    (old_of, graph)
}

/// A numbering patch by patch, in label order, each patch breadth-first from its seed (`seeds`
/// indexed by label), as `old_of[new]` and its inverse `new_of[old]`, and the graph renumbered
/// by it. Patches are connected, so each search reaches its whole patch.
pub(super) fn patch_major(adj: &Adjacency, labels: &[u32], seeds: &[u32]) -> (Vec<u32>, Vec<u32>, Adjacency) {
    let n = adj.len();
    let mut new_of = vec![u32::MAX; n];
    let mut old_of: Vec<u32> = Vec::with_capacity(n);
    for (label, &s) in seeds.iter().enumerate() {
        let mut head = old_of.len();
        new_of[s as usize] = old_of.len() as u32;
        old_of.push(s);
        while head < old_of.len() {
            let v = old_of[head] as usize;
            head += 1;
            for &u in adj.row(v) {
                if new_of[u as usize] == u32::MAX && labels[u as usize] == label as u32 {
                    new_of[u as usize] = old_of.len() as u32;
                    old_of.push(u);
                }
            }
        }
    }
    // Growing keeps patches connected, so nothing is left; were a patch ever split, its other
    // pieces would still get numbers, and the numbering stays a permutation.
    for (v, new) in new_of.iter_mut().enumerate() {
        if *new == u32::MAX {
            *new = old_of.len() as u32;
            old_of.push(v as u32);
        }
    }
    let graph = renumbered(adj, &old_of, &new_of);
    (old_of, new_of, graph)
}

/// `adj` with vertex `old_of[new]` numbered `new` (`new_of` is the inverse), rows sorted.
fn renumbered(adj: &Adjacency, old_of: &[u32], new_of: &[u32]) -> Adjacency {
    let mut offsets = Vec::with_capacity(old_of.len() + 1);
    let mut neighbors = Vec::with_capacity(adj.neighbors.len());
    offsets.push(0);
    for &old in old_of {
        let from = neighbors.len();
        neighbors.extend(adj.row(old as usize).iter().map(|&u| new_of[u as usize]));
        neighbors[from..].sort_unstable();
        offsets.push(neighbors.len());
    }
    Adjacency { offsets, neighbors }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;
    use crate::mesh::partition::partition;

    #[test]
    fn patch_major_numbers_each_patch_as_one_run() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 500);
        let seeds: Vec<u32> = p.patches.iter().map(|patch| patch[patch.len() / 2]).collect();
        let (old_of, new_of, graph) = patch_major(&adj, &p.labels, &seeds);
        let mut start = 0;
        for (label, patch) in p.patches.iter().enumerate() {
            let run = &old_of[start..start + patch.len()];
            assert!(run.iter().all(|&v| p.labels[v as usize] == label as u32), "patch {label} is not one run");
            assert_eq!(run[0], seeds[label], "a run starts at its seed");
            start += patch.len();
        }
        for (new, &old) in old_of.iter().enumerate() {
            assert_eq!(new_of[old as usize], new as u32, "new_of inverts old_of");
        }
        for (new, &old) in old_of.iter().enumerate() {
            let mut row: Vec<u32> = adj.row(old as usize).iter().map(|&u| new_of[u as usize]).collect();
            row.sort_unstable();
            assert_eq!(graph.row(new), &row[..]);
        }
        // Labels that split a patch in two (not something growing makes) still number everything.
        let inner = *p.patches[1]
            .iter()
            .find(|&&v| v != seeds[1] && adj.row(v as usize).iter().all(|&u| p.labels[u as usize] == 1))
            .unwrap();
        let mut split = p.labels.clone();
        split[inner as usize] = 0;
        let (old_of, _, _) = patch_major(&adj, &split, &seeds);
        assert_eq!(*old_of.last().unwrap(), inner, "the piece no search reaches comes last");
        let mut seen = old_of.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(i, &v)| v == i as u32), "not a permutation");
    }
}
