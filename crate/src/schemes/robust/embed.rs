//! The robust scheme's embed: three layers within one distortion budget, the informed layer
//! first, the spectral blind layer on top, so its quantizers hold exactly in the output, and the
//! radial layer last.

use super::params::{BLIND_SHARE, RADIAL_SHARE};
use super::{blind, informed, radial};
use crate::error::{MeshmarkError, Result};
use crate::numeric::vec3::dist2;
use crate::schemes::code::CODED_BITS;
use crate::schemes::key::Key;
use crate::schemes::payload::PAYLOAD_BITS;
use crate::spectral::Model;

/// Result of a robust embed.
#[derive(Debug, Clone)]
pub struct RobustEmbed {
    /// New welded positions.
    pub positions: Vec<[f64; 3]>,
    /// Carriers used.
    pub capacity: usize,
}

/// Embeds `payload` with a total RMS displacement of `strength` % of the bounding-box diagonal:
/// first the informed layer (normal displacements), then the spectral blind layer on top, so
/// its quantizers hold exactly in the output, and last the radial layer, whose per-vertex
/// lattices the others would blur.
pub fn embed(model: &Model, key: &Key, payload: u64, strength: f64) -> Result<RobustEmbed> {
    if !(strength > 0.0 && strength <= 1.0) {
        return Err(MeshmarkError::InvalidArgument(format!(
            "robust strength is the RMS displacement in % of the bounding-box diagonal, in (0, 1]; got {strength}"
        )));
    }
    let lay = informed::layout(model, key);
    let capacity: usize = lay.iter().map(|c| c.len()).sum();
    // Every coded bit needs a carrier; short of that, say how many payload bits the carriers
    // would hold at the code's rate.
    if capacity < CODED_BITS {
        return Err(MeshmarkError::TooSmall {
            capacity,
            needed: PAYLOAD_BITS,
            vertices: model.mesh.vertex_count(),
            covered_bits: capacity * PAYLOAD_BITS / CODED_BITS,
        });
    }
    let original = &model.mesh.positions;
    let whole = strength / 100.0 * model.mesh.bbox_diagonal();
    // A proxy's blind layer could not be read: a marked copy's own proxy falls on other cells,
    // so it would get other patches. The informed layer takes the whole budget there.
    if model.mesh.reduction().is_some() {
        let positions = informed::displace_along_normals(model, &lay, payload, whole);
        return Ok(RobustEmbed { positions, capacity });
    }
    // The radial layer's share aside, the informed and the spectral blind layer share the rest.
    let target = whole * (1.0 - RADIAL_SHARE).sqrt();
    // The blind layer's level follows from the strength alone (so a reader can guess it); its
    // real cost, measured, is capped and decides what is left for the informed layer.
    let mut level = blind::level_for_strength(strength);
    let mut probe;
    let mut blind_mrms;
    loop {
        probe = original.clone();
        blind::embed(model, key, payload, &mut probe, level);
        blind_mrms = rms_displacement(original, &probe);
        if blind_mrms <= 1.2 * BLIND_SHARE.sqrt() * target || level <= *blind::LEVELS.start() {
            break;
        }
        level -= 1;
    }
    let informed_mrms = (target * target - blind_mrms * blind_mrms).max((0.3 * target).powi(2)).sqrt();
    let mut positions = informed::displace_along_normals(model, &lay, payload, informed_mrms);
    blind::embed(model, key, payload, &mut positions, level);
    // The radial layer last: it snaps each vertex's distance onto a lattice, which the other
    // layers' moves (of 0.005 % of the diagonal and more) would blur, while its own moves, a
    // fine noise of 0.0025 %, change their readings by much less than an attack of noise 0.05 %.
    let triangles = &model.mesh.triangles;
    if let Some(radial_level) = radial::level_for_strength(strength, &positions, triangles) {
        radial::embed(key, payload, &mut positions, triangles, radial_level);
    }
    Ok(RobustEmbed { positions, capacity })
}

/// RMS distance between two position lists.
pub fn rms_displacement(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| dist2(*x, *y)).sum::<f64>() / a.len().max(1) as f64).sqrt()
}
