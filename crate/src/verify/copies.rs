//! Copies of a model that a tool joined side by side into the same parts: a glTF mesh shown by
//! two nodes becomes, after `gltf-transform optimize` (its `join` step), one primitive holding
//! both instances, so no part of the file is the model that was marked. Found from the
//! connected pieces of each part: most of a part's area pairs up, piece by piece, under one
//! translation.

use super::pieces::{components, Component};
use crate::numeric::vec3::dist2;

/// Two (or more) copies of a model side by side in a suspect.
#[derive(Debug, Clone, PartialEq)]
pub struct JoinedCopies {
    /// The translation from each piece of a copy to the same piece of the next copy, its
    /// largest coordinate positive (so "first" means lowest along it, whatever order the file
    /// lists them in).
    pub shift: [f64; 3],
    /// Triangles (ascending) of the pieces some piece repeats moved by `shift`: dropping them
    /// keeps the first copy.
    pub repeats: Vec<u32>,
    /// Triangles (ascending) of the pieces that repeat moved by `shift`: dropping them keeps
    /// the last copy.
    pub repeated: Vec<u32>,
}

/// Share of a part's area that must pair up under one translation for the part to count as
/// copies side by side. Two copies pair up wholly (a simplifier that decimated them apart still
/// leaves every piece its partner); a model's own repeated pieces (the petals of a bouquet)
/// hold less under a single move. A part that is two alike pieces (the truck's wheels on one
/// axle) does pair up: it costs two places read in vain, and only while nothing else has
/// found the mark beyond doubt.
pub const JOINED_SHARE: f64 = 0.6;

/// How far, in parts of a piece's radius, its partner's centroid may lie from where the
/// translation puts it: a simplifier that removed different triangles from the two copies moves
/// their centroids a little (a percent of the radius on GlassVaseFlowers' petals after
/// `gltf-transform optimize`), quantization less.
const CENTROID_TOLERANCE: f64 = 0.05;

/// How far two partners' areas (and radii) may differ, as a ratio: a simplifier removes about
/// as much from each copy, never a fifth more from one.
const SIZE_RATIO: f64 = 1.25;

/// Most translations tried per part: from its largest piece to others of its size, nearest
/// first.
const SHIFTS_PER_PART: usize = 8;

/// Parts with more pieces than this are not searched (a pairing costs a pass over the pieces
/// per translation tried, and a model shown twice is rarely a field of specks).
const MOST_PIECES: usize = 20_000;

/// The copies side by side in a suspect's parts (`part_faces`, each part's triangles ascending;
/// the whole is one part when the file names none), or `None` when no part is mostly pairs of
/// connected pieces (joined by position) one translation apart. One translation holds for the
/// whole suspect: the parts of one model shown twice all move by the same one. Parts are
/// searched apart because a tool that joins instances merges some parts' copies and not others
/// (GlassVaseFlowers' two bouquets share a material and become one primitive; its glass stays
/// one accessor shown twice, which the reader takes once).
pub fn joined_copies(positions: &[[f64; 3]], triangles: &[[u32; 3]], part_faces: &[Vec<u32>]) -> Option<JoinedCopies> {
    let whole: Vec<Vec<u32>>;
    let part_faces = if part_faces.is_empty() {
        whole = vec![(0..triangles.len() as u32).collect()];
        &whole
    } else {
        part_faces
    };
    let parts: Vec<Vec<Component>> = part_faces
        .iter()
        .map(|faces| {
            let sub: Vec<[u32; 3]> = faces.iter().map(|&t| triangles[t as usize]).collect();
            let mut comps = components(positions, &sub);
            if comps.len() < 2 || comps.len() > MOST_PIECES {
                return Vec::new();
            }
            for t in comps.iter_mut().flat_map(|c| c.triangles.iter_mut()) {
                *t = faces[*t as usize];
            }
            comps
        })
        .collect();
    let mut best: Option<(f64, [f64; 3], Vec<Option<Pairing>>)> = None;
    for shift in parts.iter().flat_map(|comps| shifts(comps)) {
        // Per part, its pairing when the part is copies under this shift.
        let pairings: Vec<Option<Pairing>> = parts
            .iter()
            .map(|comps| {
                let p = pairing(comps, shift);
                let total: f64 = comps.iter().map(|c| c.moments.area).sum();
                (total > 0.0 && p.area >= JOINED_SHARE * total).then_some(p)
            })
            .collect();
        let score: f64 = pairings.iter().flatten().map(|p| p.area).sum();
        if score > 0.0 && best.as_ref().is_none_or(|(s, _, _)| score > *s) {
            best = Some((score, shift, pairings));
        }
    }
    let (_, shift, pairings) = best?;
    let (mut repeats, mut repeated) = (Vec::new(), Vec::new());
    for (comps, p) in parts.iter().zip(&pairings).filter_map(|(c, p)| p.as_ref().map(|p| (c, p))) {
        for (i, c) in comps.iter().enumerate() {
            if p.is_repeat[i] {
                repeats.extend(&c.triangles);
            }
            if p.is_repeated[i] {
                repeated.extend(&c.triangles);
            }
        }
    }
    repeats.sort_unstable();
    repeated.sort_unstable();
    Some(JoinedCopies { shift, repeats, repeated })
}

/// The pieces of a part paired under a translation.
struct Pairing {
    /// Area of the pieces paired (as either side).
    area: f64,
    /// Per piece: some other piece moved by the translation lands on it.
    is_repeat: Vec<bool>,
    /// Per piece: moved by the translation, it lands on some other piece.
    is_repeated: Vec<bool>,
}

/// Translations worth trying in a part: from its largest piece to each other piece of its size, nearest
/// first, with the sign that makes the largest coordinate positive.
fn shifts(comps: &[Component]) -> Vec<[f64; 3]> {
    let Some(largest) =
        (0..comps.len()).max_by(|&a, &b| comps[a].moments.area.total_cmp(&comps[b].moments.area).then(b.cmp(&a)))
    else {
        return Vec::new();
    };
    let l = &comps[largest];
    let mut found: Vec<(f64, [f64; 3])> = comps
        .iter()
        .enumerate()
        .filter(|&(i, c)| i != largest && alike(l, c))
        .map(|(_, c)| {
            let d = [0, 1, 2].map(|k| c.moments.centroid[k] - l.moments.centroid[k]);
            let top = (0..3).max_by(|&a, &b| d[a].abs().total_cmp(&d[b].abs())).unwrap_or(0);
            let d = if d[top] < 0.0 { d.map(|x| -x) } else { d };
            (dist2(d, [0.0; 3]), d)
        })
        .filter(|&(len2, _)| len2 > 0.0)
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    found.into_iter().take(SHIFTS_PER_PART).map(|(_, d)| d).collect()
}

/// Whether two pieces are of a size to be copies of each other.
fn alike(a: &Component, b: &Component) -> bool {
    let within = |x: f64, y: f64| x > 0.0 && y > 0.0 && x.max(y) <= SIZE_RATIO * x.min(y);
    within(a.moments.area, b.moments.area) && within(a.radius, b.radius)
}

/// Each piece's partner one `shift` further on: the piece of its size whose centroid lies
/// nearest to where the shift puts its own, within [`CENTROID_TOLERANCE`] of its radius.
fn pairing(comps: &[Component], shift: [f64; 3]) -> Pairing {
    let n = comps.len();
    let (mut is_repeat, mut is_repeated) = (vec![false; n], vec![false; n]);
    // Pieces by centroid x, so each search looks only at the pieces within reach along x.
    let x = |i: usize| comps[i].moments.centroid[0];
    let mut by_x: Vec<usize> = (0..n).collect();
    by_x.sort_by(|&a, &b| x(a).total_cmp(&x(b)).then(a.cmp(&b)));
    for (i, a) in comps.iter().enumerate() {
        let target = [0, 1, 2].map(|k| a.moments.centroid[k] + shift[k]);
        let reach = CENTROID_TOLERANCE * a.radius;
        let start = by_x.partition_point(|&j| x(j) < target[0] - reach);
        let partner = by_x[start..]
            .iter()
            .take_while(|&&j| x(j) <= target[0] + reach)
            .filter(|&&j| j != i && alike(a, &comps[j]))
            .map(|&j| (dist2(comps[j].moments.centroid, target), j))
            .filter(|&(d2, _)| d2 <= reach * reach)
            .min_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
        if let Some((_, j)) = partner {
            is_repeated[i] = true;
            is_repeat[j] = true;
        }
    }
    let area =
        comps.iter().enumerate().filter(|&(i, _)| is_repeat[i] || is_repeated[i]).map(|(_, c)| c.moments.area).sum();
    Pairing { area, is_repeat, is_repeated }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit tetrahedron scaled by `s` and moved to `at`, its vertices numbered from `base`.
    fn tetra(s: f64, at: [f64; 3], base: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let t = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        (
            p.iter().map(|v| [s * v[0] + at[0], s * v[1] + at[1], s * v[2] + at[2]]).collect(),
            t.iter().map(|f: &[u32; 3]| f.map(|i| i + base)).collect(),
        )
    }

    fn mesh(pieces: &[(f64, [f64; 3])]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let (mut positions, mut triangles) = (Vec::new(), Vec::new());
        for &(s, at) in pieces {
            let (p, t) = tetra(s, at, positions.len() as u32);
            positions.extend(p);
            triangles.extend(t);
        }
        (positions, triangles)
    }

    #[test]
    fn two_copies_of_three_pieces_pair_up_whatever_their_order() {
        // Copy one at the origin, copy two 5 further along x, listed interleaved.
        let (positions, triangles) = mesh(&[
            (1.0, [0.0; 3]),
            (0.5, [5.0, 2.0, 0.0]),
            (2.0, [5.0, -4.0, 0.0]),
            (0.5, [0.0, 2.0, 0.0]),
            (1.0, [5.0, 0.0, 0.0]),
            (2.0, [0.0, -4.0, 0.0]),
        ]);
        let found = joined_copies(&positions, &triangles, &[]).expect("copies found");
        assert!((found.shift[0] - 5.0).abs() < 1e-12 && found.shift[1].abs() < 1e-12, "{:?}", found.shift);
        // Pieces 1, 2 and 4 are the second copy (at x = 5), 0, 3 and 5 the first.
        let faces = |pieces: &[u32]| -> Vec<u32> { pieces.iter().flat_map(|&p| 4 * p..4 * p + 4).collect() };
        assert_eq!(found.repeats, faces(&[1, 2, 4]));
        assert_eq!(found.repeated, faces(&[0, 3, 5]));
    }

    #[test]
    fn a_model_with_a_few_repeated_pieces_is_not_copies() {
        // Two pairs of pieces alike, each pair under its own translation: neither pairs up more
        // than 55 % of the area.
        let (positions, triangles) =
            mesh(&[(1.0, [0.0; 3]), (1.0, [5.0, 0.0, 0.0]), (0.9, [0.0, 10.0, 0.0]), (0.9, [3.0, 10.0, 0.0])]);
        assert_eq!(joined_copies(&positions, &triangles, &[]), None);
        // Moved by one translation, the same four pieces are two copies.
        let (positions, triangles) =
            mesh(&[(1.0, [0.0; 3]), (1.0, [5.0, 0.0, 0.0]), (0.9, [0.0, 10.0, 0.0]), (0.9, [5.0, 10.0, 0.0])]);
        assert!(joined_copies(&positions, &triangles, &[]).is_some());
        // One piece alone is no copy, nor two alike in different parts.
        let (positions, triangles) = mesh(&[(1.0, [0.0; 3])]);
        assert_eq!(joined_copies(&positions, &triangles, &[]), None);
        let (positions, triangles) = mesh(&[(1.0, [0.0; 3]), (1.0, [5.0, 0.0, 0.0])]);
        assert_eq!(joined_copies(&positions, &triangles, &[vec![0, 1, 2, 3], vec![4, 5, 6, 7]]), None);
    }
}
