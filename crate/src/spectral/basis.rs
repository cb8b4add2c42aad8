//! Per-patch spectral bases of the Laplacian L = I − D⁻¹A, computed through its symmetric form
//! I − D^{-1/2} A D^{-1/2} = W Λ Wᵀ (never a general eigensolver): E = D^{-1/2} W, E⁻¹ = Wᵀ D^{1/2}.
//! Eigenvector signs are fixed canonically so every run and platform gets the same basis.

use crate::error::{MeshmarkError, Result};
use crate::mesh::Adjacency;
use faer::{Mat, Side};

/// Lanczos is used when the harmonics wanted are at most 1/this of the patch's vertices: even
/// at a third (small meshes widen the band to a quarter) it is several times cheaper than the
/// full decomposition, whose cost grows as n³ while Lanczos' grows as n·count².
pub const LANCZOS_MAX_SHARE: usize = 3;

/// The full spectral basis of one patch.
#[derive(Debug, Clone)]
pub struct PatchBasis {
    /// The patch's vertices (welded indices), ascending; local index = position in this list.
    pub vertices: Vec<u32>,
    /// Eigenvalues of L, ascending, in [0, 2].
    pub eigenvalues: Vec<f64>,
    /// Orthonormal eigenvectors of the symmetric form, one per column (n × n).
    pub w: Mat<f64>,
    /// `sqrt(d_i)`, degree of each vertex inside the patch (at least 1).
    pub sqrt_degree: Vec<f64>,
}

/// `√deg(i)` of every vertex of a patch with neighbour lists `nbrs` (at least 1, so an isolated
/// vertex does not divide by zero): the scaling of the symmetric Laplacian.
pub fn sqrt_degrees(nbrs: &[Vec<usize>]) -> Vec<f64> {
    nbrs.iter().map(|r| (r.len().max(1) as f64).sqrt()).collect()
}

/// Degrees and neighbour lists of a patch's induced subgraph, in local indices.
pub fn local_graph(vertices: &[u32], adj: &Adjacency) -> Vec<Vec<usize>> {
    vertices
        .iter()
        .map(|&v| adj.row(v as usize).iter().filter_map(|u| vertices.binary_search(u).ok()).collect())
        .collect()
}

impl PatchBasis {
    /// Computes the full basis of the patch made of `vertices` (sorted welded indices).
    pub fn compute(vertices: &[u32], adj: &Adjacency) -> Result<PatchBasis> {
        PatchBasis::of_graph(vertices.to_vec(), &local_graph(vertices, adj), None)
    }

    /// The `count` lowest harmonics of the patch only (eigenvalues and vectors of the smallest
    /// eigenvalues, ascending), by shift-invert Lanczos ([`crate::numeric::lanczos`]) where that is cheaper
    /// than the full decomposition; falls back to the full decomposition, truncated, where it is
    /// not or the iteration cannot deliver.
    pub fn compute_low(vertices: &[u32], adj: &Adjacency, count: usize) -> Result<PatchBasis> {
        PatchBasis::of_graph(vertices.to_vec(), &local_graph(vertices, adj), Some(count))
    }

    /// The basis of a patch given by its local neighbour lists `nbrs` (indices into `vertices`):
    /// every harmonic (`count` `None`) or the `count` lowest. This is all a basis depends on, so
    /// a worker holding only the [`PatchJob`](super::PatchJob) computes the same bits as the main thread.
    pub fn of_graph(vertices: Vec<u32>, nbrs: &[Vec<usize>], count: Option<usize>) -> Result<PatchBasis> {
        let n = nbrs.len();
        let sqrt_degree = sqrt_degrees(nbrs);
        if let Some(count) = count.map(|c| c.min(n)) {
            if count * LANCZOS_MAX_SHARE <= n {
                if let Some((eigenvalues, mut w)) = crate::numeric::lanczos::lowest(nbrs, &sqrt_degree, count) {
                    canonical_signs(&mut w);
                    return Ok(PatchBasis { vertices, eigenvalues, w, sqrt_degree });
                }
            }
        }
        let mut l = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            l[(i, i)] = 1.0;
            for &j in &nbrs[i] {
                l[(i, j)] = -1.0 / (sqrt_degree[i] * sqrt_degree[j]);
            }
        }
        let evd = l
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| MeshmarkError::Numerical(format!("patch eigen decomposition: {e:?}")))?;
        let s = evd.S();
        let eigenvalues: Vec<f64> = (0..n).map(|k| s[k]).collect();
        let mut w = evd.U().to_owned();
        canonical_signs(&mut w);
        let mut basis = PatchBasis { vertices, eigenvalues, w, sqrt_degree };
        if let Some(count) = count {
            basis.truncate(count);
        }
        Ok(basis)
    }

    /// The eigenvalues then the eigenvectors (column by column) as one flat array: how a basis
    /// computed by a worker travels back (see [`PatchJob`](super::PatchJob)).
    pub fn to_flat(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.harmonics() * (self.len() + 1));
        out.extend_from_slice(&self.eigenvalues);
        for k in 0..self.harmonics() {
            out.extend(self.w.col(k).iter());
        }
        out
    }

    /// Keeps only the `count` lowest harmonics.
    pub fn truncate(&mut self, count: usize) {
        let count = count.min(self.w.ncols());
        self.w = self.w.get(.., ..count).to_owned();
        self.eigenvalues.truncate(count);
    }

    /// Number of harmonics held (all of them, `len()`, for a full basis).
    pub fn harmonics(&self) -> usize {
        self.w.ncols()
    }

    /// Number of vertices (and of frequencies of the full basis).
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// True for an empty patch.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// Spectral coefficients `E⁻¹ X` of local coordinates (one triple per harmonic held).
    pub fn analyze(&self, coords: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let n = self.harmonics();
        let scaled: Vec<[f64; 3]> =
            coords.iter().zip(&self.sqrt_degree).map(|(c, &s)| [c[0] * s, c[1] * s, c[2] * s]).collect();
        (0..n)
            .map(|k| {
                let col = self.w.col(k);
                let mut acc = [0.0; 3];
                for (i, x) in scaled.iter().enumerate() {
                    let wik = col[i];
                    acc[0] += wik * x[0];
                    acc[1] += wik * x[1];
                    acc[2] += wik * x[2];
                }
                acc
            })
            .collect()
    }

    /// Local coordinates `E C` from spectral coefficients.
    pub fn synthesize(&self, coeffs: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let nonzero: Vec<(usize, [f64; 3])> =
            coeffs.iter().copied().enumerate().filter(|(_, c)| c != &[0.0; 3]).collect();
        self.synthesize_delta(&nonzero)
    }

    /// Coordinate change `E ΔC` of a sparse coefficient change (frequency, delta) list. Out of
    /// line for the reason `blind::band_coefficients` is.
    #[inline(never)]
    pub fn synthesize_delta(&self, deltas: &[(usize, [f64; 3])]) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.len()];
        for &(k, d) in deltas {
            let col = self.w.col(k);
            for (i, o) in out.iter_mut().enumerate() {
                let wik = col[i];
                o[0] += wik * d[0];
                o[1] += wik * d[1];
                o[2] += wik * d[2];
            }
        }
        // One division per vertex, not one per vertex and frequency.
        for (o, &s) in out.iter_mut().zip(&self.sqrt_degree) {
            *o = [o[0] / s, o[1] / s, o[2] / s];
        }
        out
    }
}

/// Fixes each column's sign from the vector alone, so no vertex numbering enters: the third
/// moment `Σ wᵢ³` is made positive; when it vanishes (a vector antisymmetric under a symmetry of
/// the patch, where no intrinsic choice exists) the entry of largest magnitude is made positive.
/// The Laplacian depends on connectivity only, so a renumbered or displaced copy of a patch gets
/// the same vectors with the same signs.
fn canonical_signs(w: &mut Mat<f64>) {
    let n = w.nrows();
    for k in 0..w.ncols() {
        let mut m3 = 0.0;
        let mut l3 = 0.0;
        let mut big = (0.0f64, 0.0f64);
        for i in 0..n {
            let x = w[(i, k)];
            m3 += x * x * x;
            l3 += (x * x * x).abs();
            if x.abs() > big.0 * (1.0 + 1e-9) {
                big = (x.abs(), x);
            }
        }
        let flip = if m3.abs() > 1e-9 * l3 { m3 < 0.0 } else { big.1 < 0.0 };
        if flip {
            for i in 0..n {
                w[(i, k)] = -w[(i, k)];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;
    use crate::mesh::partition::partition;
    use crate::mesh::RawMesh;

    fn check_patch(basis: &PatchBasis, adj: &Adjacency) {
        let n = basis.len();
        let nbrs = local_graph(&basis.vertices, adj);
        // E = D^{-1/2} W and E⁻¹ = Wᵀ D^{1/2}.
        let e = Mat::<f64>::from_fn(n, n, |i, k| basis.w[(i, k)] / basis.sqrt_degree[i]);
        let einv = Mat::<f64>::from_fn(n, n, |k, i| basis.w[(i, k)] * basis.sqrt_degree[i]);
        let id = &einv * &e;
        let l = Mat::<f64>::from_fn(n, n, |i, j| {
            if i == j {
                1.0
            } else if nbrs[i].contains(&j) {
                -1.0 / nbrs[i].len() as f64
            } else {
                0.0
            }
        });
        let lam = &einv * &l * &e;
        for i in 0..n {
            for j in 0..n {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((id[(i, j)] - want).abs() < 1e-9, "E⁻¹E not identity at {i},{j}: {}", id[(i, j)]);
                let want = if i == j { basis.eigenvalues[i] } else { 0.0 };
                assert!((lam[(i, j)] - want).abs() < 1e-9, "E⁻¹LE not diagonal at {i},{j}");
            }
        }
        assert!(basis.eigenvalues.windows(2).all(|p| p[0] <= p[1]));
        assert!(basis.eigenvalues[0].abs() < 1e-9 && *basis.eigenvalues.last().unwrap() <= 2.0 + 1e-9);
    }

    #[test]
    fn basis_is_exact_on_real_patches() {
        for name in ["cow.obj", "fandisk.obj"] {
            let m = fixture(name);
            let adj = m.adjacency();
            let p = partition(&adj, 500);
            for patch in p.patches.iter().take(2) {
                let b = PatchBasis::compute(patch, &adj).unwrap();
                check_patch(&b, &adj);
                let coords: Vec<[f64; 3]> = patch.iter().map(|&v| m.positions[v as usize]).collect();
                let back = b.synthesize(&b.analyze(&coords));
                for (a, c) in back.iter().zip(&coords) {
                    for k in 0..3 {
                        assert!((a[k] - c[k]).abs() < 1e-9);
                    }
                }
            }
        }
    }

    #[test]
    fn basis_is_deterministic() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 300);
        let a = PatchBasis::compute(&p.patches[0], &adj).unwrap();
        let b = PatchBasis::compute(&p.patches[0], &adj).unwrap();
        assert_eq!(a.w, b.w);
        let _ = RawMesh::default();
    }
}
