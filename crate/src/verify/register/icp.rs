//! Trimmed ICP with scale against the original's surface: point-to-point steps against surface
//! samples (robust from far-off starts and cheap, to rank starting poses) and point-to-plane
//! Gauss–Newton steps against the exact surface (fast final convergence), both trimmed by the
//! overlap estimate of TrICP.

// Matrix and moment arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::options::RegisterOptions;
use super::orientation::absolute_orientation;
use crate::mesh::spatial::{spatial_order, KdTree, SurfacePoint, TriangleBvh};
use crate::numeric::dense::solve;
use crate::numeric::mat3::{mat_mul, mat_vec, quaternion_to_matrix, transpose};
use crate::numeric::similarity::Similarity;
use crate::numeric::vec3::{cross, dot, sub};

/// Overlap penalty power of pose ranking, in halves (TrICP's 1.5).
const RANK_POWER: u32 = 3;

/// Overlap penalty power of the point-to-plane refinement, in halves (4; see [`trim`]).
const REFINE_POWER: u32 = 8;

/// Points farther than this from the original (normalised units: 10 % of the diagonal) count
/// as outliers without finding their exact distance: queries far from a surface are slow.
const FAR: f64 = 0.1;

/// Residuals below this (normalised units: 1 % of the diagonal) are never trimmed from a
/// point-to-plane step.
const INLIER_FLOOR: f64 = 0.01;

/// Noise floor of the trimmed RMS in the overlap estimate (normalised units, 0.01 % of the
/// diagonal): an exact copy has zero residuals at every share, and the floor makes "all" win.
const RMS_FLOOR: f64 = 1e-4;

/// A similarity in normalised coordinates (kept separate from [`Similarity`] only by meaning).
pub(super) type Sim = Similarity;

/// Result of refining one starting pose.
#[derive(Debug, Clone, Copy)]
pub(super) struct Fit {
    pub(super) sim: Sim,
    /// Trimming score divided by the scale, so it compares poses in the suspect's own units
    /// (shrinking the suspect onto a small patch cannot look like a good fit).
    pub(super) score: f64,
    pub(super) rms: f64,
    pub(super) overlap: f64,
}

/// The original's surface as ICP fits against it, in normalised coordinates: its BVH and face
/// normals for exact distances, and area-uniform samples in a kd-tree for cheap ones.
#[derive(Debug, Clone)]
pub(super) struct Surface {
    pub(super) bvh: TriangleBvh,
    /// Unit face normals of the normalised original, by triangle index.
    pub(super) face_normals: Vec<[f64; 3]>,
    /// kd-tree over area-uniform surface samples, for cheap ranking of starting poses.
    pub(super) samples: KdTree,
    /// The triangle each surface sample lies on (by sample index): a close starting bound for
    /// exact closest-point queries near that sample.
    pub(super) sample_triangles: Vec<u32>,
}

impl Surface {
    /// Trimmed point-to-point ICP with scale (closed form of Horn/Umeyama on the inliers) against
    /// the surface samples: robust from far-off starts and cheap, used to rank starting poses.
    pub(super) fn icp_point(
        &self,
        pts: &[[f64; 3]],
        init: Sim,
        iters: usize,
        exact: bool,
        opts: &RegisterOptions,
    ) -> Fit {
        let mut sim = init;
        let mut targets = vec![[0.0; 3]; pts.len()];
        let mut d2 = vec![0.0; pts.len()];
        let mut sorted = Vec::with_capacity(pts.len());
        let mut inl = Vec::with_capacity(pts.len());
        // Each point's nearest sample at the previous pose: the next query starts from it.
        let mut near = vec![usize::MAX; pts.len()];
        let order = spatial_order(pts);
        for it in 0..=iters {
            for &i in &order {
                let (i, p) = (i as usize, pts[i as usize]);
                let (j, dd) = self.samples.nearest_hinted(sim.apply(p), near[i]).expect("samples");
                near[i] = j;
                targets[i] = self.samples.point(j);
                d2[i] = dd;
            }
            let (xi, rms, thr, score) = trim(&d2, opts.min_overlap, RANK_POWER, &mut sorted);
            if it == iters {
                if !exact {
                    return Fit { sim, score: score / sim.scale, rms, overlap: xi };
                }
                break;
            }
            inl.clear();
            inl.extend((0..pts.len()).filter(|&i| d2[i] <= thr));
            match absolute_orientation(pts, &targets, &inl) {
                Some(s) => sim = s,
                None => break,
            }
        }
        // Rank by exact distances to the surface: the samples' spacing puts a floor under the
        // residuals that hides small distinguishing parts (a spout, a handle).
        for &i in &order {
            let (i, p) = (i as usize, pts[i as usize]);
            let hint = self.sample_triangles[near[i]];
            d2[i] = self.surface_d2_hinted(sim.apply(p), hint).map_or(FAR * FAR, |h| h.distance2);
        }
        let (xi, rms, _, score) = trim(&d2, opts.min_overlap, RANK_POWER, &mut sorted);
        Fit { sim, score: score / sim.scale, rms, overlap: xi }
    }

    /// Closest point of the original within [`FAR`], or `None` (an outlier whatever it is).
    fn surface_d2(&self, x: [f64; 3]) -> Option<SurfacePoint> {
        self.bvh.closest_point_within(x, FAR * FAR)
    }

    /// [`Reference::surface_d2`] starting from the triangle `hint` (`u32::MAX`: none), the
    /// answer for the same point at the previous pose: ICP moves points little between steps,
    /// so the old triangle bounds the search tightly. The answer is the same as without it.
    fn surface_d2_hinted(&self, x: [f64; 3], hint: u32) -> Option<SurfacePoint> {
        if hint == u32::MAX {
            self.surface_d2(x)
        } else {
            self.bvh.closest_point_hinted(x, FAR * FAR, hint)
        }
    }

    /// Trimmed point-to-plane ICP with scale (Gauss–Newton on rotation, translation and scale,
    /// with a small point-to-point term against sliding) against the BVH: fast final convergence.
    /// Returns the best state seen (a Gauss–Newton step need not descend).
    pub(super) fn icp_plane(&self, pts: &[[f64; 3]], init: Sim, iters: usize, opts: &RegisterOptions) -> Fit {
        const POINT_WEIGHT: f64 = 0.1;
        const CONVERGED: f64 = 1e-9;
        let mut sim = init;
        let n = pts.len();
        let mut xs = vec![[0.0; 3]; n];
        let mut ys = vec![[0.0; 3]; n];
        let mut ns = vec![[0.0; 3]; n];
        let mut d2 = vec![0.0; n];
        let mut hints = vec![u32::MAX; n];
        let mut sorted = Vec::with_capacity(n);
        let mut inl: Vec<usize> = Vec::with_capacity(n);
        let mut fit = Fit { sim, score: f64::INFINITY, rms: f64::INFINITY, overlap: 0.0 };
        let mut converged = false;
        let order = spatial_order(pts);
        for it in 0..=iters {
            for &i in &order {
                let i = i as usize;
                let x = sim.apply(pts[i]);
                xs[i] = x;
                if hints[i] == u32::MAX {
                    // No answer yet: the triangle of the nearest surface sample bounds the first
                    // search far more tightly than FAR (a kd-tree query costs much less).
                    hints[i] = self.samples.nearest(x).map_or(u32::MAX, |(j, _)| self.sample_triangles[j]);
                }
                match self.surface_d2_hinted(x, hints[i]) {
                    Some(h) => {
                        hints[i] = h.triangle;
                        ys[i] = h.point;
                        ns[i] = self.face_normals[h.triangle as usize];
                        d2[i] = h.distance2;
                    }
                    None => {
                        // Beyond FAR: an outlier that the trimming below never keeps.
                        ys[i] = x;
                        ns[i] = [0.0; 3];
                        d2[i] = f64::INFINITY;
                    }
                }
            }
            let (xi, rms, thr, score) = trim(&d2, opts.min_overlap, REFINE_POWER, &mut sorted);
            let current = Fit { sim, score: score / sim.scale, rms, overlap: xi };
            if current.score <= fit.score {
                fit = current;
            }
            if it == iters || converged {
                break;
            }
            inl.clear();
            // Points within INLIER_FLOOR always take part: they are what pins a weakly
            // constrained direction (the turn of a near-symmetric shape), and trimming them
            // would leave it unconverged.
            let thr = thr.max(INLIER_FLOOR * INLIER_FLOOR);
            inl.extend((0..n).filter(|&i| d2[i] <= thr && d2[i].is_finite()));
            if inl.len() < 7 {
                break;
            }
            // Centre of the inliers, so rotation and scale do not couple with translation.
            let mut c = [0.0; 3];
            for &i in &inl {
                for k in 0..3 {
                    c[k] += xs[i][k];
                }
            }
            let inv = 1.0 / inl.len() as f64;
            c = [c[0] * inv, c[1] * inv, c[2] * inv];
            let mut ata = [[0.0f64; 7]; 7];
            let mut atb = [0.0f64; 7];
            let mut add_row = |j: [f64; 7], r: f64, w: f64| {
                for a in 0..7 {
                    atb[a] -= w * j[a] * r;
                    for b in a..7 {
                        ata[a][b] += w * j[a] * j[b];
                    }
                }
            };
            let w = POINT_WEIGHT * POINT_WEIGHT;
            for &i in &inl {
                let q = sub(xs[i], c);
                let nn = ns[i];
                let e = sub(xs[i], ys[i]);
                let qn = cross(q, nn);
                add_row([qn[0], qn[1], qn[2], nn[0], nn[1], nn[2], dot(nn, q)], dot(nn, e), 1.0);
                add_row([0.0, q[2], -q[1], 1.0, 0.0, 0.0, q[0]], e[0], w);
                add_row([-q[2], 0.0, q[0], 0.0, 1.0, 0.0, q[1]], e[1], w);
                add_row([q[1], -q[0], 0.0, 0.0, 0.0, 1.0, q[2]], e[2], w);
            }
            for a in 0..7 {
                for b in 0..a {
                    ata[a][b] = ata[b][a];
                }
            }
            let tr: f64 = (0..7).map(|a| ata[a][a]).sum();
            for (a, row) in ata.iter_mut().enumerate() {
                row[a] += 1e-12 * tr;
            }
            let Some(dx) = solve(ata, atb) else { break };
            let ds = 1.0 + dx[6];
            if !(ds > 0.5 && ds < 2.0) {
                break;
            }
            let q = [1.0, 0.5 * dx[0], 0.5 * dx[1], 0.5 * dx[2]];
            let ql = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            let r = quaternion_to_matrix(q.map(|v| v / ql));
            // Step x ↦ c + ds·R(x − c) + τ, applied after the current transform.
            let rc = mat_vec(&r, c);
            let step = Sim {
                rotation: r,
                scale: ds,
                translation: [c[0] - ds * rc[0] + dx[3], c[1] - ds * rc[1] + dx[4], c[2] - ds * rc[2] + dx[5]],
            };
            sim = step.after(&sim);
            converged = dx.iter().all(|v| v.abs() < CONVERGED);
        }
        fit
    }
}

/// Trimming by the overlap estimate of Chetverikov et al. (TrICP): the share ξ of smallest
/// residuals minimising `rms(ξ) / ξ^(halves/2)` (their choice is `mse / ξ³`, i.e. 3 halves),
/// searched on a grid of ξ ≥ `min_overlap`, with [`RMS_FLOOR`] added so exact fits keep every
/// point. Returns `(ξ, rms(ξ), d² of the last kept residual, score)`.
///
/// A larger power trims more reluctantly. Starting poses are ranked with TrICP's own power
/// (robust while far from the answer); the refinement uses [`REFINE_POWER`]: every point of a
/// cropped or smoothed suspect belongs to the original, and trimming half of them lets a pose
/// slide along a symmetric part or fit only the least smoothed half.
pub(super) fn trim(d2: &[f64], min_overlap: f64, halves: u32, sorted: &mut Vec<f64>) -> (f64, f64, f64, f64) {
    sorted.clear();
    sorted.extend_from_slice(d2);
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let mut prefix = 0.0;
    let mut best = (1.0, f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let first = ((min_overlap * n as f64).ceil() as usize).clamp(1, n);
    let step = (n / 50).max(1);
    for (i, &v) in sorted.iter().enumerate() {
        prefix += v;
        let k = i + 1;
        if k < first || (k % step != 0 && k != n) {
            continue;
        }
        let xi = k as f64 / n as f64;
        let ms = prefix / k as f64;
        // ξ^(halves/2) by explicit products (powi may be evaluated differently per target).
        let mut penalty = if halves % 2 == 1 { xi.sqrt() } else { 1.0 };
        for _ in 0..halves / 2 {
            penalty *= xi;
        }
        let score = (ms + RMS_FLOOR * RMS_FLOOR).sqrt() / penalty;
        if score < best.3 {
            best = (xi, ms.sqrt(), v, score);
        }
    }
    best
}

/// Whether two poses (normalised coordinates) differ enough to be worth trying both: by more
/// than 5° of rotation, 5 % of scale or 5 % of the diagonal of translation.
pub(super) fn distinct(a: &Sim, b: &Sim) -> bool {
    /// cos 5°, so the comparison needs no `acos`.
    const COS_5_DEG: f64 = 0.996_194_698_091_745_5;
    let m = mat_mul(&transpose(&a.rotation), &b.rotation);
    let cos = 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0);
    let dt = sub(a.translation, b.translation);
    cos < COS_5_DEG || (a.scale / b.scale - 1.0).abs() > 0.05 || dot(dt, dt) > 0.05 * 0.05
}
