//! What an original predicts of how a copy of it moved along its normals: a small similarity
//! (what a registration leaves), and the directions in which smoothing and subdivision move a
//! surface (powers of the umbrella operator, free and with border vertices held). The informed
//! read removes the fit from its displacements; resampling moves the original along it before it
//! reads a smoothed copy again.

use super::laplacian::{umbrella, Rounding};
use super::{Adjacency, EdgeTopology};
use crate::numeric::vec3::{cross, dot, sub};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Powers of the umbrella operator among the directions: `n` umbrella-smoothing steps move a
/// surface by a polynomial of degree `n` in the operator, and three powers follow 50 of the
/// benchmark's steps (λ = 0.03) where two lost the truck's smoothing 30 (0.38 of the bits wrong
/// with the shape pass of resampling, 0 with three).
pub const FREE_POWERS: usize = 3;

/// Powers of the umbrella operator with border vertices held (their rows zero): smoothing that
/// keeps borders fixed (the benchmark's, many editors') moves a surface with open borders
/// otherwise, and DamagedHelmet has 1,820 border edges. Two of them gave its smoothing 30 and 50
/// back (0.06 and 0.47 of the bits wrong without them, 0 with).
pub const HELD_POWERS: usize = 2;

/// Regressors besides the directions: translation (3), rotation (3) and scale (1).
const SIMILARITY: usize = 7;

/// Fewest live vertices a fit is made over.
const FEWEST: usize = 50;

/// The directions an original's surface moves in when it is smoothed or subdivided, on the
/// original's welded vertices.
pub struct Predictable<'a> {
    positions: &'a [[f64; 3]],
    normals: &'a [[f64; 3]],
    /// The umbrella powers, free then held, each a vector per vertex.
    directions: Vec<Vec<[f64; 3]>>,
}

/// A fit of a copy's normal displacements to what the original predicts.
pub struct PredictedFit {
    centroid: [f64; 3],
    coefficients: Vec<f64>,
}

impl<'a> Predictable<'a> {
    /// The directions of the mesh with `positions`, `triangles`, its `adjacency` and unit vertex
    /// `normals`.
    pub fn new(
        positions: &'a [[f64; 3]],
        triangles: &[[u32; 3]],
        adjacency: &Adjacency,
        normals: &'a [[f64; 3]],
    ) -> Predictable<'a> {
        let mut directions = Vec::with_capacity(FREE_POWERS + HELD_POWERS);
        let mut power = positions.to_vec();
        for _ in 0..FREE_POWERS {
            power = umbrella(adjacency, &power, Rounding::EachTerm);
            directions.push(power.clone());
        }
        let border = EdgeTopology::new(triangles).boundary_vertices(positions.len());
        let mut power = positions.to_vec();
        for _ in 0..HELD_POWERS {
            power = umbrella(adjacency, &power, Rounding::EachTerm);
            for (v, &b) in power.iter_mut().zip(&border) {
                if b {
                    *v = [0.0; 3];
                }
            }
            directions.push(power.clone());
        }
        Predictable { positions, normals, directions }
    }

    /// The regressors at vertex `i` about `centroid`: normal, its moment, the radial part, then
    /// each direction's normal part.
    fn regressors(&self, i: usize, centroid: [f64; 3], out: &mut Vec<f64>) {
        let n = self.normals[i];
        let x = sub(self.positions[i], centroid);
        let xn = cross(x, n);
        out.clear();
        out.extend_from_slice(&[n[0], n[1], n[2], xn[0], xn[1], xn[2], dot(x, n)]);
        out.extend(self.directions.iter().map(|d| dot(d[i], n)));
    }

    /// Least squares of `offsets` (normal displacements, one per vertex) over the `live`
    /// vertices; `None` with fewer than 50 of them or a singular system.
    pub fn fit(&self, live: &[usize], offsets: &[f64]) -> Option<PredictedFit> {
        if live.len() < FEWEST {
            return None;
        }
        let mut centroid = [0.0; 3];
        for &i in live {
            for (c, x) in centroid.iter_mut().zip(self.positions[i]) {
                *c += x / live.len() as f64;
            }
        }
        let r = SIMILARITY + self.directions.len();
        let mut a = Mat::<f64>::zeros(r, r);
        let mut b = Mat::<f64>::zeros(r, 1);
        let mut g = Vec::with_capacity(r);
        for &i in live {
            self.regressors(i, centroid, &mut g);
            for p in 0..r {
                b[(p, 0)] += g[p] * offsets[i];
                for q in 0..r {
                    a[(p, q)] += g[p] * g[q];
                }
            }
        }
        for p in 0..r {
            a[(p, p)] += 1e-9 * a[(p, p)].max(1e-300);
        }
        let x = a.llt(faer::Side::Lower).ok()?.solve(&b);
        Some(PredictedFit { centroid, coefficients: (0..r).map(|p| x[(p, 0)]).collect() })
    }

    /// What `fit` predicts of vertex `i`'s normal displacement.
    pub fn normal_part(&self, fit: &PredictedFit, i: usize) -> f64 {
        let mut g = Vec::with_capacity(fit.coefficients.len());
        self.regressors(i, fit.centroid, &mut g);
        g.iter().zip(&fit.coefficients).map(|(g, c)| g * c).sum()
    }

    /// The original moved along the directions as `fit` says (the similarity left out: the
    /// registration owns it), every vertex in full, not only along its normal.
    pub fn shape(&self, fit: &PredictedFit) -> Vec<[f64; 3]> {
        let weights = &fit.coefficients[SIMILARITY..];
        (0..self.positions.len())
            .map(|i| {
                let mut p = self.positions[i];
                for (d, w) in self.directions.iter().zip(weights) {
                    for k in 0..3 {
                        p[k] += w * d[i][k];
                    }
                }
                p
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::laplacian::smooth_step;
    use crate::mesh::{vertex_normals, Adjacency};

    /// A bumpy open grid: a height field with borders.
    fn grid(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
                p.push([x, y, 0.05 * (7.0 * x).sin() * (5.0 * y).cos()]);
            }
        }
        let mut t = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let v = (j * n + i) as u32;
                t.push([v, v + 1, v + n as u32]);
                t.push([v + 1, v + n as u32 + 1, v + n as u32]);
            }
        }
        (p, t)
    }

    #[test]
    fn smoothing_with_borders_held_is_predicted_and_its_shape_follows_it() {
        let (p, t) = grid(30);
        let adj = Adjacency::from_triangles(p.len(), &t);
        let fixed = EdgeTopology::new(&t).boundary_vertices(p.len());
        let (mut cur, mut next) = (p.clone(), p.clone());
        for _ in 0..10 {
            smooth_step(&adj, &fixed, 0.03, &cur, &mut next);
            std::mem::swap(&mut cur, &mut next);
        }
        let normals = vertex_normals(&p, &t);
        let offsets: Vec<f64> = (0..p.len()).map(|i| dot(sub(cur[i], p[i]), normals[i])).collect();
        let live: Vec<usize> = (0..p.len()).collect();
        let pred = Predictable::new(&p, &t, &adj, &normals);
        let fit = pred.fit(&live, &offsets).expect("a fit");
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let left: Vec<f64> = (0..p.len()).map(|i| offsets[i] - pred.normal_part(&fit, i)).collect();
        assert!(rms(&left) < 0.01 * rms(&offsets), "left {} of {}", rms(&left), rms(&offsets));
        let shape = pred.shape(&fit);
        let off: Vec<f64> = (0..p.len()).map(|i| norm3(sub(shape[i], cur[i]))).collect();
        let moved: Vec<f64> = (0..p.len()).map(|i| norm3(sub(cur[i], p[i]))).collect();
        assert!(rms(&off) < 0.05 * rms(&moved), "shape off by {} of {}", rms(&off), rms(&moved));
    }

    fn norm3(v: [f64; 3]) -> f64 {
        dot(v, v).sqrt()
    }

    #[test]
    fn too_few_live_vertices_give_no_fit() {
        let (p, t) = grid(10);
        let adj = Adjacency::from_triangles(p.len(), &t);
        let normals = vertex_normals(&p, &t);
        let pred = Predictable::new(&p, &t, &adj, &normals);
        assert!(pred.fit(&(0..49).collect::<Vec<_>>(), &vec![0.0; p.len()]).is_none());
    }
}
