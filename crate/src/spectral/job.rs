//! A patch's basis as a job for another thread: everything the basis depends on (its local
//! neighbour lists and the harmonics wanted) packed as `u32`s, solved anywhere into a flat array,
//! and checked when it comes back. Whoever solves it, the basis has the same bits.

use super::basis::{local_graph, sqrt_degrees, PatchBasis};
use crate::error::{MeshmarkError, Result};
use crate::mesh::Adjacency;
use faer::Mat;

/// Everything a patch's basis depends on, packed as `u32`s for a worker: `[n, count, offsets
/// (n + 1), neighbours]` with `count` 0 for the full basis. A worker turns it into a flat basis
/// with [`PatchJob::solve`]; the main thread checks and installs it with [`PatchJob::install`].
#[derive(Debug, Clone, PartialEq)]
pub struct PatchJob {
    nbrs: Vec<Vec<usize>>,
    count: Option<usize>,
}

impl PatchJob {
    /// The job of the patch made of `vertices`, for `count` harmonics (`None`: all).
    pub fn new(vertices: &[u32], adj: &Adjacency, count: Option<usize>) -> PatchJob {
        PatchJob { nbrs: local_graph(vertices, adj), count }
    }

    /// The packed form.
    pub fn encode(&self) -> Vec<u32> {
        let n = self.nbrs.len();
        let mut out = Vec::with_capacity(3 + n + self.nbrs.iter().map(Vec::len).sum::<usize>());
        out.push(n as u32);
        out.push(self.count.map_or(0, |c| c as u32));
        let mut at = 0u32;
        out.push(0);
        for r in &self.nbrs {
            at += r.len() as u32;
            out.push(at);
        }
        for r in &self.nbrs {
            out.extend(r.iter().map(|&j| j as u32));
        }
        out
    }

    /// Unpacks a job, refusing anything that is not a well-formed symmetric neighbour list (a
    /// job comes from another realm, so it is checked before it sizes any allocation).
    pub fn decode(data: &[u32]) -> Result<PatchJob> {
        let bad = |m: &str| MeshmarkError::InvalidArgument(format!("patch job: {m}"));
        let (&n, rest) = data.split_first().ok_or_else(|| bad("empty"))?;
        let (&count, rest) = rest.split_first().ok_or_else(|| bad("no harmonic count"))?;
        let n = n as usize;
        if n == 0 || rest.len() < n + 1 {
            return Err(bad("vertex count does not match the data"));
        }
        let (offsets, list) = rest.split_at(n + 1);
        if offsets[0] != 0 || offsets.windows(2).any(|w| w[0] > w[1]) || offsets[n] as usize != list.len() {
            return Err(bad("row offsets do not match the neighbour list"));
        }
        let mut nbrs = Vec::with_capacity(n);
        for i in 0..n {
            let row: Vec<usize> =
                list[offsets[i] as usize..offsets[i + 1] as usize].iter().map(|&j| j as usize).collect();
            if row.iter().any(|&j| j >= n || j == i) {
                return Err(bad("a neighbour index is out of range"));
            }
            nbrs.push(row);
        }
        for (i, row) in nbrs.iter().enumerate() {
            if row.iter().any(|&j| nbrs[j].binary_search(&i).is_err()) {
                return Err(bad("the neighbour lists are not symmetric and sorted"));
            }
        }
        let count = if count == 0 { None } else { Some((count as usize).min(n)) };
        Ok(PatchJob { nbrs, count })
    }

    /// Vertices of the patch.
    pub fn len(&self) -> usize {
        self.nbrs.len()
    }

    /// True for a job with no vertices (never made by [`PatchJob::new`] from a real patch).
    pub fn is_empty(&self) -> bool {
        self.nbrs.is_empty()
    }

    /// Harmonics the finished basis holds.
    pub fn harmonics(&self) -> usize {
        self.count.unwrap_or(self.nbrs.len()).min(self.nbrs.len())
    }

    /// Computes the basis, flat (see [`PatchBasis::to_flat`]).
    pub fn solve(&self) -> Result<Vec<f64>> {
        Ok(PatchBasis::of_graph(Vec::new(), &self.nbrs, self.count)?.to_flat())
    }

    /// The basis of patch `vertices` from a flat result of [`PatchJob::solve`] of this job.
    pub fn install(&self, vertices: &[u32], flat: &[f64]) -> Result<PatchBasis> {
        let n = self.nbrs.len();
        let h = self.harmonics();
        if vertices.len() != n || flat.len() != h * (n + 1) || flat.iter().any(|x| !x.is_finite()) {
            return Err(MeshmarkError::InvalidArgument(format!(
                "patch basis: expected {} finite numbers for {n} vertices and {h} harmonics, got {}",
                h * (n + 1),
                flat.len()
            )));
        }
        let (values, vectors) = flat.split_at(h);
        let w = Mat::<f64>::from_fn(n, h, |i, k| vectors[k * n + i]);
        let sqrt_degree = sqrt_degrees(&self.nbrs);
        Ok(PatchBasis { vertices: vertices.to_vec(), eigenvalues: values.to_vec(), w, sqrt_degree })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;
    use crate::mesh::partition::partition;

    #[test]
    fn a_job_solved_elsewhere_gives_the_same_basis() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 500);
        for (patch, count) in [(&p.patches[0], Some(41)), (&p.patches[1], None)] {
            let job = PatchJob::new(patch, &adj, count);
            let again = PatchJob::decode(&job.encode()).unwrap();
            assert_eq!(again, job);
            let installed = job.install(patch, &again.solve().unwrap()).unwrap();
            let direct = match count {
                Some(c) => PatchBasis::compute_low(patch, &adj, c).unwrap(),
                None => PatchBasis::compute(patch, &adj).unwrap(),
            };
            assert_eq!(installed.w, direct.w);
            assert_eq!(installed.eigenvalues, direct.eigenvalues);
            assert_eq!(installed.sqrt_degree, direct.sqrt_degree);
        }
    }

    #[test]
    fn malformed_jobs_and_results_are_refused() {
        for bad in [&[][..], &[3, 0], &[2, 0, 0, 1, 1, 1], &[2, 0, 0, 1, 2, 1, 5]] {
            assert!(PatchJob::decode(bad).is_err(), "{bad:?}");
        }
        // Symmetric two-vertex patch decodes; a result of the wrong length does not install.
        let job = PatchJob::decode(&[2, 0, 0, 1, 2, 1, 0]).unwrap();
        assert!(job.install(&[0, 1], &[0.0; 3]).is_err());
        assert!(job.install(&[0, 1], &job.solve().unwrap()).is_ok());
        // A huge declared count cannot size an allocation.
        assert!(PatchJob::decode(&[u32::MAX, 0, 0]).is_err());
    }
}
