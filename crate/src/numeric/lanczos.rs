//! The lowest eigenpairs of a patch's symmetric Laplacian `L_sym = I − D^{-1/2} A D^{-1/2}` by
//! shift-invert Lanczos, shifted into the wanted band, with a sparse LDLᵀ factor (whose inertia
//! says how many wanted pairs lie below the shift) and full reorthogonalisation: the robust
//! scheme needs a few dozen of a patch's hundreds of harmonics, and this costs a small share of a
//! full dense decomposition. Everything is fixed by the patch's connectivity (start vector, shift,
//! step schedule), so the same patch gives the same basis on every run and platform.

use crate::numeric::sparse_ldl::SparseLdl;
use crate::numeric::{lanes, tridiagonal};
use faer::Mat;

/// The shift sits at this multiple of `count / n`, inside the wanted band. A triangulated
/// surface's `count`-th eigenvalue of `L_sym` is close to `3 · count / n` (its counting function
/// grows linearly, as Weyl's law has it; 2.8–3.1 on the shared meshes' patches), so the shift
/// lands near 0.6 of the band's top, where the band's upper edge converges in about a quarter
/// fewer steps than from a shift below the whole spectrum (the wanted pairs then lie on both
/// ends of the operator's spectrum, the unwanted ones squeezed between).
const SHIFT_PER_HARMONIC: f64 = 1.75;

/// Shift of the fallback `(L_sym + σI)⁻¹`, below the whole spectrum: taken when the shift inside
/// the band overshoots it or gives a poorly conditioned factor.
const BELOW_SPECTRUM: f64 = 1e-3;

/// An indefinite factor (without pivoting) is trusted only while every pivot is this far from 0.
const SMALLEST_PIVOT: f64 = 1e-6;

/// A shift is abandoned once the operator's norm passes this, an eigenvalue of `L_sym` lying
/// within its inverse of the shift (1e-5; the pivots need not show it). The operator's
/// eigenvalue there dwarfs the wanted ones, and inverse iteration, whose offsets and clusters
/// scale with the largest, no longer separates them: one patch of Spot × 361 had an
/// eigenvalue 3e-8 from the shift, and Ritz vectors 9e-10 from orthogonal.
const LARGEST_OPERATOR_EIGENVALUE: f64 = 1e5;

/// Multiples of [`SHIFT_PER_HARMONIC`] tried in turn when a shift comes too near an eigenvalue,
/// before the shift below the spectrum: a few per cent of the shift is a fraction of the
/// eigenvalue spacing there, so a second eigenvalue that close is far less likely still.
const SHIFT_RETRIES: [f64; 3] = [1.0, 0.97, 1.03];

/// Ritz pairs count as converged when their residual is below this share of their Ritz value,
/// about twice the residual of the pair for `L_sym` itself.
const TOLERANCE: f64 = 1e-9;

/// The operator `(L_sym − sI)⁻¹` Lanczos runs on: its factor, the shift `s`, and how many wanted
/// eigenvalues lie below `s` (the operator's negative ones, the null vector's excluded).
struct Operator {
    factor: SparseLdl,
    shift: f64,
    below: usize,
}

impl Operator {
    /// The operator for the `wanted` harmonics after the null vector, shifted into their band
    /// (at `multiple` of [`SHIFT_PER_HARMONIC`]) when that gives a trustworthy factor with
    /// fewer than `wanted` eigenvalues below the shift, below the spectrum otherwise or when
    /// `multiple` is `None`.
    fn new(nbrs: &[Vec<usize>], sqrt_degree: &[f64], wanted: usize, multiple: Option<f64>) -> Option<Operator> {
        let inside = multiple.map(|m| m * SHIFT_PER_HARMONIC * (wanted + 1) as f64 / nbrs.len() as f64);
        if let Some(inside) = inside.filter(|&s| s > 0.0 && s < 1.0) {
            if let Some(factor) = SparseLdl::shifted_laplacian(nbrs, sqrt_degree, -inside) {
                let below = factor.negative_pivots();
                if factor.smallest_pivot() >= SMALLEST_PIVOT && below >= 1 && below <= wanted {
                    return Some(Operator { factor, shift: inside, below: below - 1 });
                }
            }
        }
        let factor = SparseLdl::shifted_laplacian(nbrs, sqrt_degree, BELOW_SPECTRUM)?;
        (factor.negative_pivots() == 0).then_some(Operator { factor, shift: -BELOW_SPECTRUM, below: 0 })
    }

    /// The eigenvalue of `L_sym` of the operator's eigenvalue `theta`.
    fn eigenvalue(&self, theta: f64) -> f64 {
        (self.shift + 1.0 / theta).max(0.0)
    }
}

/// Eigenvalues (ascending, the first 0) and eigenvectors (columns, orthonormal) of the `count`
/// lowest harmonics of a connected patch with neighbour lists `nbrs` and `sqrt_degree[i] =
/// √deg(i)`. `None` when the iteration cannot deliver them all (the start vector spans too small
/// an invariant subspace, or no convergence within the patch's dimension); the caller then uses
/// the dense decomposition.
pub fn lowest(nbrs: &[Vec<usize>], sqrt_degree: &[f64], count: usize) -> Option<(Vec<f64>, Mat<f64>)> {
    lowest_with(nbrs, sqrt_degree, count, &SHIFT_RETRIES)
}

/// [`lowest`], trying the shifts at `multiples` of [`SHIFT_PER_HARMONIC`] in turn.
fn lowest_with(
    nbrs: &[Vec<usize>],
    sqrt_degree: &[f64],
    count: usize,
    multiples: &[f64],
) -> Option<(Vec<f64>, Mat<f64>)> {
    if count == 0 || count >= nbrs.len() {
        return None;
    }
    let (u0, q0) = start_vectors(nbrs, sqrt_degree)?;
    let wanted = count - 1;
    let mut multiples = multiples.iter().map(|&m| Some(m)).chain(std::iter::once(None));
    loop {
        let op = Operator::new(nbrs, sqrt_degree, wanted, multiples.next()?)?;
        match iterate(&op, &u0, &q0, wanted) {
            Outcome::Found(basis) => return Some(basis),
            Outcome::Failed => return None,
            // The shift below the spectrum is never too close: its operator's norm is 1/σ.
            Outcome::TooClose if op.shift < 0.0 => return None,
            Outcome::TooClose => {}
        }
    }
}

/// The unit null vector `u0 = √d / ‖√d‖` and the unit start vector orthogonal to it, or `None`
/// when connectivity gives no start vector (every vertex alike).
fn start_vectors(nbrs: &[Vec<usize>], sqrt_degree: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = nbrs.len();
    // The null vector √d is known exactly; deflating it leaves count − 1 pairs to find. It is
    // the first column of the block every new vector is orthogonalised against.
    let norm = sqrt_degree.iter().map(|s| s * s).sum::<f64>().sqrt();
    let u0: Vec<f64> = sqrt_degree.iter().map(|s| s / norm).collect();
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
    (normalize(&mut q0) >= 1e-8 * (n as f64).sqrt()).then_some((u0, q0))
}

/// How one Lanczos run ended.
enum Outcome {
    /// The eigenvalues and vectors, as [`lowest`] returns them.
    Found((Vec<f64>, Mat<f64>)),
    /// The shift lies too near an eigenvalue (see [`LARGEST_OPERATOR_EIGENVALUE`]).
    TooClose,
    /// A breakdown, or no convergence within the patch's dimension.
    Failed,
}

/// Lanczos on `op` from the unit vector `q0` (orthogonal to the null vector `u0`) until the
/// `wanted` pairs after the null vector have converged.
fn iterate(op: &Operator, u0: &[f64], q0: &[f64], wanted: usize) -> Outcome {
    let n = u0.len();
    // Wanted pairs at the operator's top: the eigenvalues just above the shift.
    let above = wanted - op.below;
    let max_steps = n - 1;
    // Column 0 is u0 and column j + 1 the Lanczos vector q_j, in one column-major block that the
    // reorthogonalisation streams with the vector kernels.
    let mut block: Vec<f64> = Vec::with_capacity(n * (3 * (wanted + 1)).min(n + 1));
    block.extend_from_slice(u0);
    block.extend_from_slice(q0);
    let mut alpha: Vec<f64> = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let mut v = vec![0.0f64; n];
    let mut scratch = Vec::with_capacity(n);
    // Convergence is tested every other step from here: a failing test costs O(steps), far less
    // than a step, and no patch of the shared meshes converges sooner.
    let first_test = (3 * wanted / 2).min(max_steps);
    for j in 0..max_steps {
        let qj = &block[(j + 1) * n..(j + 2) * n];
        v.copy_from_slice(qj);
        op.factor.solve(&mut v, &mut scratch);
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
        // A breakdown means the start vector spans an invariant subspace: on a symmetric patch,
        // one that misses every eigenvector of another symmetry class, so the pairs found need
        // not be the lowest (the cube's are not). The dense decomposition answers instead.
        // (After n − 1 steps the space is all of u0's complement, and b is rounding.)
        let whole = steps == max_steps;
        if !whole && b < 1e-12 * a.abs().max(f64::MIN_POSITIVE) {
            return Outcome::Failed;
        }
        let test = (steps >= first_test && steps % 2 == 0) || whole;
        // An eigenvalue that close to the shift dominates the operator, so T shows it within a
        // few steps, as power iteration would; T's extreme eigenvalues only grow outwards with
        // the steps, so one more look before the Ritz pairs are taken catches the rest.
        if steps == 8 && too_close(&alpha, &beta) {
            return Outcome::TooClose;
        }
        if test && steps >= wanted && (whole || edge_converged(&alpha, &beta, b, above)) {
            if too_close(&alpha, &beta) {
                return Outcome::TooClose;
            }
            if let Some(found) = ritz(&alpha, &beta, b, op.below, above) {
                return Outcome::Found(assemble(found, &block[n..(steps + 1) * n], u0, op));
            }
        }
        beta.push(b);
        block.extend_from_slice(&v);
    }
    Outcome::Failed
}

/// Whether T (`alpha`, `beta`) already has an eigenvalue beyond [`LARGEST_OPERATOR_EIGENVALUE`]:
/// its two extreme ones, coarsely, by bisection.
fn too_close(alpha: &[f64], beta: &[f64]) -> bool {
    let steps = alpha.len();
    let e = &beta[..steps - 1];
    let extreme = |k| tridiagonal::kth_eigenvalue(alpha, e, k, 1e-3).abs();
    extreme(0).max(extreme(steps - 1)) > LARGEST_OPERATOR_EIGENVALUE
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

/// Whether a Ritz pair (value `theta`, last vector entry `last`) has converged, with next β `b`.
fn converged(theta: f64, last: f64, b: f64) -> bool {
    (b * last).abs() <= TOLERANCE * theta.abs()
}

/// Whether the last wanted Ritz pair at the top (the `above`-th largest of T, nearest the unwanted
/// part of the spectrum and so the last to converge) has: its value by bisection, coarse (the
/// vector's last entry hardly depends on it), and that entry by inverse iteration, O(steps).
fn edge_converged(alpha: &[f64], beta: &[f64], b: f64, above: usize) -> bool {
    let steps = alpha.len();
    if above == 0 {
        return true;
    }
    let e = &beta[..steps - 1];
    let theta = tridiagonal::kth_eigenvalue(alpha, e, steps - above, 1e-9);
    let scale = alpha.iter().fold(0.0f64, |m, a| m.max(a.abs())).max(f64::MIN_POSITIVE);
    converged(theta, tridiagonal::last_component(alpha, e, theta, scale), b)
}

/// The wanted Ritz pairs of T (`alpha`, `beta`, next β `b`), the `below` smallest and the
/// `above` largest, when every one has converged and sits on its side of 0: (operator
/// eigenvalue, eigenvector of T).
fn ritz(alpha: &[f64], beta: &[f64], b: f64, below: usize, above: usize) -> Option<Vec<(f64, Vec<f64>)>> {
    let steps = alpha.len();
    let pairs = tridiagonal::extreme_pairs(alpha, &beta[..steps - 1], below, above)?;
    let sides = pairs.iter().enumerate().all(|(i, (theta, _))| (i < above) == (*theta > 0.0));
    (sides && pairs.iter().all(|(theta, s)| converged(*theta, s[steps - 1], b))).then_some(pairs)
}

/// Eigenvalues of L (ascending, 0 first) and vectors: u0, then the Ritz vectors `Q s` (`q` the
/// Lanczos vectors, column-major) in ascending eigenvalue.
fn assemble(mut found: Vec<(f64, Vec<f64>)>, q: &[f64], u0: &[f64], op: &Operator) -> (Vec<f64>, Mat<f64>) {
    let n = u0.len();
    let cols: Vec<&[f64]> = q.chunks_exact(n).collect();
    // Ascending λ = s + 1/θ is descending θ on each side of the shift: the bottom end (θ < 0,
    // below the shift) reversed, then the top end as found.
    let above = found.len() - op.below;
    found[above..].reverse();
    found.rotate_left(above);
    let mut w = Mat::<f64>::zeros(n, found.len() + 1);
    let mut values = Vec::with_capacity(found.len() + 1);
    w.col_mut(0).iter_mut().zip(u0).for_each(|(d, s)| *d = *s);
    values.push(0.0);
    let mut col = vec![0.0f64; n];
    for (c, (theta, s)) in found.iter().enumerate() {
        values.push(op.eigenvalue(*theta));
        col.iter_mut().for_each(|x| *x = 0.0);
        lanes::combine(&mut col, &cols, s);
        w.col_mut(c + 1).iter_mut().zip(&col).for_each(|(d, s)| *d = *s);
    }
    (values, w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;
    use crate::mesh::partition::partition;
    use crate::mesh::{RawMesh, WeldedMesh};
    use crate::spectral::{local_graph, sqrt_degrees, PatchBasis};

    /// The first `count` pairs (`values`, columns of `w`) are the dense decomposition's: the
    /// same eigenvalues, and each vector its dense twin up to sign.
    fn assert_dense_pairs(values: &[f64], w: &Mat<f64>, dense: &PatchBasis, count: usize) {
        for k in 0..count {
            assert!((values[k] - dense.eigenvalues[k]).abs() < 1e-9, "λ{k}");
            let d: f64 = (0..w.nrows()).map(|i| w[(i, k)] * dense.w[(i, k)]).sum();
            assert!((d.abs() - 1.0).abs() < 1e-8, "vector {k}: |dot| {d}");
        }
    }

    #[test]
    fn matches_the_dense_decomposition_on_real_patches() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        for patch in partition(&adj, 500).patches.iter().take(3) {
            let nbrs = local_graph(patch, &adj);
            let sd = sqrt_degrees(&nbrs);
            let (values, w) = lowest(&nbrs, &sd, 41).expect("converges");
            let dense = PatchBasis::compute(patch, &adj).unwrap();
            assert_dense_pairs(&values, &w, &dense, 41);
            for k in 0..41 {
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
            let count = crate::schemes::robust::params::harmonics_needed(patch.len(), p.patches.len());
            assert!(count * 5 > patch.len(), "a widened band");
            assert!(count * crate::spectral::LANCZOS_MAX_SHARE <= patch.len(), "Lanczos is the path taken");
            let nbrs = local_graph(patch, &adj);
            let sd = sqrt_degrees(&nbrs);
            let (values, w) = lowest(&nbrs, &sd, count).expect("converges");
            let dense = PatchBasis::compute(patch, &adj).unwrap();
            assert_dense_pairs(&values, &w, &dense, count);
        }
    }

    /// The shift estimated from `count / n` lands inside the band on real patches, and the
    /// factor's inertia counts exactly the eigenvalues below it.
    #[test]
    fn the_shift_sits_inside_the_band_of_real_patches() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 500);
        for patch in &p.patches {
            let count = crate::schemes::robust::params::harmonics_needed(patch.len(), p.patches.len());
            let nbrs = local_graph(patch, &adj);
            let op = Operator::new(&nbrs, &sqrt_degrees(&nbrs), count - 1, Some(1.0)).unwrap();
            assert!(op.shift > 0.0, "shifted into the band");
            let dense = PatchBasis::compute(patch, &adj).unwrap();
            let below = dense.eigenvalues[1..].iter().filter(|&&l| l < op.shift).count();
            assert_eq!(op.below, below);
            assert!(op.below >= (count - 1) / 3 && op.below < count - 1, "{} of {}", op.below, count - 1);
        }
    }

    /// A shift placed on an eigenvalue (5e-6 above one of the cow's, close enough for the
    /// operator's norm to pass the limit, not so close that a pivot shows it) must be noticed
    /// by the run, and the next shift must give the exact pairs.
    #[test]
    fn a_shift_on_an_eigenvalue_is_moved() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 500);
        let patch = &p.patches[0];
        let count = crate::schemes::robust::params::harmonics_needed(patch.len(), p.patches.len());
        let nbrs = local_graph(patch, &adj);
        let sd = sqrt_degrees(&nbrs);
        let dense = PatchBasis::compute(patch, &adj).unwrap();
        let n = patch.len();
        let multiple = |lambda: f64| lambda * n as f64 / (SHIFT_PER_HARMONIC * count as f64);
        // The first eigenvalue of the band's middle whose shifted factor the pivots let through.
        let (on, op) = (count / 3..count - 2)
            .map(|k| multiple(dense.eigenvalues[k] + 5e-6))
            .find_map(|m| Operator::new(&nbrs, &sd, count - 1, Some(m)).filter(|op| op.shift > 0.0).map(|op| (m, op)))
            .expect("a shift near an eigenvalue with a trusted factor");
        let (u0, q0) = start_vectors(&nbrs, &sd).unwrap();
        assert!(matches!(iterate(&op, &u0, &q0, count - 1), Outcome::TooClose));
        let (values, w) = lowest_with(&nbrs, &sd, count, &[on, 1.0]).expect("the second shift converges");
        assert_eq!(values, lowest(&nbrs, &sd, count).unwrap().0, "the same run as the usual first shift");
        assert_dense_pairs(&values, &w, &dense, count);
    }

    /// A path (with one chord, so it has no mirror symmetry) has far fewer low eigenvalues than a
    /// surface: the estimated shift overshoots the band, and the operator shifted below the
    /// spectrum must still give the exact lowest pairs.
    #[test]
    fn an_overshooting_shift_falls_back_below_the_spectrum() {
        let n = 300usize;
        let mut nbrs: Vec<Vec<usize>> =
            (0..n).map(|i| [i.wrapping_sub(1), i + 1].into_iter().filter(|&j| j < n).collect()).collect();
        nbrs[0].push(2);
        nbrs[2].insert(0, 0);
        let sd = sqrt_degrees(&nbrs);
        let count = 60;
        let op = Operator::new(&nbrs, &sd, count - 1, Some(1.0)).unwrap();
        assert!(op.shift < 0.0 && op.below == 0, "below the spectrum");
        let (values, w) = lowest(&nbrs, &sd, count).expect("converges");
        let dense = PatchBasis::of_graph((0..n as u32).collect(), &nbrs, None).unwrap();
        assert_dense_pairs(&values, &w, &dense, count);
    }

    /// The cube's start vector shares its symmetry, so Krylov spaces break down before reaching
    /// the lowest non-trivial pair: Lanczos must refuse rather than return the wrong harmonics.
    #[test]
    fn a_breakdown_is_refused() {
        let m = fixture("BoxTextured.glb");
        let adj = m.adjacency();
        let all: Vec<u32> = (0..adj.len() as u32).collect();
        let nbrs = local_graph(&all, &adj);
        assert_eq!(nbrs.len(), 8);
        assert!(lowest(&nbrs, &sqrt_degrees(&nbrs), 2).is_none());
        let low = PatchBasis::compute_low(&all, &adj, 2).unwrap();
        let dense = PatchBasis::compute(&all, &adj).unwrap();
        assert!((low.eigenvalues[1] - dense.eigenvalues[1]).abs() < 1e-12);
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
