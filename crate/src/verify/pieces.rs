//! Where in a suspect a model may lie when its file does not say: the suspect's connected pieces
//! (vertices joined by position, so the seams a file splits do not cut a piece) and, against an
//! original, the groups of pieces around each piece shaped like the original's largest one, as
//! far out as that piece's size says the model reaches.

use super::register::{surface_moments, Moments};
use crate::numeric::vec3::dist2;
use std::collections::HashMap;

/// A place in a suspect worth reading on its own.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// What a report calls it, e.g. `connected piece 2 around (1.25, 0, -3.5)`.
    pub name: String,
    /// Indices of the suspect's triangles that make it, ascending.
    pub triangles: Vec<u32>,
}

/// Most connected pieces read blind: the largest ones. A blind read costs a decomposition, and a
/// model stolen into a scene is rarely a speck of it.
pub const BLIND_PIECES: usize = 6;

/// Fewest distinct vertices of a piece read blind: below this a piece makes too few patches to
/// carry the payload (the scheme refuses such meshes or reads noise).
pub const BLIND_MIN_VERTICES: usize = 1000;

/// Most places read against an original.
pub const INFORMED_PIECES: usize = 6;

/// How many of the suspect's connected pieces, closest in shape to the original's largest one,
/// are tried as where that piece went.
const SHAPE_CANDIDATES: usize = 12;

/// Margin on how far from its largest piece the model reaches (simplification and noise move
/// the surface a little; a little clutter inside costs the registration nothing).
const REACH_MARGIN: f64 = 1.15;

/// The area a place may have, as multiples of the original's area at the scale its largest
/// piece implies: at least half (a copy that lost some of itself), at most what trimmed ICP
/// still registers through (it keeps down to 30 % of the suspect).
const AREA_RANGE: (f64, f64) = (0.5, 3.0);

/// A connected piece of a mesh.
pub(super) struct Component {
    /// Its triangles, ascending.
    pub(super) triangles: Vec<u32>,
    /// One vertex index per distinct position in it.
    vertices: Vec<u32>,
    pub(super) moments: Moments,
    /// Largest distance of its vertices from its centroid.
    pub(super) radius: f64,
}

/// Whether the triangles form one piece through their vertex indices alone: then they are one
/// piece by position too, found without hashing a single position (most single-model files).
fn one_piece_by_index(vertices: usize, triangles: &[[u32; 3]]) -> bool {
    let mut used = vec![false; vertices];
    for &v in triangles.iter().flatten() {
        used[v as usize] = true;
    }
    // Pieces left: every used vertex starts as one, every union joins two.
    let mut count = used.iter().filter(|&&u| u).count();
    let mut parent: Vec<u32> = (0..vertices as u32).collect();
    for &[a, b, c] in triangles {
        for x in [b, c] {
            let (ra, rx) = (root(&mut parent, a), root(&mut parent, x));
            if ra != rx {
                parent[rx as usize] = ra;
                count -= 1;
            }
        }
    }
    count == 1
}

/// The root of `i` in a union-find forest, halving the path on the way.
fn root(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        parent[i as usize] = parent[parent[i as usize] as usize];
        i = parent[i as usize];
    }
    i
}

/// The connected pieces of a mesh with positions joined where they coincide exactly, in order
/// of their first triangle; pieces without area are left out.
pub(super) fn components(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<Component> {
    // Distinct positions: -0.0 and 0.0 are one position.
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let mut position_of = vec![u32::MAX; positions.len()];
    let mut first_vertex: Vec<u32> = Vec::new();
    for t in triangles {
        for &v in t {
            if position_of[v as usize] == u32::MAX {
                let key = positions[v as usize].map(|c| (c + 0.0).to_bits());
                let next = first_vertex.len() as u32;
                let id = *ids.entry(key).or_insert(next);
                if id == next {
                    first_vertex.push(v);
                }
                position_of[v as usize] = id;
            }
        }
    }
    let mut parent: Vec<u32> = (0..first_vertex.len() as u32).collect();
    for t in triangles {
        let [a, b, c] = t.map(|v| root(&mut parent, position_of[v as usize]));
        let r = a.min(b).min(c);
        for x in [a, b, c] {
            parent[x as usize] = r;
        }
    }
    // Label each root by the first triangle that reaches it.
    let mut label = vec![u32::MAX; first_vertex.len()];
    let mut groups: Vec<Vec<u32>> = Vec::new();
    for (f, t) in triangles.iter().enumerate() {
        let r = root(&mut parent, position_of[t[0] as usize]) as usize;
        if label[r] == u32::MAX {
            label[r] = groups.len() as u32;
            groups.push(Vec::new());
        }
        groups[label[r] as usize].push(f as u32);
    }
    let mut vertices: Vec<Vec<u32>> = vec![Vec::new(); groups.len()];
    for (id, &v) in first_vertex.iter().enumerate() {
        let r = root(&mut parent, id as u32) as usize;
        vertices[label[r] as usize].push(v);
    }
    groups
        .into_iter()
        .zip(vertices)
        .filter_map(|(faces, vertices)| {
            let tris: Vec<[u32; 3]> = faces.iter().map(|&f| triangles[f as usize]).collect();
            let moments = surface_moments(positions, &tris);
            if moments.area.is_nan() || moments.area <= 0.0 {
                return None;
            }
            let radius =
                vertices.iter().map(|&v| dist2(positions[v as usize], moments.centroid)).fold(0.0, f64::max).sqrt();
            Some(Component { triangles: faces, vertices, moments, radius })
        })
        .collect()
}

/// The largest connected pieces of a suspect (at most [`BLIND_PIECES`], each of at least
/// [`BLIND_MIN_VERTICES`]), largest first, for a blind read of each: none when the suspect is
/// one piece.
pub fn blind_pieces(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<Piece> {
    if one_piece_by_index(positions.len(), triangles) {
        return Vec::new();
    }
    let comps = components(positions, triangles);
    if comps.len() < 2 {
        return Vec::new();
    }
    let mut order: Vec<usize> = (0..comps.len()).filter(|&i| comps[i].vertices.len() >= BLIND_MIN_VERTICES).collect();
    order.sort_by(|&a, &b| by_size(&comps[b], &comps[a]).then(a.cmp(&b)));
    order.truncate(BLIND_PIECES);
    order
        .iter()
        .enumerate()
        .map(|(rank, &i)| Piece {
            name: format!("connected piece {} around {}", rank + 1, place(comps[i].moments.centroid)),
            triangles: comps[i].triangles.clone(),
        })
        .collect()
}

/// Places in a suspect where an original (`original_positions`, `original_triangles`) may lie,
/// for an informed read of each (at most [`INFORMED_PIECES`]). Each suspect piece shaped like the
/// original's largest piece (the 12 closest in scale-free moments) is taken as
/// where that piece went: its area gives the scale, and the place is every suspect piece lying
/// wholly within the original's reach of it at that scale, kept when its area is 0.5–3 times the
/// original's at that scale. None when the suspect is one piece, and never the whole
/// suspect.
pub fn informed_pieces(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    original_positions: &[[f64; 3]],
    original_triangles: &[[u32; 3]],
) -> Vec<Piece> {
    if one_piece_by_index(positions.len(), triangles) {
        return Vec::new();
    }
    let suspect = components(positions, triangles);
    if suspect.len() < 2 {
        return Vec::new();
    }
    let theirs = components(original_positions, original_triangles);
    let Some(largest) = theirs.iter().max_by(|a, b| by_size(a, b)) else {
        return Vec::new();
    };
    let total_area: f64 = theirs.iter().map(|c| c.moments.area).sum();
    let reach = theirs
        .iter()
        .flat_map(|c| c.vertices.iter())
        .map(|&v| dist2(original_positions[v as usize], largest.moments.centroid))
        .fold(0.0, f64::max)
        .sqrt();
    // A simplified copy keeps a tenth of the vertices at least; fewer cannot be that piece.
    let min_vertices = (largest.vertices.len() / 20).max(8);
    let mut ranked: Vec<(f64, usize)> = suspect
        .iter()
        .enumerate()
        .filter(|(_, c)| c.vertices.len() >= min_vertices)
        .map(|(i, c)| (largest.moments.shape_distance(&c.moments), i))
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    ranked.truncate(SHAPE_CANDIDATES);
    let mut chosen: Vec<Vec<usize>> = Vec::new();
    let mut out = Vec::new();
    for &(_, k) in &ranked {
        let anchor = &suspect[k];
        let scale2 = anchor.moments.area / largest.moments.area;
        let r = REACH_MARGIN * scale2.sqrt() * reach;
        let centre = anchor.moments.centroid;
        let members: Vec<usize> = (0..suspect.len()).filter(|&j| within(&suspect[j], positions, centre, r)).collect();
        let area: f64 = members.iter().map(|&j| suspect[j].moments.area).sum();
        let expected = scale2 * total_area;
        if area < AREA_RANGE.0 * expected || area > AREA_RANGE.1 * expected {
            continue;
        }
        if members.len() == suspect.len() || chosen.contains(&members) {
            continue;
        }
        let mut faces: Vec<u32> = members.iter().flat_map(|&j| suspect[j].triangles.iter().copied()).collect();
        faces.sort_unstable();
        let name = match members.len() {
            1 => format!("connected piece around {}", place(centre)),
            n => format!("{n} connected pieces around {}", place(centre)),
        };
        out.push(Piece { name, triangles: faces });
        chosen.push(members);
        if out.len() >= INFORMED_PIECES {
            break;
        }
    }
    out
}

/// Bigger area first; equal areas by centroid, so the order does not follow the file's.
fn by_size(a: &Component, b: &Component) -> std::cmp::Ordering {
    let (ca, cb) = (a.moments.centroid, b.moments.centroid);
    a.moments
        .area
        .total_cmp(&b.moments.area)
        .then_with(|| cb[0].total_cmp(&ca[0]))
        .then_with(|| cb[1].total_cmp(&ca[1]))
}

/// Whether every vertex of `c` lies within `r` of `centre` (its bounding sphere settles most).
fn within(c: &Component, positions: &[[f64; 3]], centre: [f64; 3], r: f64) -> bool {
    let d = dist2(c.moments.centroid, centre).sqrt();
    if d + c.radius <= r {
        return true;
    }
    if d - c.radius > r {
        return false;
    }
    c.vertices.iter().all(|&v| dist2(positions[v as usize], centre) <= r * r)
}

/// A point as a report prints it, each coordinate to four significant digits.
fn place(p: [f64; 3]) -> String {
    let short = |x: f64| {
        if x == 0.0 || !x.is_finite() {
            return "0".to_string();
        }
        let decimals = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
        if s == "-0" {
            "0".to_string()
        } else {
            s
        }
    };
    format!("({}, {}, {})", short(p[0]), short(p[1]), short(p[2]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::RawMesh;

    /// A closed box of `n × n` squares per side, at `at`, of side `size`.
    fn cube(at: [f64; 3], size: f64, n: usize) -> RawMesh {
        let grid = RawMesh::grid(n, n);
        let mut out = RawMesh::default();
        // The six faces: the grid laid on each side, joined at the edges by exact positions.
        let sides: [fn([f64; 2]) -> [f64; 3]; 6] = [
            |p| [p[0], p[1], 0.0],
            |p| [p[1], p[0], 1.0],
            |p| [p[1], 0.0, p[0]],
            |p| [p[0], 1.0, p[1]],
            |p| [0.0, p[0], p[1]],
            |p| [1.0, p[1], p[0]],
        ];
        for side in sides {
            let base = out.positions.len() as u32;
            out.positions.extend(grid.positions.iter().map(|q| {
                let u = side([q[0] / n as f64, q[1] / n as f64]);
                [at[0] + size * u[0], at[1] + size * u[1], at[2] + size * u[2]]
            }));
            out.triangles.extend(grid.triangles.iter().map(|t| t.map(|i| i + base)));
        }
        out
    }

    fn join(meshes: &[RawMesh]) -> RawMesh {
        let mut out = RawMesh::default();
        for m in meshes {
            let base = out.positions.len() as u32;
            out.positions.extend(&m.positions);
            out.triangles.extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
        }
        out
    }

    #[test]
    fn pieces_join_at_shared_positions_and_ignore_vertex_order() {
        // One cube written with its sides as separate vertex runs is one piece.
        let c = cube([0.0; 3], 1.0, 4);
        assert_eq!(components(&c.positions, &c.triangles).len(), 1);
        assert!(!one_piece_by_index(c.positions.len(), &c.triangles), "six runs of indices");
        let g = RawMesh::grid(3, 3);
        assert!(one_piece_by_index(g.positions.len(), &g.triangles));
        let two = join(&[c.clone(), cube([5.0, 0.0, 0.0], 2.0, 4)]);
        let comps = components(&two.positions, &two.triangles);
        assert_eq!(comps.len(), 2);
        assert_eq!(comps[0].triangles.len(), c.triangles.len());
        // The vertex list reversed names the same pieces.
        let n = two.positions.len() as u32;
        let reversed = RawMesh {
            positions: two.positions.iter().rev().copied().collect(),
            triangles: two.triangles.iter().map(|t| t.map(|i| n - 1 - i)).collect(),
        };
        let again = components(&reversed.positions, &reversed.triangles);
        assert_eq!(
            again.iter().map(|c| c.triangles.clone()).collect::<Vec<_>>(),
            vec![comps[0].triangles.clone(), comps[1].triangles.clone()]
        );
    }

    #[test]
    fn blind_pieces_are_the_large_ones_largest_first() {
        let small = cube([0.0; 3], 1.0, 4);
        let big = cube([5.0, 0.0, 0.0], 2.0, 14);
        let scene = join(&[small.clone(), big.clone()]);
        // The small cube has too few vertices to read on its own.
        let pieces = blind_pieces(&scene.positions, &scene.triangles);
        assert_eq!(pieces.len(), 1);
        assert!(pieces[0].name.starts_with("connected piece 1 around (6, 1, 1)"), "{}", pieces[0].name);
        assert_eq!(pieces[0].triangles.len(), big.triangles.len());
        assert!(blind_pieces(&big.positions, &big.triangles).is_empty(), "one piece is the whole");
    }

    /// A flat `n × n` grid at `at`, of side `size`, in a plane z = const.
    fn plane(at: [f64; 3], size: f64, n: usize) -> RawMesh {
        let grid = RawMesh::grid(n, n);
        RawMesh {
            positions: grid
                .positions
                .iter()
                .map(|q| [at[0] + size * q[0] / n as f64, at[1] + size * q[1] / n as f64, at[2]])
                .collect(),
            triangles: grid.triangles,
        }
    }

    #[test]
    fn informed_pieces_find_a_scaled_copy_with_its_parts_and_not_the_rest() {
        // The original: a cube with a small flat tag beside it (two pieces).
        let original = join(&[cube([0.0; 3], 1.0, 6), plane([1.5, 0.0, 0.5], 0.3, 3)]);
        // The suspect: the original at twice the size far away, after a big flat floor.
        let copy = RawMesh {
            positions: original.positions.iter().map(|p| [2.0 * p[0] + 20.0, 2.0 * p[1], 2.0 * p[2]]).collect(),
            triangles: original.triangles.clone(),
        };
        let floor = plane([-30.0, -30.0, -5.0], 20.0, 10);
        let scene = join(&[floor.clone(), copy]);
        let pieces = informed_pieces(&scene.positions, &scene.triangles, &original.positions, &original.triangles);
        let expected: Vec<u32> = (floor.triangles.len() as u32..scene.triangles.len() as u32).collect();
        assert_eq!(pieces.first().map(|p| &p.triangles), Some(&expected), "{pieces:?}");
        assert!(pieces[0].name.starts_with("2 connected pieces around (21, 1, 1)"), "{}", pieces[0].name);
        // No place mixes the floor with the copy.
        let f = floor.triangles.len() as u32;
        assert!(pieces.iter().all(|p| p.triangles.iter().all(|&t| t < f) || p.triangles.iter().all(|&t| t >= f)));
        // The original alone is the whole suspect: nothing to read apart.
        assert!(informed_pieces(&original.positions, &original.triangles, &original.positions, &original.triangles)
            .is_empty());
    }

    #[test]
    fn places_print_short() {
        assert_eq!(place([1.25, 0.0, -3.5]), "(1.25, 0, -3.5)");
        assert_eq!(place([1234.5678, 0.000123456, -0.00001]), "(1235, 0.0001235, -0.00001)");
    }
}
