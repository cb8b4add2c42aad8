//! Reordering attack: a random permutation of the vertex list and of the face list (each face
//! also starts at a random corner, orientation kept). The surface is unchanged; only numbering is.

use crate::mesh::RawMesh;
use crate::numeric::random::Stream;

/// Renumbers vertices and faces at random (seeded); positions and orientation are untouched.
pub fn reorder(mesh: &RawMesh, seed: u64) -> RawMesh {
    let mut rng = Stream::from_u64(seed);
    let vp = rng.permutation(mesh.positions.len());
    let mut old_to_new = vec![0u32; vp.len()];
    for (new, &old) in vp.iter().enumerate() {
        old_to_new[old as usize] = new as u32;
    }
    let positions = vp.iter().map(|&o| mesh.positions[o as usize]).collect();
    let fp = rng.permutation(mesh.triangles.len());
    let triangles = fp
        .iter()
        .map(|&f| {
            let t = mesh.triangles[f as usize].map(|i| old_to_new[i as usize]);
            match rng.below(3) {
                0 => t,
                1 => [t[1], t[2], t[0]],
                _ => [t[2], t[0], t[1]],
            }
        })
        .collect();
    RawMesh { positions, triangles }
}
