//! Quantization attack: each axis of the bounding box is split into 2^R evenly spaced levels
//! (the box's faces included) and every coordinate is rounded to the nearest level.

use super::unweld;
use crate::error::Result;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::numeric::minmax;

/// Rounds every welded vertex to the `2^bits`-level grid of the (welded) bounding box.
pub fn quantize(mesh: &RawMesh, bits: u32) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let (lo, hi) = minmax::bounds(&w.positions);
    let steps = ((1u64 << bits) - 1) as f64;
    let moved: Vec<[f64; 3]> = w
        .positions
        .iter()
        .map(|p| {
            let mut q = *p;
            for k in 0..3 {
                let ext = hi[k] - lo[k];
                if ext > 0.0 {
                    let level = ((p[k] - lo[k]) / ext * steps).round();
                    q[k] = lo[k] + level * (ext / steps);
                }
            }
            q
        })
        .collect();
    Ok(unweld(mesh, &w, &moved))
}
