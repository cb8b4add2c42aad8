//! The umbrella Laplacian: each vertex against the mean of its neighbours. The smoothing attack
//! steps vertices towards that mean; what an original predicts of a smoothed copy
//! (`predictable`) is powers of it, which is how smoothing and subdivision move a surface.

use super::adjacency::Adjacency;

/// How a neighbour mean is rounded. The two users wrote it out in different orders before they
/// shared this code, and floating-point addition is not associative: each keeps its own order,
/// so its results keep their bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rounding {
    /// Each neighbour divided by the count, then the quotients summed (the informed reader's).
    EachTerm,
    /// The neighbours summed, then the sum multiplied by the count's reciprocal (the smoothing
    /// attack's).
    Sum,
}

/// The mean of vertex `i`'s neighbours in `x`, rounded as `rounding` says; zero for a vertex
/// without neighbours.
#[inline]
pub fn neighbour_mean(adj: &Adjacency, x: &[[f64; 3]], i: usize, rounding: Rounding) -> [f64; 3] {
    let row = adj.row(i);
    let mut m = [0.0; 3];
    match rounding {
        Rounding::EachTerm => {
            for &j in row {
                for k in 0..3 {
                    m[k] += x[j as usize][k] / row.len().max(1) as f64;
                }
            }
        }
        Rounding::Sum => {
            if row.is_empty() {
                return m;
            }
            for &j in row {
                for k in 0..3 {
                    m[k] += x[j as usize][k];
                }
            }
            let inv = 1.0 / row.len() as f64;
            for v in &mut m {
                *v *= inv;
            }
        }
    }
    m
}

/// The umbrella vector `xᵢ − mean of its neighbours` of every vertex (`xᵢ` itself for a vertex
/// without neighbours).
pub fn umbrella(adj: &Adjacency, x: &[[f64; 3]], rounding: Rounding) -> Vec<[f64; 3]> {
    (0..x.len())
        .map(|i| {
            let m = neighbour_mean(adj, x, i, rounding);
            [x[i][0] - m[0], x[i][1] - m[1], x[i][2] - m[2]]
        })
        .collect()
}

/// One smoothing step `v ← v + λ(mean of neighbours − v)` of every vertex at once, from `cur`
/// into `next`; a vertex that is `fixed` or has no neighbour keeps its place.
pub fn smooth_step(adj: &Adjacency, fixed: &[bool], lambda: f64, cur: &[[f64; 3]], next: &mut [[f64; 3]]) {
    for i in 0..cur.len() {
        if fixed[i] || adj.row(i).is_empty() {
            next[i] = cur[i];
            continue;
        }
        let m = neighbour_mean(adj, cur, i, Rounding::Sum);
        for k in 0..3 {
            next[i][k] = cur[i][k] + lambda * (m[k] - cur[i][k]);
        }
    }
}
