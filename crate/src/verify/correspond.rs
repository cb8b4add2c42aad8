//! Vertex correspondence for informed extraction of a suspect that keeps the original's vertices
//! (the classic scheme): for every original vertex, the nearest suspect vertex.

use crate::mesh::spatial::KdTree;

/// For each `target` point, the position of the nearest `source` point (ties to the smallest
/// index); the target itself when `source` is empty.
pub fn nearest_vertices(targets: &[[f64; 3]], source: &[[f64; 3]]) -> Vec<[f64; 3]> {
    if source.is_empty() {
        return targets.to_vec();
    }
    let tree = KdTree::new(source);
    targets.iter().map(|t| tree.nearest(*t).map_or(*t, |(i, _)| source[i])).collect()
}
