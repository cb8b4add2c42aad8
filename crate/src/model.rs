//! A mesh prepared for watermarking: welded mesh, adjacency, partition into patches and each
//! patch's spectral basis. Built once per mesh and shared by every scheme (and by batch embeds).

use crate::error::Result;
use crate::mesh::{Adjacency, WeldedMesh};
use crate::partition::{partition, Partition};
use crate::spectral::PatchBasis;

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
}

impl Model {
    /// Partitions the mesh into patches of about `patch_size` vertices and computes every basis.
    pub fn new(mesh: WeldedMesh, patch_size: usize) -> Result<Model> {
        let adjacency = mesh.adjacency();
        let partition = partition(&adjacency, patch_size);
        let bases = partition
            .patches
            .iter()
            .map(|p| PatchBasis::compute(p, &adjacency))
            .collect::<Result<Vec<_>>>()?;
        Ok(Model {
            mesh,
            adjacency,
            partition,
            bases,
        })
    }

    /// Coordinates of patch `p`'s vertices taken from `positions` (welded order).
    pub fn patch_coords(&self, p: usize, positions: &[[f64; 3]]) -> Vec<[f64; 3]> {
        self.bases[p]
            .vertices
            .iter()
            .map(|&v| positions[v as usize])
            .collect()
    }
}
