//! Subdivision attacks, one pass each: midpoint (every edge split at its middle, each triangle
//! into four) and Loop (the same split with Loop's smoothing masks, with boundary and crease rules).

use crate::error::Result;
use crate::mesh::EdgeTopology;
use crate::mesh::{RawMesh, WeldedMesh};

/// Splits the faces of a topology into four, given one new vertex per edge
/// (numbered `n + edge`); orientation is kept.
fn split_faces(n: usize, triangles: &[[u32; 3]], topo: &EdgeTopology) -> Vec<[u32; 3]> {
    let mut out = Vec::with_capacity(triangles.len() * 4);
    for (t, fe) in triangles.iter().zip(&topo.face_edges) {
        let [a, b, c] = *t;
        let [mab, mbc, mca] = fe.map(|e| (n + e as usize) as u32);
        out.push([a, mab, mca]);
        out.push([b, mbc, mab]);
        out.push([c, mca, mbc]);
        out.push([mab, mbc, mca]);
    }
    out
}

/// One pass of midpoint subdivision of the welded mesh: V + E vertices, 4F faces, same surface.
pub fn midpoint(mesh: &RawMesh) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let topo = EdgeTopology::new(&w.triangles);
    let mut positions = w.positions.clone();
    for &[a, b] in &topo.edges {
        let (p, q) = (w.positions[a as usize], w.positions[b as usize]);
        positions.push([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])]);
    }
    let triangles = split_faces(w.positions.len(), &w.triangles, &topo);
    Ok(RawMesh { positions, triangles })
}

/// Loop's weight of each neighbour of an interior vertex of valence `n` (Loop 1987; the one
/// `cos` in the attack suite, so Loop output may differ in the last bit between platforms).
fn loop_beta(n: usize) -> f64 {
    let n = n as f64;
    let c = 0.375 + 0.25 * (std::f64::consts::TAU / n).cos();
    (0.625 - c * c) / n
}

/// One pass of Loop subdivision of the welded mesh.
///
/// Interior edges get 3/8·(ends) + 1/8·(opposite corners); interior vertices Loop's β mask.
/// Boundary edges (one face) get their midpoint and boundary vertices 3/4·v + 1/8·(both boundary
/// neighbours), so boundaries stay the limit curve of their own cubic B-spline. Non-manifold edges
/// are treated as creases (midpoint) and vertices on them, or on more than two boundary edges,
/// stay where they are.
pub fn loop_subdivide(mesh: &RawMesh) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let n = w.positions.len();
    let p = &w.positions;
    let topo = EdgeTopology::new(&w.triangles);
    let adj = w.adjacency();
    // Boundary neighbours and non-manifold flags per vertex.
    let mut bnb: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut nonmanifold = vec![false; n];
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        match topo.faces_of(e).len() {
            1 => {
                bnb[a as usize].push(b);
                bnb[b as usize].push(a);
            }
            2 => {}
            _ => {
                nonmanifold[a as usize] = true;
                nonmanifold[b as usize] = true;
            }
        }
    }
    let mut positions = Vec::with_capacity(n + topo.edges.len());
    for i in 0..n {
        let v = p[i];
        let q = if nonmanifold[i] {
            v
        } else if !bnb[i].is_empty() {
            if bnb[i].len() == 2 {
                let (x, y) = (p[bnb[i][0] as usize], p[bnb[i][1] as usize]);
                [
                    0.75 * v[0] + 0.125 * (x[0] + y[0]),
                    0.75 * v[1] + 0.125 * (x[1] + y[1]),
                    0.75 * v[2] + 0.125 * (x[2] + y[2]),
                ]
            } else {
                v
            }
        } else {
            let row = adj.row(i);
            let beta = loop_beta(row.len());
            let mut s = [0.0; 3];
            for &j in row {
                for k in 0..3 {
                    s[k] += p[j as usize][k];
                }
            }
            let keep = 1.0 - beta * row.len() as f64;
            [keep * v[0] + beta * s[0], keep * v[1] + beta * s[1], keep * v[2] + beta * s[2]]
        };
        positions.push(q);
    }
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        let (x, y) = (p[a as usize], p[b as usize]);
        let faces = topo.faces_of(e);
        let q = if faces.len() == 2 {
            let opp = |f: u32| {
                let t = w.triangles[f as usize];
                let o = t.iter().copied().find(|&i| i != a && i != b).unwrap_or(a);
                p[o as usize]
            };
            let (c, d) = (opp(faces[0]), opp(faces[1]));
            [
                0.375 * (x[0] + y[0]) + 0.125 * (c[0] + d[0]),
                0.375 * (x[1] + y[1]) + 0.125 * (c[1] + d[1]),
                0.375 * (x[2] + y[2]) + 0.125 * (c[2] + d[2]),
            ]
        } else {
            [0.5 * (x[0] + y[0]), 0.5 * (x[1] + y[1]), 0.5 * (x[2] + y[2])]
        };
        positions.push(q);
    }
    let triangles = split_faces(n, &w.triangles, &topo);
    Ok(RawMesh { positions, triangles })
}
