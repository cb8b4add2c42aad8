//! Sparse LDLᵀ factorisation of a patch's shifted Laplacian `L_sym + σI` and its solves, for the
//! shift-invert Lanczos steps: approximate-minimum-degree ordering (faer's AMD), then an
//! up-looking factorisation along the elimination tree, with the inertia it reveals. A patch has
//! a few hundred vertices, where a general solver's set-up and per-solve scratch allocation cost
//! as much as the arithmetic.

use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;

/// `P (L_sym + σI) Pᵀ = L D Lᵀ`: `L` unit lower triangular without its diagonal, stored twice,
/// by columns (row indices ascending) and by rows, so that both triangular solves gather (sum
/// into a register) rather than scatter, whose stores the next column's loads wait on.
#[derive(Debug, Clone)]
pub struct SparseLdl {
    /// `perm[k]`: the patch vertex that comes k-th in elimination order.
    perm: Vec<u32>,
    col_start: Vec<u32>,
    rows: Vec<u32>,
    values: Vec<f64>,
    /// Row k of L: `row_cols[row_start[k]..row_start[k + 1]]` with `row_values`, in the order
    /// the factorisation produced them.
    row_start: Vec<u32>,
    row_cols: Vec<u32>,
    row_values: Vec<f64>,
    diag: Vec<f64>,
    /// Negative pivots: by Sylvester's law, the eigenvalues of `L_sym` below `−σ`.
    negative: usize,
    /// The smallest pivot magnitude, how near the factorisation came to breaking down.
    smallest: f64,
}

impl SparseLdl {
    /// Factors `L_sym + shift·I` of the patch with neighbour lists `nbrs` and `sqrt_degree[i] =
    /// √deg(i)`, without pivoting: a negative shift inside the spectrum gives an indefinite
    /// matrix, whose factor the caller judges by [`SparseLdl::smallest_pivot`]. `None` when a
    /// pivot is zero to rounding (the matrix is singular) or AMD fails.
    pub fn shifted_laplacian(nbrs: &[Vec<usize>], sqrt_degree: &[f64], shift: f64) -> Option<SparseLdl> {
        let n = nbrs.len();
        let perm = ordering(nbrs)?;
        let mut inverse = vec![0u32; n];
        for (k, &v) in perm.iter().enumerate() {
            inverse[v as usize] = k as u32;
        }
        // Column k of the permuted matrix above the diagonal: (row, value) with row < k.
        let upper: Vec<Vec<(u32, f64)>> = perm
            .iter()
            .enumerate()
            .map(|(k, &v)| {
                let v = v as usize;
                let mut col: Vec<(u32, f64)> = nbrs[v]
                    .iter()
                    .filter(|&&u| u != v && (inverse[u] as usize) < k)
                    .map(|&u| (inverse[u], -1.0 / (sqrt_degree[v] * sqrt_degree[u])))
                    .collect();
                col.sort_unstable_by_key(|e| e.0);
                col
            })
            .collect();

        // Elimination tree and column counts: row k of L is the union of the tree paths from
        // each entry of the upper column k towards k.
        const NONE: u32 = u32::MAX;
        let mut parent = vec![NONE; n];
        let mut flag = vec![NONE; n];
        let mut counts = vec![0u32; n];
        for k in 0..n {
            flag[k] = k as u32;
            for &(i, _) in &upper[k] {
                let mut i = i as usize;
                while flag[i] != k as u32 {
                    if parent[i] == NONE {
                        parent[i] = k as u32;
                    }
                    counts[i] += 1;
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
            }
        }
        let mut col_start = Vec::with_capacity(n + 1);
        let mut total = 0u32;
        col_start.push(0);
        for &c in &counts {
            total = total.checked_add(c)?;
            col_start.push(total);
        }
        let mut f = SparseLdl {
            perm,
            col_start,
            rows: vec![0; total as usize],
            values: vec![0.0; total as usize],
            row_start: Vec::with_capacity(n + 1),
            row_cols: Vec::with_capacity(total as usize),
            row_values: Vec::with_capacity(total as usize),
            diag: vec![0.0; n],
            negative: 0,
            smallest: f64::INFINITY,
        };
        f.row_start.push(0);

        // Up-looking numeric factorisation: row k of L from a sparse triangular solve with the
        // rows above it, visiting row k's pattern in topological order.
        let mut filled = vec![0u32; n];
        let mut y = vec![0.0f64; n];
        let mut pattern = vec![0u32; n];
        flag.iter_mut().for_each(|x| *x = NONE);
        for k in 0..n {
            let mut top = n;
            flag[k] = k as u32;
            y[k] = 1.0 + shift;
            for &(i, a) in &upper[k] {
                y[i as usize] += a;
                let mut len = 0;
                let mut i = i as usize;
                while flag[i] != k as u32 {
                    pattern[len] = i as u32;
                    len += 1;
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
                while len > 0 {
                    len -= 1;
                    top -= 1;
                    pattern[top] = pattern[len];
                }
            }
            let mut d = y[k];
            y[k] = 0.0;
            for &i in &pattern[top..n] {
                let i = i as usize;
                let yi = y[i];
                y[i] = 0.0;
                let start = f.col_start[i] as usize;
                let end = start + filled[i] as usize;
                for p in start..end {
                    y[f.rows[p] as usize] -= f.values[p] * yi;
                }
                let l = yi / f.diag[i];
                d -= l * yi;
                f.rows[end] = k as u32;
                f.values[end] = l;
                filled[i] += 1;
                f.row_cols.push(i as u32);
                f.row_values.push(l);
            }
            f.row_start.push(f.row_cols.len() as u32);
            // A pivot zero to rounding means the matrix is singular, or the shift sits on an
            // eigenvalue (a positive definite matrix's pivots are at least its smallest one).
            if !(d.abs() > 1e-13 && d.is_finite()) {
                return None;
            }
            f.negative += usize::from(d < 0.0);
            f.smallest = f.smallest.min(d.abs());
            f.diag[k] = d;
        }
        Some(f)
    }

    /// Overwrites `x` with `(L_sym + σI)⁻¹ x`; `scratch` is resized as needed.
    pub fn solve(&self, x: &mut [f64], scratch: &mut Vec<f64>) {
        let n = self.diag.len();
        scratch.clear();
        scratch.extend(self.perm.iter().map(|&v| x[v as usize]));
        let y = &mut scratch[..n];
        for k in 0..n {
            let (s, e) = (self.row_start[k] as usize, self.row_start[k + 1] as usize);
            let mut v = y[k];
            for (&c, &l) in self.row_cols[s..e].iter().zip(&self.row_values[s..e]) {
                v -= l * y[c as usize];
            }
            y[k] = v;
        }
        for (v, d) in y.iter_mut().zip(&self.diag) {
            *v /= d;
        }
        for j in (0..n).rev() {
            let (s, e) = (self.col_start[j] as usize, self.col_start[j + 1] as usize);
            let mut v = y[j];
            for (&r, &l) in self.rows[s..e].iter().zip(&self.values[s..e]) {
                v -= l * y[r as usize];
            }
            y[j] = v;
        }
        for (&v, &value) in self.perm.iter().zip(y.iter()) {
            x[v as usize] = value;
        }
    }

    /// How many eigenvalues of `L_sym` lie below `−shift` (0 for a positive definite matrix).
    pub fn negative_pivots(&self) -> usize {
        self.negative
    }

    /// The smallest |pivot|: without pivoting, an indefinite factor is only as accurate as its
    /// pivots are far from 0.
    pub fn smallest_pivot(&self) -> f64 {
        self.smallest
    }

    /// Entries of `L` below the diagonal (the fill the ordering left).
    pub fn fill(&self) -> usize {
        self.rows.len()
    }
}

/// AMD elimination order of the patch graph (`perm[k]` = k-th vertex eliminated).
fn ordering(nbrs: &[Vec<usize>]) -> Option<Vec<u32>> {
    let n = nbrs.len();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx: Vec<u32> = Vec::with_capacity(nbrs.iter().map(Vec::len).sum());
    col_ptr.push(0u32);
    for (i, row) in nbrs.iter().enumerate() {
        let from = row_idx.len();
        row_idx.extend(row.iter().filter(|&&j| j != i).map(|&j| j as u32));
        row_idx[from..].sort_unstable();
        col_ptr.push(u32::try_from(row_idx.len()).ok()?);
    }
    let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
    let mut perm = vec![0u32; n];
    let mut perm_inv = vec![0u32; n];
    let mut mem = faer::dyn_stack::MemBuffer::new(amd::order_scratch::<u32>(n, row_idx.len()));
    let stack = faer::dyn_stack::MemStack::new(&mut mem);
    amd::order(&mut perm, &mut perm_inv, pattern, amd::Control::default(), stack).ok()?;
    Some(perm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;
    use crate::mesh::partition::partition;
    use crate::spectral::{local_graph, sqrt_degrees};

    /// Solves against real patches of the cow: the residual of `(L_sym + σI) x = b` at rounding.
    #[test]
    fn solves_shifted_laplacians_of_real_patches() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        for patch in partition(&adj, 500).patches.iter().take(4) {
            let nbrs = local_graph(patch, &adj);
            let sd = sqrt_degrees(&nbrs);
            let shift = 1e-3;
            let f = SparseLdl::shifted_laplacian(&nbrs, &sd, shift).expect("positive definite");
            assert!(f.fill() >= nbrs.iter().map(Vec::len).sum::<usize>() / 2, "L holds at least A's pattern");
            let b: Vec<f64> = (0..nbrs.len()).map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0).collect();
            let mut x = b.clone();
            f.solve(&mut x, &mut Vec::new());
            let worst = (0..nbrs.len())
                .map(|i| {
                    let ax = (1.0 + shift) * x[i] - nbrs[i].iter().map(|&j| x[j] / (sd[i] * sd[j])).sum::<f64>();
                    (ax - b[i]).abs()
                })
                .fold(0.0f64, f64::max);
            assert!(worst < 1e-10, "residual {worst:e}");
        }
    }

    /// A path graph with zero shift is singular: the factorisation must say so, not divide by 0.
    #[test]
    fn a_singular_matrix_is_refused() {
        let nbrs: Vec<Vec<usize>> =
            (0..6usize).map(|i| [i.wrapping_sub(1), i + 1].into_iter().filter(|&j| j < 6).collect()).collect();
        let sd: Vec<f64> = nbrs.iter().map(|r| (r.len() as f64).sqrt()).collect();
        assert!(SparseLdl::shifted_laplacian(&nbrs, &sd, 0.0).is_none());
        assert!(SparseLdl::shifted_laplacian(&nbrs, &sd, 1e-3).is_some());
    }
}
