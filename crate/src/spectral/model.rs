//! A mesh prepared for watermarking: welded mesh, adjacency, partition into patches and each
//! patch's spectral basis. Built once per mesh and shared by every scheme (and by batch embeds);
//! the bases may be computed here or, patch by patch, by workers ([`ModelPlan`]).

use super::basis::{local_graph, PatchBasis};
use super::job::PatchJob;
use crate::error::{MeshmarkError, Result};
use crate::mesh::partition::{partition, Partition, Ties};
use crate::mesh::{Adjacency, WeldedMesh};

/// Default patch size, the seed's (Cayre et al. used about 500 vertices per patch).
pub const DEFAULT_PATCH_SIZE: usize = 500;

/// A welded mesh with its patches and their full spectral bases.
#[derive(Debug, Clone)]
pub struct Model {
    /// The welded mesh.
    pub mesh: WeldedMesh,
    /// Its vertex adjacency.
    pub adjacency: Adjacency,
    /// Its patches.
    pub partition: Partition,
    /// One basis per patch, in patch order.
    pub bases: Vec<PatchBasis>,
    patch_size: usize,
    harmonics: Harmonics,
    /// The same mesh under the legacy structure, for reads of marks made with it.
    legacy: Option<Box<Legacy>>,
    /// Whether colour refinement leaves ties, and the other patch orders a turned copy can
    /// have: found the first time a read asks, and kept for the reads under other keys.
    tied: std::sync::OnceLock<bool>,
    turned: std::sync::OnceLock<Vec<Vec<usize>>>,
}

/// A mesh welded with [`Structure::Legacy`](crate::mesh::Structure::Legacy), decomposed the first
/// time a read needs it (most reads find the mark under the current structure or are of meshes
/// marked with it), with the patch size and harmonics of the model it belongs to, and kept for
/// the next.
#[derive(Debug, Clone)]
struct Legacy {
    mesh: WeldedMesh,
    model: std::sync::OnceLock<Option<Model>>,
}

impl Legacy {
    fn new(mesh: WeldedMesh) -> Box<Legacy> {
        Box::new(Legacy { mesh, model: std::sync::OnceLock::new() })
    }
}

/// Harmonics to keep per patch: `harmonics(n, patches)` for a patch of `n` vertices in a mesh
/// of `patches` patches; `None` keeps every harmonic.
pub type Harmonics = Option<fn(usize, usize) -> usize>;

/// Patches whose bases [`ModelPlan::compute_missing`] makes room for at once.
const RESERVE_BATCH: usize = 64;

/// A model whose partition is done and whose bases are still to come: each patch's
/// [`PatchJob`] can be solved anywhere (a worker, another wasm instance) and installed here;
/// [`ModelPlan::finish`] computes whatever is still missing. The result is the same bits
/// whoever computed each basis.
#[derive(Debug)]
pub struct ModelPlan {
    mesh: WeldedMesh,
    adjacency: Adjacency,
    partition: Partition,
    counts: Vec<Option<usize>>,
    bases: Vec<Option<PatchBasis>>,
    patch_size: usize,
    harmonics: Harmonics,
    legacy: Option<Box<Legacy>>,
}

impl ModelPlan {
    /// Partitions the mesh into patches of about `patch_size` vertices.
    pub fn new(mesh: WeldedMesh, patch_size: usize, harmonics: Harmonics) -> ModelPlan {
        let adjacency = mesh.adjacency();
        let partition = partition(&adjacency, patch_size);
        let total = partition.patches.len();
        let counts = partition.patches.iter().map(|p| harmonics.map(|h| h(p.len(), total))).collect();
        let bases = vec![None; total];
        ModelPlan { mesh, adjacency, partition, counts, bases, patch_size, harmonics, legacy: None }
    }

    /// Keeps `mesh`, the same raw mesh welded with the legacy structure, beside this one: the
    /// finished model reads marks made with it too ([`Model::legacy`]). A proxy has one
    /// structure only, and is not given one.
    pub fn with_legacy(mut self, mesh: WeldedMesh) -> ModelPlan {
        self.legacy = Some(Legacy::new(mesh));
        self
    }

    /// Number of patches.
    pub fn patch_count(&self) -> usize {
        self.bases.len()
    }

    /// Vertices of patch `i` (0 past the end).
    pub fn patch_len(&self, i: usize) -> usize {
        self.partition.patches.get(i).map_or(0, Vec::len)
    }

    /// The welded mesh.
    pub fn mesh(&self) -> &WeldedMesh {
        &self.mesh
    }

    fn check(&self, i: usize) -> Result<()> {
        if i < self.bases.len() {
            Ok(())
        } else {
            Err(MeshmarkError::InvalidArgument(format!(
                "patch {i} does not exist; the mesh has {} patches",
                self.bases.len()
            )))
        }
    }

    /// The job of patch `i`.
    pub fn job(&self, i: usize) -> Result<PatchJob> {
        self.check(i)?;
        Ok(PatchJob::new(&self.partition.patches[i], &self.adjacency, self.counts[i]))
    }

    /// Installs patch `i`'s basis from a flat result of its job's [`PatchJob::solve`].
    pub fn install(&mut self, i: usize, flat: &[f64]) -> Result<()> {
        let job = self.job(i)?;
        if i.is_multiple_of(RESERVE_BATCH) {
            self.reserve(i..(i + RESERVE_BATCH).min(self.bases.len()));
        }
        let basis = job.install(&self.partition.patches[i], flat)?;
        self.bases[i] = Some(basis);
        Ok(())
    }

    /// Whether patch `i`'s basis is there.
    pub fn has_basis(&self, i: usize) -> bool {
        self.bases.get(i).is_some_and(Option::is_some)
    }

    /// Computes every missing basis, in patch order, calling `progress(done, total)` after each.
    pub fn compute_missing(&mut self, progress: &mut dyn FnMut(usize, usize)) -> Result<()> {
        let total = self.bases.len();
        for i in 0..total {
            if i.is_multiple_of(RESERVE_BATCH) {
                self.reserve(i..(i + RESERVE_BATCH).min(total));
            }
            if self.bases[i].is_none() {
                let p = &self.partition.patches[i];
                let nbrs = local_graph(p, &self.adjacency);
                self.bases[i] = Some(PatchBasis::of_graph(p.clone(), &nbrs, self.counts[i])?);
            }
            progress(i + 1, total);
        }
        Ok(())
    }

    /// Makes room for the bases of `patches` in one step. wasm's allocator takes every new
    /// basis from a fresh `memory.grow`, one per patch, which cost 1.5 s of a million-vertex
    /// embed in Node; freed at once, the block is what those bases are then carved from. Native
    /// allocators need no help.
    fn reserve(&self, patches: std::ops::Range<usize>) {
        if cfg!(target_arch = "wasm32") {
            let bytes: usize = patches
                .map(|i| {
                    let n = self.partition.patches[i].len();
                    let h = self.counts[i].unwrap_or(n).min(n);
                    // Vectors, eigenvalues, square-root degrees and the vertex list.
                    8 * n * h + 8 * h + 8 * n + 4 * n
                })
                .sum();
            drop(std::hint::black_box(Vec::<u8>::with_capacity(bytes)));
        }
    }

    /// The finished model, computing what is missing.
    pub fn finish(mut self, progress: &mut dyn FnMut(usize, usize)) -> Result<Model> {
        self.compute_missing(progress)?;
        let bases = self.bases.into_iter().map(|b| b.expect("every basis was computed")).collect();
        Ok(Model {
            mesh: self.mesh,
            adjacency: self.adjacency,
            partition: self.partition,
            bases,
            patch_size: self.patch_size,
            harmonics: self.harmonics,
            legacy: self.legacy,
            tied: std::sync::OnceLock::new(),
            turned: std::sync::OnceLock::new(),
        })
    }
}

impl Model {
    /// Keeps `mesh` as this model's legacy structure (see [`ModelPlan::with_legacy`]).
    pub fn set_legacy(&mut self, mesh: WeldedMesh) {
        self.legacy = Some(Legacy::new(mesh));
    }

    /// Whether this model has a legacy structure to read with ([`ModelPlan::with_legacy`]).
    pub fn has_legacy(&self) -> bool {
        self.legacy.is_some()
    }

    /// The mesh under the legacy structure, decomposed on the first call (its bases computed on
    /// the calling thread); `None` when there is none or it cannot be decomposed.
    pub fn legacy(&self) -> Option<&Model> {
        let l = self.legacy.as_deref()?;
        l.model
            .get_or_init(|| ModelPlan::new(l.mesh.clone(), self.patch_size, self.harmonics).finish(&mut |_, _| {}).ok())
            .as_ref()
    }

    /// Whether colour refinement leaves vertices tied, so that a turned copy can have its patches
    /// in another order (see [`Ties`]).
    pub fn has_ties(&self) -> bool {
        *self.tied.get_or_init(|| Ties::of(&self.adjacency).is_some())
    }

    /// The other orders a turned copy of this mesh can have its patches in
    /// ([`Ties::rotated_orders`]); computed once, as they do not depend on the key.
    pub fn turned_orders(&self) -> &[Vec<usize>] {
        self.turned.get_or_init(|| {
            Ties::of(&self.adjacency)
                .map(|t| t.rotated_orders(&self.mesh.positions, &self.partition, self.patch_size))
                .unwrap_or_default()
        })
    }

    /// The patch size the mesh was partitioned at.
    pub fn patch_size(&self) -> usize {
        self.patch_size
    }

    /// Coordinates of patch `p`'s vertices taken from `positions` (welded order).
    pub fn patch_coords(&self, p: usize, positions: &[[f64; 3]]) -> Vec<[f64; 3]> {
        self.bases[p].vertices.iter().map(|&v| positions[v as usize]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;

    #[test]
    fn bases_solved_out_of_order_elsewhere_give_the_same_model() {
        let h = Some(crate::schemes::robust::params::harmonics_needed as fn(usize, usize) -> usize);
        let direct = ModelPlan::new(fixture("cow.obj"), DEFAULT_PATCH_SIZE, h).finish(&mut |_, _| {}).unwrap();
        let mut plan = ModelPlan::new(fixture("cow.obj"), DEFAULT_PATCH_SIZE, h);
        let n = plan.patch_count();
        assert!(n > 2);
        // Odd patches "in a worker", from their packed jobs, last first; the rest here.
        for i in (1..n).step_by(2).rev() {
            let job = PatchJob::decode(&plan.job(i).unwrap().encode()).unwrap();
            plan.install(i, &job.solve().unwrap()).unwrap();
        }
        assert!(plan.has_basis(1) && !plan.has_basis(0));
        let mut seen = Vec::new();
        let model = plan.finish(&mut |d, t| seen.push((d, t))).unwrap();
        assert_eq!(seen.last(), Some(&(n, n)));
        for (a, b) in model.bases.iter().zip(&direct.bases) {
            assert_eq!(a.w, b.w);
            assert_eq!(a.eigenvalues, b.eigenvalues);
            assert_eq!(a.vertices, b.vertices);
        }
    }

    #[test]
    fn a_wrong_patch_or_result_is_refused() {
        let mut plan = ModelPlan::new(fixture("cow.obj"), DEFAULT_PATCH_SIZE, None);
        assert!(plan.job(plan.patch_count()).is_err());
        assert!(plan.install(0, &[1.0, 2.0]).is_err());
    }
}
