//! Undoing an umbrella smoothing of a suspect before its blind read. The blind layer's features
//! are norms of patch harmonics, which a smoothing of the whole mesh shrinks by more than a
//! quantizer step; the reader walks the suspect back one smoothing step at a time and reads
//! each step's positions, so the step that matches the attack reads as the marked mesh did.

use crate::mesh::laplacian::smooth_step;
use crate::mesh::{Adjacency, EdgeTopology};

/// The step size undone, the benchmark's λ. Only `λ × iterations` matters to the harmonics the
/// blind layer reads (on fandisk an attack of 10 steps of 0.03 read back as well after undoing 5
/// of 0.06), so the one size also covers smoothings of other step sizes to within half a step.
pub const LAMBDA: f64 = 0.03;

/// Smoothing steps the reader walks back at most: `λ × 50 = 1.5`, the benchmark's heaviest
/// smoothing (50 iterations).
pub const STEPS: usize = 50;

/// Fixed-point rounds per step back. The solve `x = y − λ(mean(x) − x)` contracts by at most
/// `2λ = 0.06` a round, and it starts from the last step's displacement carried on. Walked back
/// 30 steps, three rounds land within 3e-7 of the diagonal of where 30 rounds do (fandisk, the
/// bunny, DamagedHelmet; two within 6e-6), against a mark of 8e-5 RMS.
pub const ROUNDS: usize = 3;

/// Which vertices a smoothing being undone may have held in place: those on a border or
/// non-manifold edge (the benchmark holds them), then none, where the mesh has such vertices
/// (an editor's smoothing moves its borders too). A closed mesh has one mode only.
pub fn border_modes(adjacency: &Adjacency, triangles: &[[u32; 3]]) -> Vec<Vec<bool>> {
    let n = adjacency.len();
    let held = EdgeTopology::new(triangles).boundary_vertices(n);
    if held.iter().any(|&b| b) {
        vec![held, vec![false; n]]
    } else {
        vec![held]
    }
}

/// A suspect's positions walked back one smoothing step at a time.
pub struct Unsmoothing<'a> {
    adjacency: &'a Adjacency,
    fixed: &'a [bool],
    current: Vec<[f64; 3]>,
    previous: Vec<[f64; 3]>,
    scratch: Vec<[f64; 3]>,
    next: Vec<[f64; 3]>,
    rounds: usize,
}

impl<'a> Unsmoothing<'a> {
    /// Starts at `positions` (welded order), with the vertices `fixed` held as the smoothing
    /// being undone held them.
    pub fn new(adjacency: &'a Adjacency, fixed: &'a [bool], positions: &[[f64; 3]]) -> Unsmoothing<'a> {
        Unsmoothing {
            adjacency,
            fixed,
            current: positions.to_vec(),
            previous: positions.to_vec(),
            scratch: positions.to_vec(),
            next: positions.to_vec(),
            rounds: ROUNDS,
        }
    }

    /// The same walk with `rounds` fixed-point rounds per step (for checks of [`ROUNDS`]).
    pub fn with_rounds(mut self, rounds: usize) -> Unsmoothing<'a> {
        self.rounds = rounds;
        self
    }

    /// The positions one more step back: the `x` whose smoothing step of [`LAMBDA`] gives the
    /// current positions.
    pub fn step_back(&mut self) -> &[[f64; 3]] {
        let y = &self.current;
        for ((x, y), p) in self.next.iter_mut().zip(y).zip(&self.previous) {
            for k in 0..3 {
                x[k] = 2.0 * y[k] - p[k];
            }
        }
        for _ in 0..self.rounds {
            smooth_step(self.adjacency, self.fixed, LAMBDA, &self.next, &mut self.scratch);
            for ((x, s), y) in self.next.iter_mut().zip(&self.scratch).zip(y) {
                for k in 0..3 {
                    x[k] = y[k] - (s[k] - x[k]);
                }
            }
        }
        std::mem::swap(&mut self.previous, &mut self.next);
        std::mem::swap(&mut self.current, &mut self.previous);
        &self.current
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::RawMesh;

    #[test]
    fn stepping_back_undoes_smoothing_steps() {
        let g = RawMesh::grid(12, 9);
        let adjacency = Adjacency::from_triangles(g.positions.len(), &g.triangles);
        let modes = border_modes(&adjacency, &g.triangles);
        assert_eq!(modes.len(), 2, "a grid has a border");
        let mut bumped = g.positions.clone();
        for (i, p) in bumped.iter_mut().enumerate() {
            p[2] = ((i * 37) % 11) as f64 * 0.01;
        }
        for fixed in &modes {
            let mut smoothed = bumped.clone();
            let mut next = smoothed.clone();
            for _ in 0..7 {
                smooth_step(&adjacency, fixed, LAMBDA, &smoothed, &mut next);
                std::mem::swap(&mut smoothed, &mut next);
            }
            let gap = |x: &[[f64; 3]]| {
                x.iter()
                    .zip(&bumped)
                    .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
                    .fold(0.0, f64::max)
            };
            let moved = gap(&smoothed);
            // Solved to convergence, the walk lands where the smoothing started; with the
            // reader's rounds, within a small share of how far the smoothing moved.
            for (rounds, within) in [(30, 1e-12), (ROUNDS, 1e-3)] {
                let mut back = Unsmoothing::new(&adjacency, fixed, &smoothed).with_rounds(rounds);
                let mut x = Vec::new();
                for _ in 0..7 {
                    x = back.step_back().to_vec();
                }
                assert!(gap(&x) < within * moved, "{rounds} rounds: {} of {moved}", gap(&x));
            }
        }
    }
}
