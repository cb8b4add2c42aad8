//! The robust scheme's informed layer: a keyed spread-spectrum displacement along the vertex
//! normals, shaped by the lowest harmonics of each patch, carrying the payload's convolutional
//! codeword (`code`), every coded bit spread over carriers in many patches. It is read against
//! the original (after registration and resampling onto the original's vertices) by least
//! squares over the surviving vertices and soft correlation.

use super::params::band;
use crate::mesh::predictable::Predictable;
use crate::schemes::code::{self, CODED_BITS};
use crate::schemes::key::Key;
use crate::schemes::payload::PAYLOAD_BITS;
use crate::spectral::Model;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// One carrier: a harmonic of a patch, the coded bit it carries and its keyed chip (±1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Carrier {
    /// Frequency index within the patch's basis.
    pub k: usize,
    /// Index of the coded bit in the codeword.
    pub bit: usize,
    /// Keyed sign.
    pub chip: f64,
}

/// The keyed carriers of every patch.
pub fn layout(model: &Model, key: &Key) -> Vec<Vec<Carrier>> {
    let patches = model.bases.len();
    let perm = key.permutation(CODED_BITS);
    let mut counter = 0usize;
    model
        .bases
        .iter()
        .enumerate()
        .map(|(p, b)| {
            let band = band(b.len(), patches);
            let mut chips = key.stream("robust/chips", p as u64);
            (1..=band)
                .map(|k| {
                    let bit = perm[counter % CODED_BITS];
                    counter += 1;
                    Carrier { k, bit, chip: chips.sign() }
                })
                .collect()
        })
        .collect()
}

/// The informed layer: positions moved along their normals by the keyed low-harmonic field,
/// scaled to an RMS displacement of `mrms` (absolute units).
pub(super) fn displace_along_normals(model: &Model, lay: &[Vec<Carrier>], payload: u64, mrms: f64) -> Vec<[f64; 3]> {
    let n = model.mesh.vertex_count();
    let codeword = code::encode(payload);
    let mut field = vec![0.0f64; n];
    let mut sum = Vec::new();
    for (basis, carriers) in model.bases.iter().zip(lay) {
        // The columns' weighted sum first, then one division per vertex by its √degree.
        sum.clear();
        sum.resize(basis.len(), 0.0f64);
        for c in carriers {
            let weight = if codeword[c.bit] { c.chip } else { -c.chip };
            for (s, &w) in sum.iter_mut().zip(basis.w.col(c.k).iter()) {
                *s += weight * w;
            }
        }
        for ((&v, s), d) in basis.vertices.iter().zip(&sum).zip(&basis.sqrt_degree) {
            field[v as usize] += s / d;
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

/// Soft evidence for each coded bit.
#[derive(Debug, Clone)]
pub struct SoftRead {
    /// Correlation of each coded bit (positive reads 1).
    pub z: Vec<f64>,
    /// Per coded bit, the sum of its squared carrier contributions: the null variance of `z[b]`.
    pub bit_variance: Vec<f64>,
    /// Carriers that contributed.
    pub carriers: usize,
    /// Coded bits with no contributing carrier (the decoder treats them as erasures).
    pub erased_bits: usize,
}

impl SoftRead {
    /// The payload read: the one whose codeword correlates best with the soft values. The raw
    /// correlations, noise-weighted carrier sums, are the coded bits' log-likelihood ratios up to
    /// a common factor, which is what the decoder wants (the normalised ones saturate at a few
    /// carriers per bit).
    pub fn payload(&self) -> u64 {
        code::decode(&self.z).0
    }

    /// Each bit's correlation over its null standard deviation (0 for an erased bit): the soft
    /// evidence candidate tests score codewords against.
    pub fn normalized(&self) -> Vec<f64> {
        self.z.iter().zip(&self.bit_variance).map(|(z, v)| if *v > 0.0 { z / v.sqrt() } else { 0.0 }).collect()
    }

    /// `ln` of an upper bound on the chance that an unmarked mesh or a wrong key scores as high.
    /// For one candidate codeword c, `S = Σ c_j z_j / sd_j` is a sum of independent random signs
    /// (the keyed chips) times values that do not depend on them, with squared weights summing to
    /// the number of live coded bits `m`; Hoeffding bounds `P(S ≥ t)` by `exp(−t²/2m)`. The
    /// decoded payload is one of 2⁶⁴ codewords, with `t` its correlation, hence the union bound.
    pub fn ln_p_value(&self) -> f64 {
        let t = code::correlation(self.payload(), &self.normalized());
        (ln_tail(t, self.live_bits()) + PAYLOAD_BITS as f64 * std::f64::consts::LN_2).min(0.0)
    }

    /// `ln` of the bound for one given payload (no union over candidates).
    pub fn ln_p_value_for(&self, payload: u64) -> f64 {
        ln_tail(code::correlation(payload, &self.normalized()), self.live_bits())
    }

    fn live_bits(&self) -> f64 {
        self.bit_variance.iter().filter(|&&v| v > 0.0).count() as f64
    }
}

fn ln_tail(t: f64, v: f64) -> f64 {
    if t <= 0.0 || v <= 0.0 {
        return 0.0;
    }
    (-t * t / (2.0 * v)).min(0.0)
}

/// Reads the mark from `suspect` positions given on the original's welded vertices (`valid`
/// false where the suspect had no surface: erasures). What the original predicts of the
/// displacements (see `remove_predictable`) is removed first.
pub fn read(model: &Model, key: &Key, suspect: &[[f64; 3]], valid: &[bool]) -> SoftRead {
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
    remove_predictable(model, &normals, valid, &mut disp);
    let mut z = vec![0.0; CODED_BITS];
    let mut bit_variance = vec![0.0; CODED_BITS];
    let mut used = 0usize;
    let mut per_bit = vec![0usize; CODED_BITS];
    let mut fits: Vec<(&Vec<Carrier>, Vec<f64>, f64)> = Vec::new();
    for (basis, carriers) in model.bases.iter().zip(&lay) {
        if carriers.is_empty() {
            continue;
        }
        let live: Vec<usize> = (0..basis.len()).filter(|&i| valid[basis.vertices[i] as usize]).collect();
        if live.len() < 2 * carriers.len() + 4 {
            continue;
        }
        let (coeffs, residual) = fit(basis, carriers, &live, &disp);
        fits.push((carriers, coeffs, residual));
    }
    // Each patch weighs in by the inverse of its residual noise, so a patch cut by a crop or
    // remeshed badly says less than one that came through intact; but never more than a typical
    // patch: a flat patch fits almost exactly (what disturbs it lies inside the band), and
    // letting it dominate would leave each bit with one voice.
    let mut residuals: Vec<f64> = fits.iter().map(|f| f.2).collect();
    residuals.sort_by(f64::total_cmp);
    let floor = residuals.get(residuals.len() / 2).copied().unwrap_or(0.0).max(1e-300);
    for (carriers, coeffs, residual) in fits {
        let weight = 1.0 / residual.max(floor);
        for (c, a) in carriers.iter().zip(coeffs) {
            let x = weight * c.chip * a;
            z[c.bit] += x;
            bit_variance[c.bit] += x * x;
            used += 1;
            per_bit[c.bit] += 1;
        }
    }
    SoftRead { z, bit_variance, carriers: used, erased_bits: per_bit.iter().filter(|&&c| c == 0).count() }
}

/// Huber's threshold on a patch's residuals, in robust standard deviations (1.4826 × their
/// median absolute value): residuals beyond it count only up to it. The displacements a
/// simplification, subdivision or crop leaves are heavy-tailed, a few vertices where the surface
/// changed most carrying most of the error; least squares let them swing every carrier of the
/// patch. At 2 (about 99 % of least squares' efficiency under Gaussian noise) fandisk's
/// quantization to 9 bits lost its exact read (0 → 0.11 on the robustness suite: on its flat
/// faces the rounding is one offset per face, which clipping bends); at 3 too; at 4 every cell
/// that read 0 still does.
const HUBER: f64 = 4.0;

/// Rounds of Huber's pseudo-observation algorithm after the least-squares start: each clips the
/// residuals at the threshold and fits again. The algorithm converges slowly from a start that
/// large errors have swung (the threshold shrinks only as the fit improves): four rounds left
/// the unit test's patch at a quarter of least squares' error and ten converge it. On the
/// robustness suite (at a threshold of 2) ten read cow's smoothing 10 with 0 bit errors (four:
/// 0.12) and the truck's crop 30 % worse (0.36 against 0.20, both found by the candidate test),
/// the rest alike. Each round costs one more solve of the patch, small beside registration.
const HUBER_ROUNDS: usize = 10;

/// Robust coefficients of the carriers' harmonics fitted to the displacements of the patch's
/// live vertices, and the patch's noise level: the mean squared residual per degree of freedom,
/// unclipped, so a patch whose surface changed in places still says less than an intact one
/// (clipped, such patches outvoted intact ones after crops). The fit is degree-weighted least
/// squares (with every vertex live exactly E⁻¹d) made robust by Huber's algorithm (`HUBER`,
/// `HUBER_ROUNDS`): the data are replaced by the fit plus the clipped residuals and fitted
/// again. Nothing here depends on the keyed chips (only on which harmonics are carriers), so the
/// p-values' independence holds.
fn fit(basis: &crate::spectral::PatchBasis, carriers: &[Carrier], live: &[usize], disp: &[f64]) -> (Vec<f64>, f64) {
    let m = carriers.len();
    let observed: Vec<f64> = live.iter().map(|&i| disp[basis.vertices[i] as usize]).collect();
    let solver = Solver::new(basis, carriers, live);
    let mut coeffs = solver.solve(&observed);
    let mut fitted = vec![0.0; live.len()];
    let mut residual = vec![0.0; live.len()];
    let mut data = vec![0.0; live.len()];
    for round in 0..=HUBER_ROUNDS {
        for (j, &i) in live.iter().enumerate() {
            fitted[j] =
                carriers.iter().zip(&coeffs).map(|(c, a)| basis.w[(i, c.k)] * a).sum::<f64>() / basis.sqrt_degree[i];
            residual[j] = observed[j] - fitted[j];
        }
        if round == HUBER_ROUNDS {
            break;
        }
        let mut sizes: Vec<f64> = residual.iter().map(|r| r.abs()).collect();
        let mid = sizes.len() / 2;
        let (_, median, _) = sizes.select_nth_unstable_by(mid, f64::total_cmp);
        let clip = HUBER * 1.4826 * *median;
        if !clip.is_finite() || clip <= 0.0 {
            break;
        }
        for j in 0..live.len() {
            data[j] = fitted[j] + residual[j].clamp(-clip, clip);
        }
        coeffs = solver.solve(&data);
    }
    let sse: f64 = residual.iter().map(|r| r * r).sum();
    let dof = (live.len() as f64 - m as f64).max(1.0);
    (coeffs, sse / dof)
}

/// Degree-weighted least squares onto a patch's carrier harmonics over its live vertices,
/// factored once for the several right-hand sides of Huber's rounds.
struct Solver<'a> {
    basis: &'a crate::spectral::PatchBasis,
    carriers: &'a [Carrier],
    live: &'a [usize],
    factor: Factor,
}

/// How a patch's least squares is solved.
enum Factor {
    /// Every vertex is live: the columns are orthonormal and the solve is a projection.
    Orthonormal,
    /// Some vertices are erased: the Cholesky factor of the ridged normal equations.
    Ridged(faer::linalg::solvers::Llt<f64>),
    /// The normal equations could not be factored: the patch reads as zero.
    Singular,
}

impl<'a> Solver<'a> {
    fn new(basis: &'a crate::spectral::PatchBasis, carriers: &'a [Carrier], live: &'a [usize]) -> Solver<'a> {
        if live.len() == basis.len() {
            return Solver { basis, carriers, live, factor: Factor::Orthonormal };
        }
        // Normal equations (Eᵥᵀ D Eᵥ) a = Eᵥᵀ D d with E = D^{-1/2} W: entries are Σ w_ik w_jk.
        let m = carriers.len();
        let mut a = Mat::<f64>::zeros(m, m);
        for &i in live {
            let row: Vec<f64> = carriers.iter().map(|c| basis.w[(i, c.k)]).collect();
            for r in 0..m {
                for s in 0..=r {
                    a[(r, s)] += row[r] * row[s];
                }
            }
        }
        let mean_diag = (0..m).map(|r| a[(r, r)]).sum::<f64>() / m.max(1) as f64;
        for r in 0..m {
            for s in 0..r {
                a[(s, r)] = a[(r, s)];
            }
            // Ridge: harmonics the live vertices barely see are shrunk instead of blown up.
            a[(r, r)] += 0.05 * mean_diag;
        }
        let factor = match a.llt(faer::Side::Lower) {
            Ok(llt) => Factor::Ridged(llt),
            Err(_) => Factor::Singular,
        };
        Solver { basis, carriers, live, factor }
    }

    /// The coefficients fitted to `data`, one value per live vertex.
    fn solve(&self, data: &[f64]) -> Vec<f64> {
        let (basis, m) = (self.basis, self.carriers.len());
        match &self.factor {
            Factor::Orthonormal => self
                .carriers
                .iter()
                .map(|c| {
                    let col = basis.w.col(c.k);
                    self.live.iter().zip(data).map(|(&i, d)| col[i] * basis.sqrt_degree[i] * d).sum()
                })
                .collect(),
            Factor::Ridged(llt) => {
                let mut rhs = Mat::<f64>::zeros(m, 1);
                for (&i, d) in self.live.iter().zip(data) {
                    let d = d * basis.sqrt_degree[i];
                    for (r, c) in self.carriers.iter().enumerate() {
                        rhs[(r, 0)] += basis.w[(i, c.k)] * d;
                    }
                }
                let x = llt.solve(&rhs);
                (0..m).map(|r| x[(r, 0)]).collect()
            }
            Factor::Singular => vec![0.0; m],
        }
    }
}

/// Removes from the normal displacements what the original itself predicts
/// ([`Predictable`]): a small rigid motion and scale left by registration, and the normal part
/// of the umbrella directions in which smoothing and subdivision move a surface. The keyed mark
/// is nearly orthogonal to all of these, so fitting them costs it little.
fn remove_predictable(model: &Model, normals: &[[f64; 3]], valid: &[bool], disp: &mut [f64]) {
    let positions = &model.mesh.positions;
    let live: Vec<usize> = (0..positions.len()).filter(|&i| valid[i]).collect();
    let predictable = Predictable::new(positions, &model.mesh.triangles, &model.adjacency, normals);
    if let Some(fit) = predictable.fit(&live, disp) {
        for &i in &live {
            disp[i] -= predictable.normal_part(&fit, i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::PatchBasis;

    /// A patch of `n` vertices whose basis is the orthonormal cosine basis (the path graph's
    /// harmonics), every degree 1, and `m` carriers on harmonics 1..=m.
    fn cosine_patch(n: usize, m: usize) -> (PatchBasis, Vec<Carrier>) {
        let w = Mat::<f64>::from_fn(n, n, |i, k| {
            let s = if k == 0 { (1.0 / n as f64).sqrt() } else { (2.0 / n as f64).sqrt() };
            s * (std::f64::consts::PI * (i as f64 + 0.5) * k as f64 / n as f64).cos()
        });
        let basis = PatchBasis {
            vertices: (0..n as u32).collect(),
            eigenvalues: (0..n).map(|k| k as f64 / n as f64).collect(),
            w,
            sqrt_degree: vec![1.0; n],
        };
        let carriers = (1..=m).map(|k| Carrier { k, bit: k % CODED_BITS, chip: 1.0 }).collect();
        (basis, carriers)
    }

    /// Displacements made of known coefficients, a deterministic small noise and, at every
    /// `spike`-th vertex, a large error such as a simplification leaves where the surface changed.
    fn displacements(basis: &PatchBasis, truth: &[f64], spike: usize) -> Vec<f64> {
        (0..basis.len())
            .map(|i| {
                let mark: f64 = truth.iter().enumerate().map(|(j, a)| a * basis.w[(i, j + 1)]).sum();
                let noise = 0.01 * ((i as f64 * 12.9898).sin() * 43758.5453).fract();
                let error = if spike > 0 && i % spike == 3 { 5.0 } else { 0.0 };
                mark + noise + error
            })
            .collect()
    }

    fn distance(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
    }

    #[test]
    fn a_few_large_errors_do_not_swing_the_patch_fit() {
        let (basis, carriers) = cosine_patch(300, 20);
        let truth: Vec<f64> = (0..20).map(|k| if k % 3 == 0 { 1.0 } else { -0.5 }).collect();
        let disp = displacements(&basis, &truth, 25);
        let all: Vec<usize> = (0..basis.len()).collect();
        let least_squares = Solver::new(&basis, &carriers, &all).solve(&disp);
        let (robust, _) = fit(&basis, &carriers, &all, &disp);
        let (ls, hub) = (distance(&least_squares, &truth), distance(&robust, &truth));
        assert!(hub < ls / 4.0, "robust fit {hub} vs least squares {ls}");
        // The same with erasures: a third of the vertices gone, the ridged path.
        let live: Vec<usize> = (0..basis.len()).filter(|i| i % 3 != 0).collect();
        let least_squares = Solver::new(&basis, &carriers, &live).solve(&disp);
        let (robust, _) = fit(&basis, &carriers, &live, &disp);
        let (ls, hub) = (distance(&least_squares, &truth), distance(&robust, &truth));
        assert!(hub < ls / 4.0, "with erasures: robust fit {hub} vs least squares {ls}");
    }

    #[test]
    fn without_large_errors_the_fit_is_least_squares() {
        let (basis, carriers) = cosine_patch(300, 20);
        let truth: Vec<f64> = (0..20).map(|k| (k as f64 * 0.7).sin()).collect();
        let disp = displacements(&basis, &truth, 0);
        let all: Vec<usize> = (0..basis.len()).collect();
        let least_squares = Solver::new(&basis, &carriers, &all).solve(&disp);
        let (robust, noise) = fit(&basis, &carriers, &all, &disp);
        assert!(distance(&robust, &least_squares) < 0.01 * distance(&least_squares, &truth).max(1e-3));
        assert!(noise < 1e-4, "noise level {noise}");
    }
}
