//! The patch orders a rotated copy of a mesh can have. Where a symmetry of the graph leaves
//! vertices of one colour (identical parts, mirror halves), the welded numbering orders them by
//! their positions along a fixed direction, so a copy rotated before it was welded has the same
//! patches in another order; this module finds the orders it can have.

use super::{partition_numbered, structural_colours, Partition};
use crate::mesh::{numbering_along, Adjacency, NUMBERING_DIRECTION};
use std::collections::HashMap;

/// Directions tried for where a rotation took the numbering direction, at most: points of a
/// Fibonacci lattice on the sphere, about 13° apart.
pub const ROTATED_DIRECTIONS: usize = 256;

/// The work the search may take, in vertices partitioned: 256 directions up to 10,000 vertices,
/// fewer above, so that a read's time stays bounded (a partition costs about 2 ms per 10,000
/// vertices, native).
const ROTATED_WORK: usize = ROTATED_DIRECTIONS * 10_000;

/// Fewest directions worth a search; larger meshes are not searched (above 160,000 vertices).
const FEWEST_DIRECTIONS: usize = 16;

/// The directions searched on a mesh of `n` vertices (0: none).
fn directions_for(n: usize) -> usize {
    let d = (ROTATED_WORK / n.max(1)).min(ROTATED_DIRECTIONS);
    if d < FEWEST_DIRECTIONS {
        0
    } else {
        d
    }
}

/// A graph whose colour refinement leaves some vertices tied, with its colours: the meshes whose
/// patch order can depend on their pose.
pub struct Ties<'a> {
    adj: &'a Adjacency,
    colours: Vec<u64>,
}

impl<'a> Ties<'a> {
    /// The ties of `adj`, or `None` when colour refinement tells every vertex apart (then the
    /// numbering decides nothing and every pose has the same patches in the same order) or
    /// when the mesh is too large to search (see [`ROTATED_DIRECTIONS`]).
    pub fn of(adj: &'a Adjacency) -> Option<Ties<'a>> {
        if directions_for(adj.len()) == 0 {
            return None;
        }
        let colours = structural_colours(adj);
        let mut sorted = colours.clone();
        sorted.sort_unstable();
        sorted.windows(2).any(|w| w[0] == w[1]).then_some(Ties { adj, colours })
    }

    /// The orders, other than its own, in which a rotated copy of the mesh was given the patches
    /// of `partition` (made at patch size `target`, the welded mesh numbered by its `positions`):
    /// `order[j]` is the patch of this mesh that the copy numbered `j`. Each of up to
    /// [`ROTATED_DIRECTIONS`] directions (fewer on a mesh of more than 10,000 vertices) is taken
    /// as the numbering direction, the partition redone with it,
    /// and its patches matched to these as vertex sets; a direction whose patches are other sets
    /// (a tie the rotation resolved into other seeds) gives no order. Distinct orders, in the
    /// order of the first direction that gave each. None when neither of two probes (the
    /// opposite direction, a perpendicular one) changes the order, nor when more than half the
    /// directions give orders of their own: the orders' cells on the sphere are then smaller
    /// than the directions' spacing, and the copy's order is most likely not among them
    /// (GlassVaseFlowers, whose many identical flowers give 255 orders out of 256 directions).
    pub fn rotated_orders(&self, positions: &[[f64; 3]], partition: &Partition, target: usize) -> Vec<Vec<usize>> {
        let index: HashMap<&[u32], usize> =
            partition.patches.iter().enumerate().map(|(i, p)| (p.as_slice(), i)).collect();
        let own: Vec<usize> = (0..partition.patches.len()).collect();
        let order_along = |d: [f64; 3]| -> Option<Vec<usize>> {
            let p = partition_numbered(self.adj, target, &self.colours, &numbering_along(positions, d));
            p.patches.iter().map(|patch| index.get(patch.as_slice()).copied()).collect()
        };
        let probes = [NUMBERING_DIRECTION.map(|x| -x), perpendicular(NUMBERING_DIRECTION)];
        if probes.iter().all(|&d| order_along(d).as_ref() == Some(&own)) {
            return Vec::new();
        }
        let mut orders: Vec<Vec<usize>> = Vec::new();
        let count = directions_for(self.adj.len());
        for d in fibonacci_sphere(count) {
            if let Some(o) = order_along(d) {
                if o != own && !orders.contains(&o) {
                    orders.push(o);
                    // Orders only accumulate, so the search can stop at the first one past half.
                    if orders.len() > count / 2 {
                        return Vec::new();
                    }
                }
            }
        }
        orders
    }
}

/// A direction perpendicular to `d`.
fn perpendicular(d: [f64; 3]) -> [f64; 3] {
    [d[1], -d[0], 0.0]
}

/// `n` directions spread evenly over the sphere (a Fibonacci lattice).
fn fibonacci_sphere(n: usize) -> Vec<[f64; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            [r * a.cos(), r * a.sin(), z]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::partition::partition;
    use crate::mesh::{RawMesh, WeldedMesh};

    fn cow() -> RawMesh {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        crate::io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone()
    }

    /// Each patch as the set of raw vertices that weld into it, in patch order.
    fn patches_of(raw: &RawMesh) -> (WeldedMesh, Partition, Vec<Vec<u32>>) {
        let w = WeldedMesh::weld(raw).unwrap();
        let p = partition(&w.adjacency(), 500);
        let mut first = vec![u32::MAX; w.positions.len()];
        for (r, &v) in w.raw_to_welded.iter().enumerate().rev() {
            if v != u32::MAX {
                first[v as usize] = r as u32;
            }
        }
        let sets = p
            .patches
            .iter()
            .map(|patch| {
                let mut s: Vec<u32> = patch.iter().map(|&v| first[v as usize]).collect();
                s.sort_unstable();
                s
            })
            .collect();
        (w, p, sets)
    }

    #[test]
    fn a_mesh_colour_refinement_tells_apart_has_no_ties() {
        let adj = WeldedMesh::weld(&cow()).unwrap().adjacency();
        assert!(Ties::of(&adj).is_none());
    }

    #[test]
    fn a_rotated_copy_of_identical_parts_has_its_order_among_the_rotated_ones() {
        // Three cows in a row: identical parts, ordered along the numbering direction.
        let one = cow();
        let mut three = RawMesh { positions: Vec::new(), triangles: Vec::new() };
        for c in 0..3 {
            let base = three.positions.len() as u32;
            three.positions.extend(one.positions.iter().map(|p| [p[0] + 3.0 * c as f64, p[1] + 0.5 * c as f64, p[2]]));
            three.triangles.extend(one.triangles.iter().map(|t| t.map(|i| i + base)));
        }
        let (_, _, before) = patches_of(&three);
        for angle in [3.0_f64, 3.5, 4.0] {
            let (c, s) = (angle.cos(), angle.sin());
            let turned = RawMesh {
                positions: three.positions.iter().map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]).collect(),
                triangles: three.triangles.clone(),
            };
            let (w, partition, after) = patches_of(&turned);
            let truth: Vec<usize> = before.iter().map(|b| after.iter().position(|a| a == b).unwrap()).collect();
            let own: Vec<usize> = (0..after.len()).collect();
            assert_ne!(truth, own, "turned by {angle}, the parts keep their order: the test shows nothing");
            let adj = w.adjacency();
            let ties = Ties::of(&adj).expect("identical parts tie");
            let orders = ties.rotated_orders(&w.positions, &partition, 500);
            assert!(orders.contains(&truth), "turned by {angle}: {} orders, none the copy's", orders.len());
        }
    }
}
