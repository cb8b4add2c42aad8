//! The mesh a file gives: every vertex it lists, in its order, and its faces as triangles over
//! them, checked (indices in range, referenced coordinates finite) before anything computes on it.

use crate::error::{MeshmarkError, Result};

/// A mesh as read from a file: every vertex the file lists, faces already triangulated.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions in file order.
    pub positions: Vec<[f64; 3]>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl RawMesh {
    /// Checks indices and coordinates: every index in range, every referenced coordinate finite.
    pub fn validate(&self) -> Result<()> {
        let n = self.positions.len();
        let mut used = vec![false; n];
        for (f, t) in self.triangles.iter().enumerate() {
            for &i in t {
                if i as usize >= n {
                    return Err(MeshmarkError::IndexOutOfRange { face: f, index: i as i64, vertices: n });
                }
                used[i as usize] = true;
            }
        }
        for (v, p) in self.positions.iter().enumerate() {
            if used[v] && !p.iter().all(|c| c.is_finite()) {
                return Err(MeshmarkError::NonFinite { vertex: v });
            }
        }
        Ok(())
    }

    /// The mesh of `triangles` over `positions`, without the vertices no face uses; the rest keep
    /// their order.
    pub fn compact(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> RawMesh {
        let mut remap = vec![u32::MAX; positions.len()];
        for t in triangles {
            for &i in t {
                remap[i as usize] = 0;
            }
        }
        let mut out = Vec::new();
        for (i, r) in remap.iter_mut().enumerate() {
            if *r == 0 {
                *r = out.len() as u32;
                out.push(positions[i]);
            }
        }
        RawMesh { positions: out, triangles: triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect() }
    }

    /// A `w × h` grid of unit squares in the plane z = 0, each split into two triangles: the
    /// regular mesh whose vertices connectivity cannot tell apart, for tests and benchmarks.
    pub fn grid(w: usize, h: usize) -> RawMesh {
        let mut positions = Vec::with_capacity((w + 1) * (h + 1));
        for j in 0..=h {
            for i in 0..=w {
                positions.push([i as f64, j as f64, 0.0]);
            }
        }
        let id = |i: usize, j: usize| (j * (w + 1) + i) as u32;
        let mut triangles = Vec::with_capacity(2 * w * h);
        for j in 0..h {
            for i in 0..w {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        RawMesh { positions, triangles }
    }
}
