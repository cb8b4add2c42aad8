//! Eigenpairs of the small symmetric tridiagonal matrices Lanczos builds: all eigenvalues by
//! implicit QL, one eigenvalue by bisection, and the vectors of a chosen few by inverse iteration,
//! each O(size) or O(size²), so convergence can be tested often without a dense decomposition.
//! A matrix is its diagonal `d` and off-diagonal `e` (`e.len() + 1 == d.len()`).

use crate::numeric::lanes;

/// Eigenvalues, ascending, by implicit QL with Wilkinson shifts (no vectors); `None` if it does
/// not converge.
pub fn eigenvalues(d: &[f64], e: &[f64]) -> Option<Vec<f64>> {
    let n = d.len();
    let mut d = d.to_vec();
    let mut e: Vec<f64> = e.iter().copied().chain(std::iter::once(0.0)).collect();
    // The library's hypot guards against overflow at many times the cost; the entries here are
    // bounded (Lanczos on (L + σI)⁻¹ gives |x| ≤ 1/σ), so √(x² + y²) is safe.
    let radius = |x: f64, y: f64| (x * x + y * y).sqrt();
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
            let mut r = radius(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut i = m;
            let mut underflow = false;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let bb = c * e[i];
                r = radius(f, g);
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

/// An interval holding every eigenvalue: the union of the Gershgorin discs.
fn gershgorin(d: &[f64], e: &[f64]) -> (f64, f64) {
    let n = d.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let r = if i > 0 { e[i - 1].abs() } else { 0.0 } + if i + 1 < n { e[i].abs() } else { 0.0 };
        lo = lo.min(d[i] - r);
        hi = hi.max(d[i] + r);
    }
    (lo, hi)
}

/// The `k`-th smallest eigenvalue (0-based) by bisection on Sturm counts, to `relative` times
/// the matrix's norm (never finer than rounding allows).
///
/// Each pass over the matrix takes two bisection steps: it counts at the midpoint and at both
/// midpoints the next step could pick, as three interleaved recurrences. A count is a chain of
/// divisions, each waiting on the last, so three chains cost about what one does; the points and
/// decisions are exactly those of one step at a time, so the result is too.
pub fn kth_eigenvalue(d: &[f64], e: &[f64], k: usize, relative: f64) -> f64 {
    let n = d.len();
    let (mut lo, mut hi) = gershgorin(d, e);
    let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
    let pivmin = f64::MIN_POSITIVE.max(f64::EPSILON * f64::EPSILON * scale);
    let e2: Vec<f64> = e.iter().map(|x| x * x).collect();
    // Eigenvalues below each x: the negative pivots of the LDLᵀ factorisation of T − xI.
    let below = |x: [f64; 3]| {
        let mut count = [0usize; 3];
        let mut q = [1.0f64; 3];
        for i in 0..n {
            for j in 0..3 {
                let off = if i > 0 { e2[i - 1] / q[j] } else { 0.0 };
                q[j] = d[i] - x[j] - off;
                if q[j].abs() < pivmin {
                    q[j] = -pivmin;
                }
                if q[j] < 0.0 {
                    count[j] += 1;
                }
            }
        }
        count
    };
    let width = relative.max(2.0 * f64::EPSILON) * scale;
    let done = |lo: f64, hi: f64, mid: f64| hi - lo <= width || mid <= lo || mid >= hi;
    let mut steps = 0;
    while steps < 200 {
        let mid = 0.5 * (lo + hi);
        if done(lo, hi, mid) {
            break;
        }
        let [at_mid, at_low, at_high] = below([mid, 0.5 * (lo + mid), 0.5 * (mid + hi)]);
        let went_low = at_mid > k;
        if went_low {
            hi = mid;
        } else {
            lo = mid;
        }
        steps += 1;
        // The second step's midpoint is one of the two counted above, bit for bit.
        let mid = 0.5 * (lo + hi);
        if steps == 200 || done(lo, hi, mid) {
            break;
        }
        if (if went_low { at_low } else { at_high }) > k {
            hi = mid;
        } else {
            lo = mid;
        }
        steps += 1;
    }
    0.5 * (lo + hi)
}

/// `T − θI = P L U` by Gaussian elimination with partial pivoting (U with two superdiagonals),
/// tiny pivots replaced so every solve is defined.
pub struct ShiftedLu {
    u0: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
    l: Vec<f64>,
    swap: Vec<bool>,
}

impl ShiftedLu {
    /// Factors `T − θI`; pivots smaller than `tiny` become `tiny`.
    pub fn new(d: &[f64], e: &[f64], theta: f64, tiny: f64) -> ShiftedLu {
        let n = d.len();
        let mut f =
            ShiftedLu { u0: vec![0.0; n], u1: vec![0.0; n], u2: vec![0.0; n], l: vec![0.0; n], swap: vec![false; n] };
        let mut diag = d[0] - theta;
        let mut sup = if n > 1 { e[0] } else { 0.0 };
        for i in 0..n {
            if i + 1 == n {
                f.u0[i] = if diag.abs() < tiny { tiny } else { diag };
                break;
            }
            let below = e[i];
            let next_diag = d[i + 1] - theta;
            let next_sup = if i + 2 < n { e[i + 1] } else { 0.0 };
            if below.abs() > diag.abs() {
                f.swap[i] = true;
                f.u0[i] = below;
                f.u1[i] = next_diag;
                f.u2[i] = next_sup;
                let m = diag / below;
                f.l[i] = m;
                diag = sup - m * next_diag;
                sup = -m * next_sup;
            } else {
                let pivot = if diag.abs() < tiny { tiny } else { diag };
                f.u0[i] = pivot;
                f.u1[i] = sup;
                let m = below / pivot;
                f.l[i] = m;
                diag = next_diag - m * sup;
                sup = next_sup;
            }
        }
        f
    }

    /// Overwrites `x` with `(T − θI)⁻¹ x`.
    pub fn solve(&self, x: &mut [f64]) {
        let n = x.len();
        for i in 0..n.saturating_sub(1) {
            if self.swap[i] {
                x.swap(i, i + 1);
            }
            x[i + 1] -= self.l[i] * x[i];
        }
        for i in (0..n).rev() {
            let mut v = x[i];
            if i + 1 < n {
                v -= self.u1[i] * x[i + 1];
            }
            if i + 2 < n {
                v -= self.u2[i] * x[i + 2];
            }
            x[i] = v / self.u0[i];
        }
    }
}

/// Eigenvalues of T closer than this share of ‖T‖ form a cluster whose inverse-iteration vectors
/// are kept orthogonal to each other (LAPACK's `stein` uses the same bound).
const CLUSTER: f64 = 1e-3;

/// Solves per vector. With an eigenvalue accurate to rounding the first solve already lands near
/// its vector, but the fixed start vector can hold little of it (1e-4 of a Lanczos matrix's
/// vector was seen), and what the neighbours keep shrinks only by the shift's offset over the
/// gap per solve: two solves left vectors 4e-10 from orthogonal, three leave them at rounding.
/// Inside a cluster the third also removes what each orthogonalisation stirred back in.
const SOLVES: usize = 3;

/// A fixed start vector with no structure that could leave it orthogonal to an eigenvector.
fn start(n: usize) -> Vec<f64> {
    (0..n).map(|i| 1.0 + 0.5 * ((i as f64 + 1.0) * 0.618_033_988_749_895).fract()).collect()
}

/// Unit eigenvector of T for its eigenvalue `theta` by inverse iteration, orthogonalised against
/// the vectors of `cluster` (pairs with eigenvalues within [`CLUSTER`] of it); `None` if the solve breaks down.
fn vector(d: &[f64], e: &[f64], theta: f64, scale: f64, cluster: &[(f64, Vec<f64>)]) -> Option<Vec<f64>> {
    let tiny = f64::EPSILON * scale;
    let lu = ShiftedLu::new(d, e, theta + 1e-10 * scale, tiny);
    let mut x = start(d.len());
    for _ in 0..SOLVES {
        lu.solve(&mut x);
        for (_, y) in cluster {
            let c = lanes::dot(&x, y);
            lanes::subtract(&mut x, &[y], &[c]);
        }
        let len = lanes::norm(&x);
        if !(len.is_finite() && len > 0.0) {
            return None;
        }
        x.iter_mut().for_each(|v| *v /= len);
    }
    Some(x)
}

/// |last entry| of the unit eigenvector for `theta`: what Lanczos needs to bound a Ritz pair's
/// residual. `INFINITY` when the solve breaks down.
pub fn last_component(d: &[f64], e: &[f64], theta: f64, scale: f64) -> f64 {
    vector(d, e, theta, scale, &[]).map_or(f64::INFINITY, |x| x[x.len() - 1].abs())
}

/// The `low` smallest and the `high` largest eigenpairs: the largest first, descending, then the
/// smallest, ascending, as (eigenvalue, unit vector). The values come from [`eigenvalues`] and
/// the vectors by inverse iteration, orthogonal within clusters; the two ends are kept apart as
/// clusters of their own. `None` if QL or a solve fails, or `low + high` exceeds the matrix's
/// size.
pub fn extreme_pairs(d: &[f64], e: &[f64], low: usize, high: usize) -> Option<Vec<(f64, Vec<f64>)>> {
    let n = d.len();
    if low + high > n {
        return None;
    }
    let values = eigenvalues(d, e)?;
    let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    let mut out: Vec<(f64, Vec<f64>)> = Vec::with_capacity(low + high);
    // Walking inwards from one end (`sign` +1 from the top, −1 from the bottom), a value starts
    // a new cluster when it is far from the last.
    let walk = |order: &mut dyn Iterator<Item = usize>, sign: f64, out: &mut Vec<(f64, Vec<f64>)>| {
        let mut cluster_from = out.len();
        let mut previous = sign * f64::INFINITY;
        for r in order {
            let mut theta = values[r];
            if sign * (previous - theta) > CLUSTER * scale {
                cluster_from = out.len();
            } else if sign * (previous - theta) < 10.0 * f64::EPSILON * scale {
                // Equal to rounding: moved apart so the two solves differ (as `stein` does).
                theta = previous - sign * 10.0 * f64::EPSILON * scale;
            }
            previous = theta;
            let x = vector(d, e, theta, scale, &out[cluster_from..])?;
            out.push((values[r], x));
        }
        Some(())
    };
    walk(&mut (n - high..n).rev(), 1.0, &mut out)?;
    walk(&mut (0..low), -1.0, &mut out)?;
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, Side};

    fn matrix(d: &[f64], e: &[f64]) -> Mat<f64> {
        let n = d.len();
        Mat::from_fn(n, n, |i, j| {
            if i == j {
                d[i]
            } else if i + 1 == j || j + 1 == i {
                e[i.min(j)]
            } else {
                0.0
            }
        })
    }

    /// `isolated`: every eigenvalue simple, so the vectors are unique up to sign.
    fn check(d: &[f64], e: &[f64], isolated: bool) {
        let n = d.len();
        let t = matrix(d, e);
        let evd = t.self_adjoint_eigen(Side::Lower).unwrap();
        let values = eigenvalues(d, e).unwrap();
        let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (r, &value) in values.iter().enumerate() {
            assert!((value - evd.S()[r]).abs() < 1e-12, "eigenvalue {r}");
            assert!((kth_eigenvalue(d, e, r, 0.0) - value).abs() < 1e-12, "bisection {r}");
            let last = last_component(d, e, value, scale);
            assert!(!isolated || (last - evd.U()[(n - 1, r)].abs()).abs() < 1e-6, "last entry of vector {r}");
        }
        let pairs = extreme_pairs(d, e, 0, n).unwrap();
        for (a, (mu, x)) in pairs.iter().enumerate() {
            assert!((mu - evd.S()[n - 1 - a]).abs() < 1e-12);
            let residual =
                (0..n).map(|i| ((0..n).map(|k| t[(i, k)] * x[k]).sum::<f64>() - mu * x[i]).powi(2)).sum::<f64>().sqrt();
            assert!(residual < 1e-10, "pair {a}: residual {residual:e}");
            for (b, (_, y)) in pairs.iter().enumerate().take(a) {
                let o: f64 = x.iter().zip(y).map(|(p, q)| p * q).sum();
                assert!(o.abs() < 1e-10, "pairs {a} and {b}: dot {o:e}");
            }
        }
    }

    #[test]
    fn pairs_match_the_dense_decomposition() {
        let d: Vec<f64> = (0..40).map(|i| 2.0 + (i as f64 * 0.7).sin()).collect();
        let e: Vec<f64> = (0..39).map(|i| 0.5 + 0.3 * (i as f64 * 1.3).cos()).collect();
        check(&d, &e, true);
    }

    /// Two mirrored copies of one block joined by a tiny coupling: every eigenvalue comes in a
    /// pair equal to about 1e-13, where inverse iteration alone would return one vector twice.
    #[test]
    fn clustered_pairs_stay_orthogonal() {
        let half: Vec<f64> = (0..15).map(|i| 1.0 + (i as f64 * 0.9).cos()).collect();
        let off: Vec<f64> = (0..14).map(|i| 0.4 + 0.1 * (i as f64).sin()).collect();
        let d: Vec<f64> = half.iter().chain(half.iter().rev()).copied().collect();
        let mut e = off.clone();
        e.push(1e-13);
        e.extend(off.iter().rev());
        check(&d, &e, false);
    }

    /// Bisection one step at a time, as `kth_eigenvalue` did before it took two per pass.
    fn one_step_bisection(d: &[f64], e: &[f64], k: usize, relative: f64) -> f64 {
        let n = d.len();
        let (mut lo, mut hi) = gershgorin(d, e);
        let scale = lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
        let pivmin = f64::MIN_POSITIVE.max(f64::EPSILON * f64::EPSILON * scale);
        let below = |x: f64| {
            let mut count = 0;
            let mut q = 1.0f64;
            for i in 0..n {
                let off = if i > 0 { e[i - 1] * e[i - 1] / q } else { 0.0 };
                q = d[i] - x - off;
                if q.abs() < pivmin {
                    q = -pivmin;
                }
                if q < 0.0 {
                    count += 1;
                }
            }
            count
        };
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if hi - lo <= relative.max(2.0 * f64::EPSILON) * scale || mid <= lo || mid >= hi {
                break;
            }
            if below(mid) > k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Two steps per pass must land on the very bits one step at a time gives, at the
    /// tolerances Lanczos uses and at full precision, on plain and clustered spectra.
    #[test]
    fn bisection_gives_the_bits_of_one_step_at_a_time() {
        let cases: Vec<(Vec<f64>, Vec<f64>)> = vec![
            (
                (0..40).map(|i| 2.0 + (i as f64 * 0.7).sin()).collect(),
                (0..39).map(|i| 0.5 + 0.3 * (i as f64 * 1.3).cos()).collect(),
            ),
            (
                (0..97).map(|i| 1e3 / (1.0 + i as f64)).collect(),
                (0..96).map(|i| 1e2 * (i as f64 * 0.37).sin()).collect(),
            ),
            (vec![1.0; 30], vec![1e-13; 29]),
            (vec![5.0], vec![]),
        ];
        for (d, e) in &cases {
            for k in 0..d.len() {
                for relative in [1e-9, 1e-3, 0.0] {
                    let (a, b) = (kth_eigenvalue(d, e, k, relative), one_step_bisection(d, e, k, relative));
                    assert_eq!(a.to_bits(), b.to_bits(), "n {} k {k} relative {relative}: {a} vs {b}", d.len());
                }
            }
        }
    }
}
