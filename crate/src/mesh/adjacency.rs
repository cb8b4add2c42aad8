//! Who touches whom, in compressed rows: each vertex's neighbours ([`Adjacency`], the graph the
//! partition and the Laplacians run on) and each vertex's faces ([`VertexFaces`], what the
//! distortion measure searches).

/// Vertex adjacency in compressed sparse rows.
#[derive(Debug, Clone)]
pub struct Adjacency {
    /// Row starts; row `i` is `neighbors[offsets[i]..offsets[i+1]]`.
    pub offsets: Vec<usize>,
    /// Neighbour indices, sorted within each row.
    pub neighbors: Vec<u32>,
}

impl Adjacency {
    /// Builds the undirected edge graph of a triangle list over `n` vertices.
    ///
    /// Rows are filled by counting (every triangle gives each corner its two others), then each
    /// short row is sorted and deduplicated in place: linear in the triangles, where sorting all
    /// 6·T directed edges at once cost a second per million vertices.
    pub fn from_triangles(n: usize, triangles: &[[u32; 3]]) -> Self {
        let mut offsets: Vec<usize> = corner_rows(n, triangles, 2);
        let mut fill = offsets.clone();
        let mut neighbors = vec![0u32; offsets[n]];
        for t in triangles {
            for (a, b, c) in [(t[0], t[1], t[2]), (t[1], t[2], t[0]), (t[2], t[0], t[1])] {
                let at = &mut fill[a as usize];
                neighbors[*at] = b;
                neighbors[*at + 1] = c;
                *at += 2;
            }
        }
        // Sort and deduplicate each row, compacting the array towards its start.
        let mut write = 0usize;
        let mut start = 0usize;
        for i in 0..n {
            let end = offsets[i + 1];
            neighbors[start..end].sort_unstable();
            let row_start = write;
            for r in start..end {
                let b = neighbors[r];
                if write == row_start || neighbors[write - 1] != b {
                    neighbors[write] = b;
                    write += 1;
                }
            }
            offsets[i] = row_start;
            start = end;
        }
        offsets[n] = write;
        neighbors.truncate(write);
        neighbors.shrink_to_fit();
        Adjacency { offsets, neighbors }
    }

    /// Neighbours of vertex `i`, sorted.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.neighbors[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// True when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The faces around each vertex, in compressed rows.
pub struct VertexFaces {
    offsets: Vec<u32>,
    faces: Vec<u32>,
}

impl VertexFaces {
    /// Faces around each of `n` vertices.
    pub fn new(n: usize, triangles: &[[u32; 3]]) -> VertexFaces {
        let offsets: Vec<u32> = corner_rows(n, triangles, 1);
        let mut at = offsets.clone();
        let mut faces = vec![0u32; offsets[n] as usize];
        for (f, t) in triangles.iter().enumerate() {
            for &v in t {
                faces[at[v as usize] as usize] = f as u32;
                at[v as usize] += 1;
            }
        }
        VertexFaces { offsets, faces }
    }

    /// Faces around vertex `v`, ascending.
    pub fn of(&self, v: usize) -> &[u32] {
        &self.faces[self.offsets[v] as usize..self.offsets[v + 1] as usize]
    }
}

/// Row starts of compressed rows over `n` vertices that give each corner of each triangle
/// `per_corner` entries in its vertex's row: row `v` is `starts[v]..starts[v + 1]`.
fn corner_rows<T: Copy + Default + From<u8> + std::ops::AddAssign>(
    n: usize,
    triangles: &[[u32; 3]],
    per_corner: u8,
) -> Vec<T> {
    let mut starts = vec![T::default(); n + 1];
    for t in triangles {
        for &a in t {
            starts[a as usize + 1] += T::from(per_corner);
        }
    }
    for i in 0..n {
        let before = starts[i];
        starts[i + 1] += before;
    }
    starts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::fixture;

    /// Rows equal the sorted, deduplicated directed edges of every triangle (the definition),
    /// on a real mesh and on triangles with a repeated corner.
    #[test]
    fn adjacency_rows_are_the_sorted_distinct_neighbours() {
        let cow = fixture("cow.obj");
        let degenerate = vec![[0u32, 1, 1], [2, 0, 1], [3, 2, 0]];
        for (n, tris) in [(cow.vertex_count(), cow.triangles.clone()), (5, degenerate)] {
            let mut edges: Vec<(u32, u32)> = Vec::new();
            for t in &tris {
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    edges.extend([(a, b), (b, a)]);
                }
            }
            edges.sort_unstable();
            edges.dedup();
            let adj = Adjacency::from_triangles(n, &tris);
            assert_eq!(adj.len(), n);
            for v in 0..n {
                let want: Vec<u32> = edges.iter().filter(|e| e.0 == v as u32).map(|e| e.1).collect();
                assert_eq!(adj.row(v), &want[..], "row {v}");
            }
        }
    }
}
