//! The edges of a triangle mesh and the faces around each: what tells boundary and non-manifold
//! vertices apart (held fixed by smoothing) and what subdivision splits.

/// Undirected edges of a triangle mesh with the faces around each, built by sorting (no hash map,
/// so the numbering is the same on every run and platform).
#[derive(Debug, Clone)]
pub struct EdgeTopology {
    /// Edges `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Faces of edge `e` are `edge_faces[edge_face_offsets[e]..edge_face_offsets[e + 1]]`.
    pub edge_face_offsets: Vec<usize>,
    /// See `edge_face_offsets`.
    pub edge_faces: Vec<u32>,
    /// For face `f` the edges `(t0,t1)`, `(t1,t2)`, `(t2,t0)`.
    pub face_edges: Vec<[u32; 3]>,
}

impl EdgeTopology {
    /// Builds the topology of `triangles`.
    pub fn new(triangles: &[[u32; 3]]) -> EdgeTopology {
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(triangles.len() * 3);
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                half.push((a.min(b), a.max(b), f as u32, k as u8));
            }
        }
        half.sort_unstable();
        let mut edges = Vec::new();
        let mut offsets = vec![0usize];
        let mut faces = Vec::with_capacity(half.len());
        let mut face_edges = vec![[0u32; 3]; triangles.len()];
        for (i, &(a, b, f, k)) in half.iter().enumerate() {
            if i == 0 || (half[i - 1].0, half[i - 1].1) != (a, b) {
                if i > 0 {
                    offsets.push(faces.len());
                }
                edges.push([a, b]);
            }
            faces.push(f);
            face_edges[f as usize][k as usize] = (edges.len() - 1) as u32;
        }
        offsets.push(faces.len());
        if edges.is_empty() {
            offsets = vec![0];
        }
        EdgeTopology { edges, edge_face_offsets: offsets, edge_faces: faces, face_edges }
    }

    /// Faces around edge `e`.
    pub fn faces_of(&self, e: usize) -> &[u32] {
        &self.edge_faces[self.edge_face_offsets[e]..self.edge_face_offsets[e + 1]]
    }

    /// For each of `n` vertices, whether it lies on an edge with other than two faces (a boundary
    /// or non-manifold edge).
    pub fn boundary_vertices(&self, n: usize) -> Vec<bool> {
        let mut b = vec![false; n];
        for (e, ab) in self.edges.iter().enumerate() {
            if self.faces_of(e).len() != 2 {
                b[ab[0] as usize] = true;
                b[ab[1] as usize] = true;
            }
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_topology_of_a_tetrahedron() {
        let t = EdgeTopology::new(&[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]);
        assert_eq!(t.edges.len(), 6);
        assert!((0..6).all(|e| t.faces_of(e).len() == 2));
        assert!(t.boundary_vertices(4).iter().all(|&b| !b));
    }
}
