//! The lowest eigenpairs of a patch's symmetric Laplacian `L_sym = I − D^{-1/2} A D^{-1/2}` by
//! shift-invert Lanczos with a sparse Cholesky factor and full reorthogonalisation: the robust
//! scheme needs a few dozen of a patch's hundreds of harmonics, and this costs a small share of a
//! full dense decomposition. Everything is fixed by the patch's connectivity (start vector, shift,
//! step schedule), so the same patch gives the same basis on every run and platform.

use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Side};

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
    // The null vector √d is known exactly; deflating it leaves count − 1 pairs to find.
    let norm = sqrt_degree.iter().map(|s| s * s).sum::<f64>().sqrt();
    let u0: Vec<f64> = sqrt_degree.iter().map(|s| s / norm).collect();
    let factor = factorize(nbrs, sqrt_degree)?;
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
    deflate(&mut q0, &u0);
    if normalize(&mut q0) < 1e-8 * (n as f64).sqrt() {
        return None;
    }

    let max_steps = n - 1;
    let mut q: Vec<Vec<f64>> = vec![q0];
    let mut alpha: Vec<f64> = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let mut check_at = (2 * wanted).min(max_steps);
    let mut w = Mat::<f64>::zeros(n, 1);
    for j in 0..max_steps {
        w.col_mut(0).iter_mut().zip(&q[j]).for_each(|(d, s)| *d = *s);
        factor.solve_in_place_with_conj(Conj::No, w.as_mut());
        let mut v: Vec<f64> = w.col(0).iter().copied().collect();
        let a = dot(&v, &q[j]);
        alpha.push(a);
        // Full reorthogonalisation against u0 and every q so far, repeated when it removed most of
        // the vector (the Daniel–Gragg–Kaufman–Stewart test), as rounding then needs a second pass.
        v.iter_mut().zip(&q[j]).for_each(|(x, y)| *x -= a * y);
        if j > 0 {
            let bp = beta[j - 1];
            v.iter_mut().zip(&q[j - 1]).for_each(|(x, y)| *x -= bp * y);
        }
        let mut before = dot(&v, &v).sqrt();
        let b = loop {
            deflate(&mut v, &u0);
            for qk in &q {
                deflate(&mut v, qk);
            }
            let after = dot(&v, &v).sqrt();
            if after > 0.7 * before || after == 0.0 {
                break normalize(&mut v);
            }
            before = after;
        };
        let steps = j + 1;
        let breakdown = b < 1e-12 * a.abs().max(f64::MIN_POSITIVE);
        if steps >= check_at || breakdown || steps == max_steps {
            // The full eigendecomposition of T only once a cheap estimate says every wanted
            // pair has converged (it then decides, with the exact residuals).
            if steps >= wanted && (breakdown || steps == max_steps || converged_estimate(&alpha, &beta, b, wanted)) {
                if let Some(found) = ritz(&alpha, &beta, b, wanted, steps) {
                    return Some(assemble(found, &q, &u0));
                }
            }
            if breakdown {
                return None;
            }
            check_at = (steps + 4).min(max_steps);
        }
        beta.push(b);
        q.push(v);
    }
    None
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Four partial sums: a fixed order, so the same on every platform, and faster than one chain.
    let mut acc = [0.0f64; 4];
    let chunks = a.len() / 4 * 4;
    for i in (0..chunks).step_by(4) {
        for l in 0..4 {
            acc[l] += a[i + l] * b[i + l];
        }
    }
    let mut tail = 0.0;
    for i in chunks..a.len() {
        tail += a[i] * b[i];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The sparse Cholesky factor of `L_sym + σI` (lower triangle given, fill-reducing ordering).
fn factorize(nbrs: &[Vec<usize>], sqrt_degree: &[f64]) -> Option<Llt<usize, f64>> {
    let n = nbrs.len();
    let mut entries = Vec::with_capacity(n + nbrs.iter().map(Vec::len).sum::<usize>() / 2);
    for i in 0..n {
        entries.push(Triplet::new(i, i, 1.0 + SHIFT));
        for &j in &nbrs[i] {
            if j > i {
                entries.push(Triplet::new(j, i, -1.0 / (sqrt_degree[i] * sqrt_degree[j])));
            }
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries).ok()?;
    m.sp_cholesky(Side::Lower).ok()
}

/// Removes `v`'s component along the unit vector `u`.
fn deflate(v: &mut [f64], u: &[f64]) {
    let c = dot(v, u);
    v.iter_mut().zip(u).for_each(|(a, b)| *a -= c * b);
}

/// Scales `v` to unit length; returns its former length.
fn normalize(v: &mut [f64]) -> f64 {
    let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if len > 0.0 {
        v.iter_mut().for_each(|x| *x /= len);
    }
    len
}

/// Whether the `wanted` largest Ritz pairs of T (`alpha`, `beta`, next β `b`) look converged:
/// their values from [`tridiagonal_eigenvalues`] and the last entries of their vectors by inverse
/// iteration on T, O(steps · wanted) instead of a full decomposition per check.
fn converged_estimate(alpha: &[f64], beta: &[f64], b: f64, wanted: usize) -> bool {
    let steps = alpha.len();
    let Some(values) = tridiagonal_eigenvalues(alpha, &beta[..steps - 1]) else { return false };
    let top = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    values.iter().rev().take(wanted).all(|&theta| {
        let last = last_component(alpha, &beta[..steps - 1], theta, top);
        (b * last).abs() <= TOLERANCE * top
    })
}

/// Eigenvalues, ascending, of the symmetric tridiagonal matrix with diagonal `d` and
/// off-diagonal `e` (implicit QL with Wilkinson shifts, no vectors); `None` if it does not
/// converge.
fn tridiagonal_eigenvalues(d: &[f64], e: &[f64]) -> Option<Vec<f64>> {
    let n = d.len();
    let mut d = d.to_vec();
    let mut e: Vec<f64> = e.iter().copied().chain(std::iter::once(0.0)).collect();
    for l in 0..n {
        let mut iterations = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iterations += 1;
            if iterations > 60 {
                return None;
            }
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = g.hypot(1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut i = m;
            let mut underflow = false;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let bb = c * e[i];
                r = f.hypot(g);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * bb;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - bb;
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    d.sort_by(f64::total_cmp);
    Some(d)
}

/// |last entry| of the unit eigenvector of the tridiagonal (`d`, `e`) for eigenvalue `theta`,
/// by two steps of inverse iteration (Gaussian elimination with partial pivoting on T − θI,
/// θ nudged so the system is solvable).
fn last_component(d: &[f64], e: &[f64], theta: f64, scale: f64) -> f64 {
    let n = d.len();
    let shift = theta + 1e-10 * scale.max(f64::MIN_POSITIVE);
    // Factor T − σI = P L U with U having two superdiagonals.
    let mut u0 = vec![0.0f64; n];
    let mut u1 = vec![0.0f64; n];
    let mut u2 = vec![0.0f64; n];
    let mut l = vec![0.0f64; n];
    let mut swap = vec![false; n];
    let tiny = f64::EPSILON * scale.max(f64::MIN_POSITIVE);
    let mut diag = d[0] - shift;
    let mut sup = if n > 1 { e[0] } else { 0.0 };
    for i in 0..n {
        if i + 1 == n {
            u0[i] = if diag.abs() < tiny { tiny } else { diag };
            break;
        }
        let below = e[i];
        let next_diag = d[i + 1] - shift;
        let next_sup = if i + 2 < n { e[i + 1] } else { 0.0 };
        if below.abs() > diag.abs() {
            swap[i] = true;
            u0[i] = below;
            u1[i] = next_diag;
            u2[i] = next_sup;
            let m = diag / below;
            l[i] = m;
            diag = sup - m * next_diag;
            sup = -m * next_sup;
        } else {
            let pivot = if diag.abs() < tiny { tiny } else { diag };
            u0[i] = pivot;
            u1[i] = sup;
            u2[i] = 0.0;
            let m = below / pivot;
            l[i] = m;
            diag = next_diag - m * sup;
            sup = next_sup;
        }
    }
    let mut x = vec![1.0f64; n];
    for _ in 0..2 {
        // Forward: apply the row swaps and multipliers to x.
        for i in 0..n.saturating_sub(1) {
            if swap[i] {
                x.swap(i, i + 1);
            }
            x[i + 1] -= l[i] * x[i];
        }
        // Backward with U.
        for i in (0..n).rev() {
            let mut v = x[i];
            if i + 1 < n {
                v -= u1[i] * x[i + 1];
            }
            if i + 2 < n {
                v -= u2[i] * x[i + 2];
            }
            x[i] = v / u0[i];
        }
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return f64::INFINITY;
        }
        x.iter_mut().for_each(|v| *v /= norm);
    }
    x[n - 1].abs()
}

/// The `wanted` largest Ritz pairs of the tridiagonal T (`alpha`, `beta`, next β `b`) when all
/// have converged: (operator eigenvalue μ, eigenvector of T) in descending μ.
fn ritz(alpha: &[f64], beta: &[f64], b: f64, wanted: usize, steps: usize) -> Option<Vec<(f64, Vec<f64>)>> {
    let mut t = Mat::<f64>::zeros(steps, steps);
    for i in 0..steps {
        t[(i, i)] = alpha[i];
        if i + 1 < steps {
            t[(i + 1, i)] = beta[i];
            t[(i, i + 1)] = beta[i];
        }
    }
    let evd = t.self_adjoint_eigen(Side::Lower).ok()?;
    let s = evd.S();
    let u = evd.U();
    // Ascending eigenvalues: the wanted ones are the last `wanted`.
    let top = s[steps - 1].abs();
    let mut out = Vec::with_capacity(wanted);
    for r in (steps - wanted..steps).rev() {
        let residual = (b * u[(steps - 1, r)]).abs();
        if residual > TOLERANCE * top {
            return None;
        }
        out.push((s[r], (0..steps).map(|i| u[(i, r)]).collect()));
    }
    Some(out)
}

/// Eigenvalues of L (ascending, 0 first) and vectors: u0, then the Ritz vectors `Q s`.
fn assemble(found: Vec<(f64, Vec<f64>)>, q: &[Vec<f64>], u0: &[f64]) -> (Vec<f64>, Mat<f64>) {
    let n = u0.len();
    let mut w = Mat::<f64>::zeros(n, found.len() + 1);
    let mut values = Vec::with_capacity(found.len() + 1);
    w.col_mut(0).iter_mut().zip(u0).for_each(|(d, s)| *d = *s);
    values.push(0.0);
    for (c, (mu, s)) in found.iter().enumerate() {
        values.push((1.0 / mu - SHIFT).max(0.0));
        let mut col = vec![0.0f64; n];
        for (qk, &sk) in q.iter().zip(s) {
            col.iter_mut().zip(qk).for_each(|(x, &y)| *x += sk * y);
        }
        w.col_mut(c + 1).iter_mut().zip(&col).for_each(|(d, s)| *d = *s);
    }
    (values, w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{fixture, RawMesh, WeldedMesh};
    use crate::partition::partition;
    use crate::spectral::{local_graph, PatchBasis};

    #[test]
    fn matches_the_dense_decomposition_on_real_patches() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        for patch in partition(&adj, 500).patches.iter().take(3) {
            let nbrs = local_graph(patch, &adj);
            let sd: Vec<f64> = nbrs.iter().map(|r| (r.len().max(1) as f64).sqrt()).collect();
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
        let sd: Vec<f64> = nbrs.iter().map(|r| (r.len().max(1) as f64).sqrt()).collect();
        assert!(lowest(&nbrs, &sd, 30).is_none());
        let low = PatchBasis::compute_low(&all, &adj, 30).unwrap();
        let dense = PatchBasis::compute(&all, &adj).unwrap();
        assert_eq!(low.harmonics(), 30);
        for k in 0..30 {
            assert!((low.eigenvalues[k] - dense.eigenvalues[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn tridiagonal_estimates_match_the_full_decomposition() {
        let n = 40;
        let alpha: Vec<f64> = (0..n).map(|i| 2.0 + (i as f64 * 0.7).sin()).collect();
        let beta: Vec<f64> = (0..n - 1).map(|i| 0.5 + 0.3 * (i as f64 * 1.3).cos()).collect();
        let t = tridiagonal_matrix(&alpha, &beta);
        let evd = t.self_adjoint_eigen(Side::Lower).unwrap();
        let values = tridiagonal_eigenvalues(&alpha, &beta).unwrap();
        let top = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (r, &value) in values.iter().enumerate() {
            assert!((value - evd.S()[r]).abs() < 1e-12, "eigenvalue {r}");
            let last = last_component(&alpha, &beta, value, top);
            assert!((last - evd.U()[(n - 1, r)].abs()).abs() < 1e-6, "last entry of vector {r}");
        }
    }

    fn tridiagonal_matrix(alpha: &[f64], beta: &[f64]) -> Mat<f64> {
        let n = alpha.len();
        Mat::from_fn(n, n, |i, j| {
            if i == j {
                alpha[i]
            } else if i + 1 == j || j + 1 == i {
                beta[i.min(j)]
            } else {
                0.0
            }
        })
    }
}
