//! The original prepared for registration ([`Reference`]) and the search over starting poses:
//! the suspect's own pose tried first, moment candidates of the whole original and of its parts
//! screened and ranked, the best refined, near-symmetries of the original tried, and the winner
//! taken back to world coordinates.

// Matrix and moment arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::icp::{distinct, Fit, Sim, Surface};
use super::moments::{axis_candidates, part_moments, point_moments, surface_moments, Moments};
use super::options::{RegisterOptions, Registration, IN_PLACE_OVERLAP, IN_PLACE_RMS};
use super::sampling::{bbox_center, hashed_surface_samples, positive, sample_order, surface_samples, three_distinct};
use crate::error::{MeshmarkError, Result};
use crate::mesh::spatial::{KdTree, TriangleBvh};
use crate::mesh::{bbox_diagonal, face_normals, RawMesh};
use crate::numeric::mat3::{mat_mul, mat_vec, transpose, IDENTITY3};
use crate::numeric::similarity::Similarity;
use crate::numeric::vec3::sub;
use std::sync::OnceLock;

/// The original mesh prepared for registration: normalised copy, its BVH, uniform surface
/// samples with a kd-tree, and the moments of the whole and of parts cut off by planes. Build it
/// once and register many suspects against it.
#[derive(Debug, Clone)]
pub struct Reference {
    center: [f64; 3],
    diag: f64,
    /// What ICP fits against.
    surface: Surface,
    moments: Moments,
    /// The sparser samples the part moments are taken over.
    part_samples: Vec<[f64; 3]>,
    /// Moments of the parts on one side of planes (what a crop leaves), from `part_samples`:
    /// computed on the first search over starting poses, which a suspect registered in place
    /// never needs, and they cost as much as the BVH.
    parts: OnceLock<Vec<Moments>>,
    /// Turns about the centroid that map the original nearly onto itself.
    symmetries: Vec<Sim>,
}

/// Surface samples of the original behind the pose ranking.
const SURFACE_SAMPLES: usize = 4096;

/// Surface samples behind the part moments.
const PART_SAMPLES: usize = 2048;

/// Whether a fit refined from the suspect's own pose `start` can stand without a search: it
/// fits closely over nearly all of the suspect and stayed near `start` (within the margins of
/// [`distinct`]). A suspect that was moved can still slide into a close fit from there, by
/// shrinking onto a small part of the original: the scale it needs gives it away.
fn trusted_in_place(fit: &Fit, start: &Sim) -> bool {
    fit.rms <= IN_PLACE_RMS && fit.overlap >= IN_PLACE_OVERLAP && !distinct(&fit.sim, start)
}

impl Reference {
    /// Prepares the original (positions and triangles, e.g. of a welded mesh).
    pub fn new(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<Reference> {
        if triangles.is_empty() {
            return Err(MeshmarkError::NoFaces);
        }
        let pts = referenced(positions, triangles, "original")?;
        let diag = bbox_diagonal(&pts);
        if !positive(diag) || !diag.is_finite() {
            return Err(MeshmarkError::Mismatch("the original has no extent (all vertices coincide)".into()));
        }
        let center = bbox_center(&pts);
        let norm: Vec<[f64; 3]> = positions
            .iter()
            .map(|&p| {
                let d = sub(p, center);
                [d[0] / diag, d[1] / diag, d[2] / diag]
            })
            .collect();
        let face_normals = face_normals(&norm, triangles);
        let whole = surface_moments(&norm, triangles);
        let (samples, sample_triangles) = surface_samples(&norm, triangles, SURFACE_SAMPLES);
        // Parts a plane crop could leave: for each direction, the samples below a quantile.
        let (part_samples, _) = surface_samples(&norm, triangles, PART_SAMPLES);
        let samples = KdTree::new(&samples);
        let mut reference = Reference {
            center,
            diag,
            surface: Surface { bvh: TriangleBvh::new(&norm, triangles), face_normals, samples, sample_triangles },
            moments: whole,
            part_samples,
            parts: OnceLock::new(),
            symmetries: Vec::new(),
        };
        reference.symmetries = reference.near_symmetries();
        Ok(reference)
    }

    /// The original's bounding-box diagonal.
    pub fn diagonal(&self) -> f64 {
        self.diag
    }

    /// Registers a suspect mesh (its referenced vertices; all vertices when it has no triangles)
    /// onto the original.
    pub fn register_mesh(&self, suspect: &RawMesh, opts: &RegisterOptions) -> Result<Registration> {
        self.register(&suspect.positions, &suspect.triangles, opts)
    }

    /// Registers a suspect (points and triangles over them; triangles may be empty for a point
    /// cloud) onto the original, from any pose.
    ///
    /// 1. Starting poses match the suspect's principal axes, under each of the 24 proper axis
    ///    permutations and sign flips, to those of the whole original, and to those of the parts
    ///    of it (cut by planes in 162 directions, keeping 40–95 % of the surface) whose moments
    ///    (variance shares, skewness, variance per area) fit the suspect's best.
    /// 2. Every start gets a short trimmed point-to-point ICP against surface samples; the best
    ///    distinct ones get a longer one and are scored on the exact surface.
    /// 3. The best distinct poses are refined by trimmed point-to-plane ICP with scale;
    ///    the best one is also tried composed with each near-symmetry of the original.
    /// 4. The winner is refined to convergence on more points.
    ///
    /// Steps 1–3 are skipped when the suspect's own pose, refined, stays near where it started
    /// and fits within [`IN_PLACE_RMS`] over at least [`IN_PLACE_OVERLAP`] of it (see
    /// [`RegisterOptions::try_in_place`]); the near-symmetries are still tried.
    ///
    /// Trimming follows TrICP's overlap estimate, so a suspect with extra geometry still
    /// registers; every point of a cropped suspect belongs to the original, so refinement trims
    /// reluctantly. The residual reported is over the kept points.
    ///
    /// Fails with [`MeshmarkError::Mismatch`] when the suspect has fewer than 3 distinct points
    /// or no extent, and with [`MeshmarkError::InvalidArgument`] on bad indices or coordinates.
    pub fn register(
        &self,
        positions: &[[f64; 3]],
        triangles: &[[u32; 3]],
        opts: &RegisterOptions,
    ) -> Result<Registration> {
        self.fit_pose(positions, triangles, opts, true)
    }

    /// Refines the suspect's own pose onto the original, without a search over starting poses
    /// or near-symmetries: for a suspect already brought close (by an earlier registration onto
    /// a nearby shape), where a search could only lose it. Fails as [`Reference::register`].
    pub fn refine(
        &self,
        positions: &[[f64; 3]],
        triangles: &[[u32; 3]],
        opts: &RegisterOptions,
    ) -> Result<Registration> {
        self.fit_pose(positions, triangles, opts, false)
    }

    /// [`Reference::register`], or with `search` false [`Reference::refine`].
    fn fit_pose(
        &self,
        positions: &[[f64; 3]],
        triangles: &[[u32; 3]],
        opts: &RegisterOptions,
        search: bool,
    ) -> Result<Registration> {
        let pts: Vec<[f64; 3]> =
            if triangles.is_empty() { positions.to_vec() } else { referenced(positions, triangles, "suspect")? };
        if pts.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(MeshmarkError::InvalidArgument("suspect has a non-finite coordinate".into()));
        }
        // The hash order of the distinct vertices is needed only for a point cloud (or a
        // surface without area); sorting a million vertices just to count them is wasted.
        let mut ordered = if triangles.is_empty() { Some(sample_order(&pts)) } else { None };
        let three = match &ordered {
            Some(o) => o.len() >= 3,
            None => three_distinct(&pts),
        };
        let sdiag = bbox_diagonal(&pts);
        if !three || !positive(sdiag) {
            return Err(MeshmarkError::Mismatch("the suspect has fewer than 3 distinct points".into()));
        }
        let scenter = bbox_center(&pts);
        let to_norm = |p: [f64; 3]| {
            let d = sub(p, scenter);
            [d[0] / sdiag, d[1] / sdiag, d[2] / sdiag]
        };
        let npos: Vec<[f64; 3]> = positions.iter().map(|&p| to_norm(p)).collect();
        let sm = match &ordered {
            Some(o) => {
                let pts: Vec<[f64; 3]> = o.iter().map(|&p| to_norm(p)).collect();
                point_moments(&pts, 0.0)
            }
            None => surface_moments(&npos, triangles),
        };
        let mut samples = hashed_surface_samples(&npos, triangles, opts.fine_samples);
        // `pts` has at least as many points as `ordered`, so this test only lets through cases
        // the exact one below may take.
        if samples.len() < opts.fine_samples.min(pts.len()) / 2 {
            let o = ordered.get_or_insert_with(|| sample_order(&pts));
            if samples.len() < opts.fine_samples.min(o.len()) / 2 {
                // A point cloud, or a surface with (almost) no area: use the vertices.
                samples = o.iter().map(|&p| to_norm(p)).collect();
            }
        }
        let take = |k: usize| &samples[..k.clamp(3, samples.len())];

        // The suspect where its file puts it, in normalised coordinates: x_o = (d_s·x_s + c_s −
        // c_o) / d_o. Refined like a searched candidate, then kept only when it fits closely
        // almost everywhere; the near-symmetry check still runs, so a turned copy of a
        // symmetric original is not settled in the wrong turn.
        let medium = take(opts.medium_samples);
        let in_place = if opts.try_in_place || !search {
            let k = sdiag / self.diag;
            let start = Sim {
                rotation: IDENTITY3,
                scale: k,
                translation: [0, 1, 2].map(|i| (scenter[i] - self.center[i]) / self.diag),
            };
            let f = self.surface.icp_plane(medium, start, opts.medium_iterations, opts);
            (!search || trusted_in_place(&f, &start)).then_some(f)
        } else {
            None
        };
        let mut best = match in_place {
            Some(f) => f,
            None => self.search_poses(&samples, &sm, opts),
        };
        if opts.explore_symmetries && search {
            best = self.explore_symmetries(best, medium, opts);
        }
        let fine = take(opts.fine_samples);
        let best = self.surface.icp_plane(fine, best.sim, opts.fine_iterations, opts);
        // Back to world coordinates: x_o = c_o + d_o·(s R (x − c_s)/d_s + t).
        let k = self.diag / sdiag;
        let s = best.sim.scale * k;
        let rc = mat_vec(&best.sim.rotation, scenter);
        let transform = Similarity {
            rotation: best.sim.rotation,
            scale: s,
            translation: [
                self.center[0] + self.diag * best.sim.translation[0] - s * rc[0],
                self.center[1] + self.diag * best.sim.translation[1] - s * rc[1],
                self.center[2] + self.diag * best.sim.translation[2] - s * rc[2],
            ],
        };
        Ok(Registration { transform, rms_percent: best.rms * 100.0, overlap: best.overlap, samples: fine.len() })
    }

    /// The search over starting poses (steps 1–3 of [`Reference::register`]): the best refined
    /// candidate for the suspect `samples` (normalised, hash-ordered) with moments `sm`.
    fn search_poses(&self, samples: &[[f64; 3]], sm: &Moments, opts: &RegisterOptions) -> Fit {
        let take = |k: usize| &samples[..k.clamp(3, samples.len())];
        // Starting poses: the suspect's principal axes matched to those of the whole original
        // under all 24 axis maps, and to those of the parts of the original whose moments fit
        // the suspect best under the best axis maps (what finds a cropped suspect).
        let axis_maps = axis_candidates();
        let pose = |base: &Moments, m: &[[f64; 3]; 3]| {
            let s0 = (base.spread / sm.spread).sqrt();
            let r = mat_mul(&mat_mul(&base.axes, m), &transpose(&sm.axes));
            let rc = mat_vec(&r, sm.centroid);
            Sim {
                rotation: r,
                scale: s0,
                translation: [
                    base.centroid[0] - s0 * rc[0],
                    base.centroid[1] - s0 * rc[1],
                    base.centroid[2] - s0 * rc[2],
                ],
            }
        };
        let mut starts: Vec<Sim> = axis_maps.iter().map(|(m, _)| pose(&self.moments, m)).collect();
        let parts = self.parts.get_or_init(|| part_moments(&self.part_samples, self.moments.area));
        let mut ranked: Vec<(f64, u32, u8)> = Vec::with_capacity(parts.len() * 24);
        for (i, part) in parts.iter().enumerate() {
            for (c, (_, map)) in axis_maps.iter().enumerate() {
                ranked.push((part.pose_distance(sm, map), i as u32, c as u8));
            }
        }
        ranked.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
        let whole_count = starts.len();
        for &(_, i, c) in &ranked {
            if starts.len() >= whole_count + opts.part_candidates {
                break;
            }
            let p = pose(&parts[i as usize], &axis_maps[c as usize].0);
            if starts[whole_count..].iter().all(|q| distinct(q, &p)) {
                starts.push(p);
            }
        }

        // Screen every start cheaply (few points, kd-tree only), rank the best distinct ones
        // properly (more points and iterations, scored on the exact surface).
        let screen = take(opts.screen_samples);
        let screened: Vec<Fit> = starts
            .iter()
            .map(|&init| self.surface.icp_point(screen, init, opts.screen_iterations, false, opts))
            .collect();
        let kept = best_distinct(screened, opts.screen_keep);
        let coarse = take(opts.coarse_samples);
        let fits: Vec<Fit> =
            kept.iter().map(|&init| self.surface.icp_point(coarse, init, opts.coarse_iterations, true, opts)).collect();
        let chosen = best_distinct(fits, opts.refine_candidates);
        let medium = take(opts.medium_samples);
        let mut best: Option<Fit> = None;
        for init in chosen {
            let f = self.surface.icp_plane(medium, init, opts.medium_iterations, opts);
            if best.is_none_or(|b| f.score < b.score) {
                best = Some(f);
            }
        }
        best.expect("at least one candidate")
    }

    /// The near-symmetries of the original: each turn by a multiple of 45° about a principal
    /// axis through the centroid, registered back onto the original itself (a few
    /// point-to-plane steps from the turn), that fits at least 70 % of the surface within 0.5 %
    /// of the diagonal. Typical meshes have none; a teapot has turns about its axis.
    fn near_symmetries(&self) -> Vec<Sim> {
        const PROBES: usize = 128;
        const SHARE: f64 = 0.7;
        const CLOSE: f64 = 0.005;
        // Loose enough for sample spacing and a symmetry axis off the centroid.
        const SCREEN: f64 = 0.03;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        // (cos, sin) of 45°, 90°, …, 315°: exact constants, no trigonometry.
        let turns = [(h, h), (0.0, 1.0), (-h, h), (-1.0, 0.0), (-h, -h), (0.0, -1.0), (h, -h)];
        let step = (self.surface.samples.len() / PROBES).max(1);
        let probes: Vec<[f64; 3]> =
            (0..self.surface.samples.len()).step_by(step).map(|i| self.surface.samples.point(i)).collect();
        let opts = RegisterOptions::default();
        let (m, c) = (&self.moments, self.moments.centroid);
        let mut out: Vec<Sim> = Vec::new();
        for k in 0..3 {
            let a = [m.axes[0][k], m.axes[1][k], m.axes[2][k]];
            let skew = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
            for &(cos, sin) in &turns {
                // Rodrigues' formula with the exact cosine and sine.
                let mut r = [[0.0; 3]; 3];
                for i in 0..3 {
                    for j in 0..3 {
                        let id = if i == j { 1.0 } else { 0.0 };
                        r[i][j] = cos * id + sin * skew[i][j] + (1.0 - cos) * a[i] * a[j];
                    }
                }
                let rc = mat_vec(&r, c);
                let turn = Sim { rotation: r, scale: 1.0, translation: [c[0] - rc[0], c[1] - rc[1], c[2] - rc[2]] };
                // Cheap screen first: most turns of most shapes land far from the surface.
                let near = probes[..probes.len().min(64)]
                    .iter()
                    .filter(|&&p| self.surface.samples.nearest_within(turn.apply(p), SCREEN * SCREEN).is_some())
                    .count();
                if (near as f64) < 0.5 * probes.len().min(64) as f64 {
                    continue;
                }
                let f = self.surface.icp_plane(&probes, turn, 6, &opts);
                // Keep the turned fit, not the identity it may slide back to.
                let turned = distinct(&f.sim, &Sim::identity());
                if turned && f.overlap >= SHARE && f.rms <= CLOSE && out.iter().all(|q| distinct(q, &f.sim)) {
                    out.push(f.sim);
                }
            }
        }
        out
    }

    /// Tries the best pose composed with each near-symmetry of the original (see
    /// [`Reference::new`]): a shape such as a surface of revolution with a small handle fits
    /// almost as well turned about its axis, and a cropped suspect that lost the handle may
    /// settle in the wrong turn. Each turned pose is refined fully and the best of all is kept.
    fn explore_symmetries(&self, best: Fit, medium: &[[f64; 3]], opts: &RegisterOptions) -> Fit {
        let mut out = best;
        for turn in &self.symmetries {
            let f = self.surface.icp_plane(medium, turn.after(&best.sim), opts.medium_iterations, opts);
            if f.score < out.score {
                out = f;
            }
        }
        out
    }
}

/// The poses of the best `count` fits (at least one), best first, each kept only when it is
/// [`distinct`] from those kept before it.
fn best_distinct(mut fits: Vec<Fit>, count: usize) -> Vec<Sim> {
    fits.sort_by(|a, b| a.score.total_cmp(&b.score));
    let mut kept: Vec<Sim> = Vec::new();
    for f in &fits {
        if kept.len() >= count.max(1) {
            break;
        }
        if kept.iter().all(|c| distinct(c, &f.sim)) {
            kept.push(f.sim);
        }
    }
    kept
}

/// Registers `suspect` onto the original mesh `(positions, triangles)` with default options.
pub fn register(
    original_positions: &[[f64; 3]],
    original_triangles: &[[u32; 3]],
    suspect: &RawMesh,
) -> Result<Registration> {
    Reference::new(original_positions, original_triangles)?.register_mesh(suspect, &RegisterOptions::default())
}

/// The vertices some triangle uses, in order; `who` ("original", "suspect") names the mesh in
/// the error a triangle referring past the vertex list gets.
fn referenced(positions: &[[f64; 3]], triangles: &[[u32; 3]], who: &str) -> Result<Vec<[f64; 3]>> {
    let mut used = vec![false; positions.len()];
    for &i in triangles.iter().flatten() {
        match used.get_mut(i as usize) {
            Some(u) => *u = true,
            None => {
                return Err(MeshmarkError::InvalidArgument(format!(
                    "{who} triangle refers to vertex {i} of {}",
                    positions.len()
                )))
            }
        }
    }
    Ok(positions.iter().zip(&used).filter(|(_, &u)| u).map(|(p, _)| *p).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::mat3::quaternion_to_matrix;

    #[test]
    fn an_in_place_fit_is_trusted_only_near_its_start() {
        let start = Sim { rotation: IDENTITY3, scale: 0.6, translation: [0.01, -0.02, 0.0] };
        let fit = |sim: Sim, rms: f64, overlap: f64| Fit { sim, score: rms / sim.scale, rms, overlap };
        let nudged = Sim { scale: 0.601, translation: [0.012, -0.02, 0.001], ..start };
        assert!(trusted_in_place(&fit(nudged, 1e-4, 1.0), &start));
        // What a moved suspect refined from its file pose did: shrunk onto a part, fitting well.
        let shrunk = Sim { scale: 0.0715, translation: [0.31, 0.62, -0.17], ..start };
        assert!(!trusted_in_place(&fit(shrunk, 0.0093, 1.0), &start));
        assert!(!trusted_in_place(&fit(shrunk, 1e-4, 1.0), &start));
        let turned =
            Sim { rotation: quaternion_to_matrix([0.99, 0.1, 0.0, 0.0].map(|v| v / 0.995_037_688_6)), ..start };
        assert!(!trusted_in_place(&fit(turned, 1e-4, 1.0), &start));
        assert!(!trusted_in_place(&fit(nudged, 0.02, 1.0), &start), "too loose a fit");
        assert!(!trusted_in_place(&fit(nudged, 1e-4, 0.9), &start), "too little of the suspect fits");
    }
}
