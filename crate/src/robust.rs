//! The `robust` scheme (the default). Its informed layer is a keyed spread-spectrum displacement
//! along the vertex normals, shaped by the lowest harmonics of each patch, every payload bit
//! spread over carriers in many patches; it is read against the original (after registration and
//! resampling onto the original's vertices) by least squares over the surviving vertices and soft
//! correlation. Its blind layer (`blind`) is added on top, for suspects read alone.

use crate::error::{MeshmarkError, Result};
use crate::key::Key;
use crate::model::Model;
use crate::payload::{bit, PAYLOAD_BITS};
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Default strength: the RMS displacement in % of the bounding-box diagonal.
pub const DEFAULT_STRENGTH: f64 = 0.008;

/// Lowest harmonics per patch that carry the mark (k = 1..=HARMONICS; k = 0 is the patch's
/// position). Small meshes use more, so every bit still gets enough carriers.
pub const HARMONICS: usize = 40;

/// Carriers wanted per payload bit before the band is widened on small meshes.
const CARRIERS_PER_BIT: usize = 16;

/// One carrier: a harmonic of a patch, the payload bit it carries and its keyed chip (±1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Carrier {
    /// Frequency index within the patch's basis.
    pub k: usize,
    /// Payload bit (0 = most significant).
    pub bit: usize,
    /// Keyed sign.
    pub chip: f64,
}

/// The keyed carriers of every patch.
pub fn layout(model: &Model, key: &Key) -> Vec<Vec<Carrier>> {
    let patches = model.bases.len().max(1);
    let want = (CARRIERS_PER_BIT * PAYLOAD_BITS).div_ceil(patches);
    let perm = key.permutation(PAYLOAD_BITS);
    let mut counter = 0usize;
    model
        .bases
        .iter()
        .enumerate()
        .map(|(p, b)| {
            // A band of at most a quarter of the patch's spectrum keeps the mark smooth.
            let band = HARMONICS
                .max(want)
                .min(b.len().saturating_sub(1) / 4)
                .max(b.len().min(2).saturating_sub(1));
            let mut chips = key.stream("robust/chips", p as u64);
            (1..=band)
                .map(|k| {
                    let bit = perm[counter % PAYLOAD_BITS];
                    counter += 1;
                    Carrier {
                        k,
                        bit,
                        chip: chips.sign(),
                    }
                })
                .collect()
        })
        .collect()
}

/// Result of a robust embed.
#[derive(Debug, Clone)]
pub struct RobustEmbed {
    /// New welded positions.
    pub positions: Vec<[f64; 3]>,
    /// Carriers used.
    pub capacity: usize,
}

/// Share of the distortion energy (MRMS²) spent on the blind layer; the informed layer gets the rest.
pub const BLIND_SHARE: f64 = 0.6;

/// Embeds `payload` with a total RMS displacement of `strength` % of the bounding-box diagonal:
/// first the informed layer (normal displacements), then the blind layer on top, so that the
/// blind quantizers hold exactly in the output.
pub fn embed(model: &Model, key: &Key, payload: u64, strength: f64) -> Result<RobustEmbed> {
    if !(strength > 0.0 && strength <= 1.0) {
        return Err(MeshmarkError::InvalidArgument(format!(
            "robust strength is the RMS displacement in % of the bounding-box diagonal, in (0, 1]; got {strength}"
        )));
    }
    let lay = layout(model, key);
    let capacity: usize = lay.iter().map(|c| c.len()).sum();
    let mut per_bit = vec![0usize; PAYLOAD_BITS];
    for c in lay.iter().flatten() {
        per_bit[c.bit] += 1;
    }
    let covered = per_bit.iter().filter(|&&c| c > 0).count();
    if covered < PAYLOAD_BITS || capacity < 2 * PAYLOAD_BITS {
        return Err(MeshmarkError::TooSmall {
            capacity,
            needed: PAYLOAD_BITS,
            vertices: model.mesh.vertex_count(),
            covered_bits: covered,
        });
    }
    let original = &model.mesh.positions;
    let target = strength / 100.0 * model.mesh.bbox_diagonal();
    let scale = crate::blind::scale_of(original);
    let level = crate::blind::level_for(BLIND_SHARE.sqrt() * target, scale);
    // The blind layer's real cost, measured, decides what is left for the informed layer.
    let mut probe = original.clone();
    crate::blind::embed(model, key, payload, &mut probe, level);
    let blind_mrms = rms_displacement(original, &probe);
    let informed_mrms = (target * target - blind_mrms * blind_mrms)
        .max((0.3 * target).powi(2))
        .sqrt();
    let mut positions = displace_along_normals(model, &lay, payload, informed_mrms);
    crate::blind::embed(model, key, payload, &mut positions, level);
    Ok(RobustEmbed {
        positions,
        capacity,
    })
}

/// RMS distance between two position lists.
pub fn rms_displacement(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    (a.iter()
        .zip(b)
        .map(|(x, y)| crate::mesh::dist2(*x, *y))
        .sum::<f64>()
        / a.len().max(1) as f64)
        .sqrt()
}

/// The informed layer: positions moved along their normals by the keyed low-harmonic field,
/// scaled to an RMS displacement of `mrms` (absolute units).
fn displace_along_normals(
    model: &Model,
    lay: &[Vec<Carrier>],
    payload: u64,
    mrms: f64,
) -> Vec<[f64; 3]> {
    let n = model.mesh.vertex_count();
    let mut field = vec![0.0f64; n];
    for (basis, carriers) in model.bases.iter().zip(lay) {
        for c in carriers {
            let sigma = if bit(payload, c.bit) { 1.0 } else { -1.0 };
            let col = basis.w.col(c.k);
            for (i, &v) in basis.vertices.iter().enumerate() {
                field[v as usize] += c.chip * sigma * col[i] / basis.sqrt_degree[i];
            }
        }
    }
    let rms = (field.iter().map(|f| f * f).sum::<f64>() / n.max(1) as f64).sqrt();
    let amplitude = if rms > 0.0 { mrms / rms } else { 0.0 };
    let normals = model.mesh.vertex_normals();
    model
        .mesh
        .positions
        .iter()
        .zip(normals.iter().zip(&field))
        .map(|(p, (nrm, f))| {
            let s = amplitude * f;
            [p[0] + s * nrm[0], p[1] + s * nrm[1], p[2] + s * nrm[2]]
        })
        .collect()
}

/// Soft evidence for each payload bit.
#[derive(Debug, Clone)]
pub struct SoftRead {
    /// Correlation of each bit (positive reads 1).
    pub z: Vec<f64>,
    /// Sum of squared carrier contributions: the null variance of any signed sum of `z`.
    pub variance: f64,
    /// Carriers that contributed.
    pub carriers: usize,
    /// Bits with no contributing carrier.
    pub erased_bits: usize,
}

impl SoftRead {
    /// The payload read (sign of each bit's correlation).
    pub fn payload(&self) -> u64 {
        let bits: Vec<bool> = self.z.iter().map(|&z| z > 0.0).collect();
        crate::payload::from_bits(&bits)
    }

    /// `ln` of an upper bound on the chance that an unmarked mesh or a wrong key scores as high:
    /// for one candidate payload σ, `Σ σ_b z_b` is a sum of independent random signs (the chips)
    /// times fixed values, so Hoeffding gives `exp(−t²/2V)`; the decoded payload is the best of
    /// 2⁶⁴ candidates, hence the union bound.
    pub fn ln_p_value(&self) -> f64 {
        let t: f64 = self.z.iter().map(|z| z.abs()).sum();
        ln_tail(t, self.variance) + PAYLOAD_BITS as f64 * std::f64::consts::LN_2
    }

    /// `ln` of the bound for one given payload (no union over candidates).
    pub fn ln_p_value_for(&self, payload: u64) -> f64 {
        let t: f64 = self
            .z
            .iter()
            .enumerate()
            .map(|(b, z)| if bit(payload, b) { *z } else { -z })
            .sum();
        ln_tail(t, self.variance)
    }
}

fn ln_tail(t: f64, v: f64) -> f64 {
    if t <= 0.0 || v <= 0.0 {
        return 0.0;
    }
    (-t * t / (2.0 * v)).min(0.0)
}

/// Reads the mark from `suspect` positions given on the original's welded vertices (`valid`
/// false where the suspect had no surface: erasures). Rigid misalignment left by registration
/// is first removed from the normal displacements.
pub fn read_informed(model: &Model, key: &Key, suspect: &[[f64; 3]], valid: &[bool]) -> SoftRead {
    let lay = layout(model, key);
    let normals = model.mesh.vertex_normals();
    let mut disp: Vec<f64> = model
        .mesh
        .positions
        .iter()
        .zip(suspect)
        .zip(&normals)
        .map(|((x, r), n)| (r[0] - x[0]) * n[0] + (r[1] - x[1]) * n[1] + (r[2] - x[2]) * n[2])
        .collect();
    remove_rigid_residual(&model.mesh.positions, &normals, valid, &mut disp);
    let mut z = vec![0.0; PAYLOAD_BITS];
    let mut variance = 0.0;
    let mut used = 0usize;
    let mut per_bit = vec![0usize; PAYLOAD_BITS];
    for (basis, carriers) in model.bases.iter().zip(&lay) {
        if carriers.is_empty() {
            continue;
        }
        let live: Vec<usize> = (0..basis.len())
            .filter(|&i| valid[basis.vertices[i] as usize])
            .collect();
        if live.len() < 2 * carriers.len() + 4 {
            continue;
        }
        let coeffs = fit(basis, carriers, &live, &disp);
        for (c, a) in carriers.iter().zip(coeffs) {
            let x = c.chip * a;
            z[c.bit] += x;
            variance += x * x;
            used += 1;
            per_bit[c.bit] += 1;
        }
    }
    SoftRead {
        z,
        variance,
        carriers: used,
        erased_bits: per_bit.iter().filter(|&&c| c == 0).count(),
    }
}

/// Least-squares coefficients of the carriers' harmonics fitted to the displacements of the
/// patch's live vertices (degree-weighted, so with every vertex live this is exactly E⁻¹d).
fn fit(
    basis: &crate::spectral::PatchBasis,
    carriers: &[Carrier],
    live: &[usize],
    disp: &[f64],
) -> Vec<f64> {
    let m = carriers.len();
    if live.len() == basis.len() {
        return carriers
            .iter()
            .map(|c| {
                let col = basis.w.col(c.k);
                (0..basis.len())
                    .map(|i| col[i] * basis.sqrt_degree[i] * disp[basis.vertices[i] as usize])
                    .sum()
            })
            .collect();
    }
    // Normal equations (Eᵥᵀ D Eᵥ) a = Eᵥᵀ D d with E = D^{-1/2} W: entries are Σ w_ik w_jk.
    let mut a = Mat::<f64>::zeros(m, m);
    let mut rhs = Mat::<f64>::zeros(m, 1);
    for &i in live {
        let d = disp[basis.vertices[i] as usize] * basis.sqrt_degree[i];
        let row: Vec<f64> = carriers.iter().map(|c| basis.w[(i, c.k)]).collect();
        for r in 0..m {
            rhs[(r, 0)] += row[r] * d;
            for s in 0..=r {
                a[(r, s)] += row[r] * row[s];
            }
        }
    }
    for r in 0..m {
        for s in 0..r {
            a[(s, r)] = a[(r, s)];
        }
        // A light ridge keeps badly covered harmonics from blowing up.
        a[(r, r)] += 1e-6;
    }
    match a.llt(faer::Side::Lower) {
        Ok(llt) => {
            let x = llt.solve(&rhs);
            (0..m).map(|r| x[(r, 0)]).collect()
        }
        Err(_) => vec![0.0; m],
    }
}

/// Removes from normal displacements the part explained by a small rigid motion and scale
/// (n·(t + ω×x + s·x)): registration leaves such a residue, and the keyed mark is orthogonal to it.
fn remove_rigid_residual(
    positions: &[[f64; 3]],
    normals: &[[f64; 3]],
    valid: &[bool],
    disp: &mut [f64],
) {
    let live: Vec<usize> = (0..positions.len()).filter(|&i| valid[i]).collect();
    if live.len() < 50 {
        return;
    }
    let c = {
        let mut c = [0.0; 3];
        for &i in &live {
            for k in 0..3 {
                c[k] += positions[i][k];
            }
        }
        c.map(|x| x / live.len() as f64)
    };
    let regressors = |i: usize| -> [f64; 7] {
        let n = normals[i];
        let x = [
            positions[i][0] - c[0],
            positions[i][1] - c[1],
            positions[i][2] - c[2],
        ];
        let xn = crate::mesh::cross(x, n);
        [
            n[0],
            n[1],
            n[2],
            xn[0],
            xn[1],
            xn[2],
            crate::mesh::dot(x, n),
        ]
    };
    let mut a = Mat::<f64>::zeros(7, 7);
    let mut b = Mat::<f64>::zeros(7, 1);
    for &i in &live {
        let r = regressors(i);
        for p in 0..7 {
            b[(p, 0)] += r[p] * disp[i];
            for q in 0..7 {
                a[(p, q)] += r[p] * r[q];
            }
        }
    }
    let scale = (0..7).map(|p| a[(p, p)]).fold(0.0, f64::max);
    for p in 0..7 {
        a[(p, p)] += 1e-12 * scale.max(1e-300);
    }
    if let Ok(llt) = a.llt(faer::Side::Lower) {
        let x = llt.solve(&b);
        for &i in &live {
            let r = regressors(i);
            disp[i] -= (0..7).map(|p| r[p] * x[(p, 0)]).sum::<f64>();
        }
    }
}
