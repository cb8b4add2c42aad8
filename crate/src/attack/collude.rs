//! Collusion: several buyers' copies of one model (same vertices, same triangles, each marked
//! for its own buyer) combined into one before it leaks — averaged, the median taken, or each
//! region or vertex taken from one copy at random. What a tracer must survive without naming an
//! innocent.

use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;
use crate::numeric::random::Stream;

/// How copies are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// The vertex-wise mean of the copies.
    Mean,
    /// The vertex-wise, coordinate-wise median (the mean of the middle two for an even count).
    Median,
    /// Space cut into a grid of about 64 cells over the bounding box; each cell's vertices from
    /// one copy drawn at random.
    Region,
    /// Each vertex from one copy drawn at random.
    Vertex,
}

impl Combine {
    /// The combinations by name: "mean", "median", "region" (alias "patch"), "vertex".
    pub fn from_name(name: &str) -> Result<Combine> {
        match name {
            "mean" => Ok(Combine::Mean),
            "median" => Ok(Combine::Median),
            "region" | "patch" => Ok(Combine::Region),
            "vertex" => Ok(Combine::Vertex),
            other => Err(MeshmarkError::InvalidArgument(format!(
                "unknown combination '{other}'; available: mean, median, region, vertex"
            ))),
        }
    }
}

/// Cells per axis of the region grid.
const GRID: usize = 4;

/// Combines `copies` (at least one, all with the same vertex count; triangles from the first)
/// with `how`; `seed` draws the copy of each region or vertex.
pub fn collude(copies: &[&RawMesh], how: Combine, seed: u64) -> Result<RawMesh> {
    let first = copies.first().ok_or_else(|| MeshmarkError::InvalidArgument("no copies to combine".into()))?;
    let n = first.positions.len();
    if copies.iter().any(|c| c.positions.len() != n) {
        return Err(MeshmarkError::Mismatch("the copies to combine have different vertex counts".into()));
    }
    let k = copies.len();
    let mut rng = Stream::from_u64(seed);
    let positions: Vec<[f64; 3]> = match how {
        Combine::Mean => (0..n)
            .map(|v| {
                let mut s = [0.0; 3];
                for c in copies {
                    for (a, x) in s.iter_mut().zip(c.positions[v]) {
                        *a += x;
                    }
                }
                s.map(|a| a / k as f64)
            })
            .collect(),
        Combine::Median => (0..n)
            .map(|v| {
                [0, 1, 2].map(|axis| {
                    let mut xs: Vec<f64> = copies.iter().map(|c| c.positions[v][axis]).collect();
                    xs.sort_by(f64::total_cmp);
                    if k % 2 == 1 {
                        xs[k / 2]
                    } else {
                        0.5 * (xs[k / 2 - 1] + xs[k / 2])
                    }
                })
            })
            .collect(),
        Combine::Vertex => (0..n).map(|v| copies[rng.below(k as u64) as usize].positions[v]).collect(),
        Combine::Region => {
            let (lo, hi) = bounds(&first.positions);
            let choice: Vec<usize> = (0..GRID * GRID * GRID).map(|_| rng.below(k as u64) as usize).collect();
            (0..n)
                .map(|v| {
                    let p = first.positions[v];
                    let cell = (0..3).fold(0, |acc, a| {
                        let t = if hi[a] > lo[a] { (p[a] - lo[a]) / (hi[a] - lo[a]) } else { 0.0 };
                        acc * GRID + ((t * GRID as f64) as usize).min(GRID - 1)
                    });
                    copies[choice[cell]].positions[v]
                })
                .collect()
        }
    };
    Ok(RawMesh { positions, triangles: first.triangles.clone() })
}

fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn copy(shift: f64) -> RawMesh {
        RawMesh {
            positions: vec![[shift, 0.0, 0.0], [1.0 + shift, 0.0, 0.0], [0.0, 1.0, shift]],
            triangles: vec![[0, 1, 2]],
        }
    }

    #[test]
    fn combinations_pick_from_the_copies() {
        let (a, b, c) = (copy(0.0), copy(0.3), copy(0.9));
        let all = [&a, &b, &c];
        assert!((collude(&all, Combine::Mean, 0).unwrap().positions[0][0] - 0.4).abs() < 1e-15);
        assert_eq!(collude(&all, Combine::Median, 0).unwrap().positions[0], [0.3, 0.0, 0.0]);
        for how in [Combine::Vertex, Combine::Region] {
            let m = collude(&all, how, 7).unwrap();
            for (v, p) in m.positions.iter().enumerate() {
                assert!(all.iter().any(|c| c.positions[v] == *p));
            }
        }
        let short = RawMesh { positions: vec![[0.0; 3]], triangles: vec![] };
        assert!(collude(&[&a, &short], Combine::Mean, 0).is_err());
        assert!(Combine::from_name("max").is_err());
    }
}
