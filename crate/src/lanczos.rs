//! The lowest eigenpairs of a patch's symmetric Laplacian `L_sym = I − D^{-1/2} A D^{-1/2}` by
//! shift-invert Lanczos with a sparse Cholesky factor and full reorthogonalisation: the robust
//! scheme needs a few dozen of a patch's hundreds of harmonics, and this costs a small share of a
//! full dense decomposition. Everything is fixed by the patch's connectivity (start vector, shift,
//! step schedule), so the same patch gives the same basis on every run and platform.

use crate::sparse_ldl::SparseLdl;
use crate::{lanes, tridiagonal};
use faer::Mat;

/// Shift σ of `(L_sym + σI)⁻¹`: small against the carrier band's eigenvalues (so they are the
/// operator's dominant, well separated ones) and large enough for a well-conditioned factor.
const SHIFT: f64 = 1e-3;

/// Ritz pairs count as converged when their residual is below this share of the largest one.
const TOLERANCE: f64 = 1e-10;

/// Eigenvalues (ascending, the first 0) and eigenvectors (columns, orthonormal) of the `count`
/// lowest harmonics of a connected patch with neighbour lists `nbrs` and `sqrt_degree[i] =
/// √deg(i)`. `None` when the iteration cannot deliver them all (the start vector spans too small
/// an invariant subspace, or no convergence within the patch's dimension); the caller then uses
/// the dense decomposition.
pub fn lowest(nbrs: &[Vec<usize>], sqrt_degree: &[f64], count: usize) -> Option<(Vec<f64>, Mat<f64>)> {
    let n = nbrs.len();
    if count == 0 || count >= n {
        return None;
    }
    // The null vector √d is known exactly; deflating it leaves count − 1 pairs to find. It is
    // the first column of the block every new vector is orthogonalised against.
    let norm = sqrt_degree.iter().map(|s| s * s).sum::<f64>().sqrt();
    let u0: Vec<f64> = sqrt_degree.iter().map(|s| s / norm).collect();
    let factor = SparseLdl::shifted_laplacian(nbrs, sqrt_degree, SHIFT)?;
    let wanted = count - 1;

    // A start vector from connectivity alone: degree and neighbourhood-degree terms, which no
    // vertex numbering or position changes.
    let mut q0: Vec<f64> = (0..n)
        .map(|i| {
            let d = nbrs[i].len() as f64;
            let around: f64 = nbrs[i].iter().map(|&j| nbrs[j].len() as f64).sum::<f64>() / d.max(1.0);
            1.0 + 0.5 * d + 0.25 * around
        })
        .collect();
    let c = lanes::dot(&q0, &u0);
    lanes::subtract(&mut q0, &[&u0], &[c]);
    if normalize(&mut q0) < 1e-8 * (n as f64).sqrt() {
        return None;
    }

    let max_steps = n - 1;
    // Column 0 is u0 and column j + 1 the Lanczos vector q_j, in one column-major block that the
    // reorthogonalisation streams with the vector kernels.
    let mut block: Vec<f64> = Vec::with_capacity(n * (3 * count).min(n + 1));
    block.extend_from_slice(&u0);
    block.extend_from_slice(&q0);
    let mut alpha: Vec<f64> = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let mut v = vec![0.0f64; n];
    let mut scratch = Vec::with_capacity(n);
    for j in 0..max_steps {
        let qj = &block[(j + 1) * n..(j + 2) * n];
        v.copy_from_slice(qj);
        factor.solve(&mut v, &mut scratch);
        let a = lanes::dot(&v, qj);
        alpha.push(a);
        if j > 0 {
            let qp = &block[j * n..(j + 1) * n];
            lanes::subtract(&mut v, &[qj, qp], &[a, beta[j - 1]]);
        } else {
            lanes::subtract(&mut v, &[qj], &[a]);
        }
        // Full reorthogonalisation against u0 and every q so far (classical Gram–Schmidt, whose
        // dot products read the block once), repeated when it removed most of the vector (the
        // Daniel–Gragg–Kaufman–Stewart test), as rounding then needs a second pass. Partial
        // reorthogonalisation (Simon's drift estimates) was tried: shift-invert converges so fast
        // that it still acted at nearly every other step, for 12 % less time and orthogonality
        // lost down to 2e-7.
        let mut before = lanes::norm(&v);
        let b = loop {
            orthogonalize(&mut v, &block[..(j + 2) * n], n);
            let after = lanes::norm(&v);
            if after > 0.7 * before || after == 0.0 {
                break normalize(&mut v);
            }
            before = after;
        };
        let steps = j + 1;
        let breakdown = b < 1e-12 * a.abs().max(f64::MIN_POSITIVE);
        // Every other step from 2·wanted on: a failing check costs O(steps), far less than a step.
        if (steps >= (2 * wanted).min(max_steps) && steps % 2 == 0) || breakdown || steps == max_steps {
            if steps >= wanted && (breakdown || steps == max_steps || boundary_converged(&alpha, &beta, b, wanted)) {
                if let Some(found) = ritz(&alpha, &beta, b, wanted) {
                    return Some(assemble(found, &block[n..(steps + 1) * n], &u0));
                }
            }
            if breakdown {
                return None;
            }
        }
        beta.push(b);
        block.extend_from_slice(&v);
    }
    None
}

/// Removes from `v` its components along the orthonormal columns of `block` (column-major, `n`
/// rows): every dot product first, then one update, [`lanes::WIDTH`] columns at a time.
fn orthogonalize(v: &mut [f64], block: &[f64], n: usize) {
    let cols: Vec<&[f64]> = block.chunks_exact(n).collect();
    let mut coeffs = Vec::with_capacity(cols.len());
    for group in cols.chunks(lanes::WIDTH) {
        coeffs.extend_from_slice(&lanes::dots(group, v)[..group.len()]);
    }
    for (group, c) in cols.chunks(lanes::WIDTH).zip(coeffs.chunks(lanes::WIDTH)) {
        lanes::subtract(v, group, c);
    }
}

/// Scales `v` to unit length; returns its former length.
fn normalize(v: &mut [f64]) -> f64 {
    let len = lanes::norm(v);
    if len > 0.0 {
        v.iter_mut().for_each(|x| *x /= len);
    }
    len
}

/// Whether the smallest wanted Ritz pair (the `wanted`-th largest of T, nearest the unwanted
/// part of the spectrum and so the last to converge) has: its value by bisection, coarse (the
/// vector's last entry hardly depends on it), and that entry by inverse iteration, O(steps).
/// The yardstick is T's largest diagonal entry, a lower bound of the `top` that [`ritz`] uses.
fn boundary_converged(alpha: &[f64], beta: &[f64], b: f64, wanted: usize) -> bool {
    let steps = alpha.len();
    let e = &beta[..steps - 1];
    let theta = tridiagonal::kth_eigenvalue(alpha, e, steps - wanted, 1e-9);
    let scale = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(f64::MIN_POSITIVE);
    (b * tridiagonal::last_component(alpha, e, theta, scale)).abs() <= TOLERANCE * scale
}

/// The `wanted` largest Ritz pairs of T (`alpha`, `beta`, next β `b`) when every one has
/// converged: (operator eigenvalue μ, eigenvector of T) in descending μ.
fn ritz(alpha: &[f64], beta: &[f64], b: f64, wanted: usize) -> Option<Vec<(f64, Vec<f64>)>> {
    let steps = alpha.len();
    let pairs = tridiagonal::largest_pairs(alpha, &beta[..steps - 1], wanted)?;
    let top = pairs.first().map_or(0.0, |p| p.0.abs());
    pairs.iter().all(|(_, s)| (b * s[steps - 1]).abs() <= TOLERANCE * top).then_some(pairs)
}

/// Eigenvalues of L (ascending, 0 first) and vectors: u0, then the Ritz vectors `Q s` (`q` the
/// Lanczos vectors, column-major).
fn assemble(found: Vec<(f64, Vec<f64>)>, q: &[f64], u0: &[f64]) -> (Vec<f64>, Mat<f64>) {
    let n = u0.len();
    let cols: Vec<&[f64]> = q.chunks_exact(n).collect();
    let mut w = Mat::<f64>::zeros(n, found.len() + 1);
    let mut values = Vec::with_capacity(found.len() + 1);
    w.col_mut(0).iter_mut().zip(u0).for_each(|(d, s)| *d = *s);
    values.push(0.0);
    let mut col = vec![0.0f64; n];
    for (c, (mu, s)) in found.iter().enumerate() {
        values.push((1.0 / mu - SHIFT).max(0.0));
        col.iter_mut().for_each(|x| *x = 0.0);
        lanes::combine(&mut col, &cols, s);
        w.col_mut(c + 1).iter_mut().zip(&col).for_each(|(d, s)| *d = *s);
    }
    (values, w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{fixture, RawMesh, WeldedMesh};
    use crate::partition::partition;
    use crate::spectral::{local_graph, sqrt_degrees, PatchBasis};

    #[test]
    fn matches_the_dense_decomposition_on_real_patches() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        for patch in partition(&adj, 500).patches.iter().take(3) {
            let nbrs = local_graph(patch, &adj);
            let sd = sqrt_degrees(&nbrs);
            let (values, w) = lowest(&nbrs, &sd, 41).expect("converges");
            let dense = PatchBasis::compute(patch, &adj).unwrap();
            for k in 0..41 {
                assert!((values[k] - dense.eigenvalues[k]).abs() < 1e-9, "λ{k}");
                let d: f64 = (0..patch.len()).map(|i| w[(i, k)] * dense.w[(i, k)]).sum();
                assert!((d.abs() - 1.0).abs() < 1e-8, "vector {k}: |dot| {d}");
                for l in 0..k {
                    let o: f64 = (0..patch.len()).map(|i| w[(i, k)] * w[(i, l)]).sum();
                    assert!(o.abs() < 1e-10, "vectors {k} and {l} not orthogonal: {o}");
                }
            }
        }
    }

    /// Small meshes widen the band to a quarter of each patch's spectrum; Lanczos must still give
    /// the dense solver's pairs there (the cow's 6 patches, at the band the scheme asks for).
    #[test]
    fn matches_the_dense_decomposition_at_the_widest_band() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 500);
        for patch in &p.patches {
            let count = crate::robust::harmonics_needed(patch.len(), p.patches.len());
            assert!(count * 5 > patch.len(), "a widened band");
            assert!(count * crate::spectral::LANCZOS_MAX_SHARE <= patch.len(), "Lanczos is the path taken");
            let nbrs = local_graph(patch, &adj);
            let sd = sqrt_degrees(&nbrs);
            let (values, w) = lowest(&nbrs, &sd, count).expect("converges");
            let dense = PatchBasis::compute(patch, &adj).unwrap();
            for k in 0..count {
                assert!((values[k] - dense.eigenvalues[k]).abs() < 1e-9, "λ{k}");
                let d: f64 = (0..patch.len()).map(|i| w[(i, k)] * dense.w[(i, k)]).sum();
                assert!((d.abs() - 1.0).abs() < 1e-8, "vector {k}: |dot| {d}");
            }
        }
    }

    /// A closed 20 × 20 grid on a torus: every vertex alike, so connectivity offers no start
    /// vector; the dense path must take over and still give the exact low spectrum.
    #[test]
    fn a_patch_without_structure_falls_back_to_dense() {
        let n = 20u32;
        let id = |i: u32, j: u32| (i % n) * n + (j % n);
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..n {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let positions = (0..n * n)
            .map(|v| {
                let (a, b) = ((v / n) as f64 * 0.314, (v % n) as f64 * 0.314);
                [(2.0 + b.cos()) * a.cos(), (2.0 + b.cos()) * a.sin(), b.sin()]
            })
            .collect();
        let m = WeldedMesh::weld(&RawMesh { positions, triangles }).unwrap();
        let adj = m.adjacency();
        let all: Vec<u32> = (0..n * n).collect();
        let nbrs = local_graph(&all, &adj);
        let sd = sqrt_degrees(&nbrs);
        assert!(lowest(&nbrs, &sd, 30).is_none());
        let low = PatchBasis::compute_low(&all, &adj, 30).unwrap();
        let dense = PatchBasis::compute(&all, &adj).unwrap();
        assert_eq!(low.harmonics(), 30);
        for k in 0..30 {
            assert!((low.eigenvalues[k] - dense.eigenvalues[k]).abs() < 1e-12);
        }
    }
}
