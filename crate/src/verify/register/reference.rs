//! Registration of a suspect mesh onto the original: a similarity (rotation, translation, uniform
//! scale) found from any starting pose — moment (PCA) candidates over the 24 proper axis orderings
//! and signs, for the whole original and for the parts of it a plane crop could leave — refined
//! by trimmed ICP with scale against the original's BVH, with the overlap estimated, not assumed.
//!
//! Everything runs in normalised coordinates (each mesh centred on its box and scaled to unit
//! diagonal) so thresholds mean the same for every mesh. The numerical path uses only
//! `+ − × ÷ sqrt` (rotation updates are normalised quaternions, turns use exact cos/sin of
//! multiples of 45°), all IEEE-exact, so a registration should give the same bits natively and
//! in wasm (no test compares the two yet).

// Matrix and moment arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::error::{MeshmarkError, Result};
use crate::mesh::spatial::{KdTree, TriangleBvh};
use crate::mesh::{bbox_diagonal, cross, dot, sub, RawMesh};
use crate::numeric::minmax;
use std::sync::OnceLock;

/// A similarity transform `x ↦ scale · rotation · x + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Rotation matrix (row-major, proper: determinant +1).
    pub rotation: [[f64; 3]; 3],
    /// Uniform scale factor (> 0).
    pub scale: f64,
    /// Translation.
    pub translation: [f64; 3],
}

const IDENTITY3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    dot(m[0], cross(m[1], m[2]))
}

impl Similarity {
    /// The identity transform.
    pub fn identity() -> Similarity {
        Similarity { rotation: IDENTITY3, scale: 1.0, translation: [0.0; 3] }
    }

    /// Applies the transform to a point.
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let r = mat_vec(&self.rotation, p);
        [
            self.scale * r[0] + self.translation[0],
            self.scale * r[1] + self.translation[1],
            self.scale * r[2] + self.translation[2],
        ]
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Similarity {
        let rt = transpose(&self.rotation);
        let s = 1.0 / self.scale;
        let t = mat_vec(&rt, self.translation);
        Similarity { rotation: rt, scale: s, translation: [-s * t[0], -s * t[1], -s * t[2]] }
    }

    /// `self` after `first`: the transform `x ↦ self(first(x))`.
    pub fn after(&self, first: &Similarity) -> Similarity {
        let t = self.apply(first.translation);
        Similarity {
            rotation: mat_mul(&self.rotation, &first.rotation),
            scale: self.scale * first.scale,
            translation: t,
        }
    }

    /// Angle in degrees of the rotation taking this transform's rotation to `other`'s.
    pub fn rotation_angle_to(&self, other: &Similarity) -> f64 {
        let m = mat_mul(&transpose(&self.rotation), &other.rotation);
        let c = ((m[0][0] + m[1][1] + m[2][2] - 1.0) * 0.5).clamp(-1.0, 1.0);
        c.acos().to_degrees()
    }
}

/// Rotation matrix of a unit quaternion `[w, x, y, z]`.
pub fn quaternion_to_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    let [w, x, y, z] = q;
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations: eigenvalues in
/// descending order and the matching unit eigenvectors as the *columns* of the returned matrix.
fn sym_eigen<const N: usize>(mut a: [[f64; N]; N]) -> ([f64; N], [[f64; N]; N]) {
    let mut v = [[0.0; N]; N];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..64 {
        let mut off = 0.0;
        let mut total = 0.0;
        for i in 0..N {
            for j in 0..N {
                total += a[i][j] * a[i][j];
                if i != j {
                    off += a[i][j] * a[i][j];
                }
            }
        }
        if off <= 1e-30 * total || off == 0.0 {
            break;
        }
        for p in 0..N {
            for q in p + 1..N {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..N {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: [usize; N] = [0; N];
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]).then(i.cmp(&j)));
    let mut vals = [0.0; N];
    let mut vecs = [[0.0; N]; N];
    for (c, &i) in order.iter().enumerate() {
        vals[c] = a[i][i];
        for r in 0..N {
            vecs[r][c] = v[r][i];
        }
    }
    (vals, vecs)
}

/// Centroid, principal axes and shape statistics of a surface (area-weighted over triangles)
/// or of a point set.
#[derive(Debug, Clone, Copy)]
struct Moments {
    centroid: [f64; 3],
    /// Principal axes as columns, right-handed, by decreasing variance.
    axes: [[f64; 3]; 3],
    /// Variances along the axes, decreasing.
    eigen: [f64; 3],
    /// Total variance (trace of the covariance).
    spread: f64,
    /// Surface area (0 for a point set).
    area: f64,
    /// Skewness E[u³]/σ³ of the coordinate u along each axis (sign follows the axis).
    skew: [f64; 3],
}

impl Moments {
    /// How unlikely it is that the suspect with moments `s` is this shape, posed so that the
    /// suspect's axis `j` goes to this shape's axis `perm[j].0` with sign `perm[j].1`: squared
    /// differences of scale-free statistics (log variance shares, signed skewness, log
    /// variance/area), all unchanged by similarity transforms.
    fn pose_distance(&self, s: &Moments, perm: &[(usize, f64); 3]) -> f64 {
        // Symmetric relative difference: like a log ratio for close values, but arithmetic only.
        let rel = |a: f64, b: f64| {
            let (a, b) = (a.max(1e-12), b.max(1e-12));
            ((a - b) / (a + b)).powi(2)
        };
        let mut d = 0.0;
        for (j, &(k, sign)) in perm.iter().enumerate() {
            d += 4.0 * rel(s.eigen[j] / s.spread, self.eigen[k] / self.spread);
            d += (sign * s.skew[j] - self.skew[k]).powi(2);
        }
        if self.area > 0.0 && s.area > 0.0 {
            d += 4.0 * rel(s.spread / s.area, self.spread / self.area);
        }
        d
    }
}

/// Area-weighted moments of a triangle surface (point moments when it has no area).
fn surface_moments(points: &[[f64; 3]], triangles: &[[u32; 3]]) -> Moments {
    let mut area_sum = 0.0;
    let mut m1 = [0.0; 3];
    let mut m2 = [[0.0; 3]; 3];
    let area_of = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        let n = cross(sub(b, a), sub(c, a));
        0.5 * dot(n, n).sqrt()
    };
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let area = area_of(a, b, c);
        if area == 0.0 {
            continue;
        }
        let s = [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]];
        area_sum += area;
        for i in 0..3 {
            m1[i] += area * s[i] / 3.0;
            for j in 0..3 {
                // ∫ x xᵀ dA over a triangle = A/12 · (Σ vᵢvᵢᵀ + s sᵀ).
                m2[i][j] += area / 12.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
            }
        }
    }
    if area_sum == 0.0 {
        let pts: Vec<[f64; 3]> = triangles.iter().flat_map(|t| t.map(|i| points[i as usize])).collect();
        return point_moments(&pts, 0.0);
    }
    let mut m = finish_moments(area_sum, m1, m2, area_sum);
    // Third moments along the axes: for a linear u over a triangle with corner values a, b, c,
    // the mean of u³ is (Σa³ + Σa²b over ordered pairs + abc)/10.
    let mut m3 = [0.0; 3];
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let area = area_of(a, b, c);
        for k in 0..3 {
            let e = [m.axes[0][k], m.axes[1][k], m.axes[2][k]];
            let (x, y, z) = (dot(sub(a, m.centroid), e), dot(sub(b, m.centroid), e), dot(sub(c, m.centroid), e));
            let cube = x * x * x + y * y * y + z * z * z;
            let mixed = x * x * (y + z) + y * y * (x + z) + z * z * (x + y) + x * y * z;
            m3[k] += area * (cube + mixed) / 10.0;
        }
    }
    set_skew(&mut m, m3.map(|v| v / area_sum));
    m
}

/// Moments of the parts of the sample set `samples` on the low side of planes: for each of the
/// [`directions`], the samples below each quantile of [`PART_SHARES`], with `share · area`
/// recorded as the part's area. The same numbers as [`point_moments`] of each part, for a
/// fraction of the work: the first and second moments are running sums along the sorted
/// samples (the same additions in the same order as summing each part from scratch), and a
/// direction's opposite starts its sort from the reverse of the first one's order.
fn part_moments(samples: &[[f64; 3]], area: f64) -> Vec<Moments> {
    let dirs = directions();
    let n = samples.len();
    let mut parts = Vec::with_capacity(dirs.len() * PART_SHARES.len());
    if n == 0 {
        return parts;
    }
    let ends = PART_SHARES.map(|share| ((share * n as f64).round() as usize).clamp(1, n));
    let mut sorted: Vec<Vec<u32>> = vec![Vec::new(); dirs.len()];
    let mut keys = vec![0.0; n];
    for (di, &d) in dirs.iter().enumerate() {
        for (key, &p) in keys.iter_mut().zip(samples) {
            *key = dot(p, d);
        }
        // The opposite direction's order reversed is this one's, up to the tie order (and signs
        // of zero), which the sort then repairs in about one pass over nearly sorted input.
        let mut order: Vec<u32> = match dirs[..di].iter().position(|&e| e == [-d[0], -d[1], -d[2]]) {
            Some(o) => sorted[o].iter().rev().copied().collect(),
            None => (0..n as u32).collect(),
        };
        order.sort_by(|&a, &b| keys[a as usize].total_cmp(&keys[b as usize]).then(a.cmp(&b)));
        let mut m1 = [0.0; 3];
        let mut m2 = [[0.0; 3]; 3];
        let mut done = 0;
        for (share, &k) in PART_SHARES.iter().zip(&ends) {
            for &i in &order[done..k] {
                let p = samples[i as usize];
                for a in 0..3 {
                    m1[a] += p[a];
                    for b in 0..3 {
                        m2[a][b] += p[a] * p[b];
                    }
                }
            }
            done = k;
            let mut m = finish_moments(k as f64, m1, m2, share * area);
            let mut m3 = [0.0; 3];
            for &i in &order[..k] {
                let d = sub(samples[i as usize], m.centroid);
                for (a, acc) in m3.iter_mut().enumerate() {
                    let u = d[0] * m.axes[0][a] + d[1] * m.axes[1][a] + d[2] * m.axes[2][a];
                    *acc += u * u * u;
                }
            }
            set_skew(&mut m, m3.map(|v| v / k as f64));
            parts.push(m);
        }
        sorted[di] = order;
    }
    parts
}

/// Moments of a point set with equal weights; `area` is recorded for the signature.
fn point_moments(points: &[[f64; 3]], area: f64) -> Moments {
    let mut m1 = [0.0; 3];
    let mut m2 = [[0.0; 3]; 3];
    for p in points {
        for i in 0..3 {
            m1[i] += p[i];
            for j in 0..3 {
                m2[i][j] += p[i] * p[j];
            }
        }
    }
    let mut m = finish_moments(points.len() as f64, m1, m2, area);
    let mut m3 = [0.0; 3];
    for p in points {
        let d = sub(*p, m.centroid);
        for (k, acc) in m3.iter_mut().enumerate() {
            let u = d[0] * m.axes[0][k] + d[1] * m.axes[1][k] + d[2] * m.axes[2][k];
            *acc += u * u * u;
        }
    }
    let n = points.len().max(1) as f64;
    set_skew(&mut m, m3.map(|v| v / n));
    m
}

fn set_skew(m: &mut Moments, m3: [f64; 3]) {
    for k in 0..3 {
        let var = m.eigen[k];
        // A flat direction has no meaningful skewness.
        m.skew[k] = if var > 1e-9 * m.spread && var > 0.0 { m3[k] / (var * var.sqrt()) } else { 0.0 };
    }
}

fn finish_moments(w_sum: f64, m1: [f64; 3], m2: [[f64; 3]; 3], area: f64) -> Moments {
    let w = w_sum.max(f64::MIN_POSITIVE);
    let c = [m1[0] / w, m1[1] / w, m1[2] / w];
    let mut cov = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            cov[i][j] = m2[i][j] / w - c[i] * c[j];
        }
    }
    let (vals, mut axes) = sym_eigen::<3>(cov);
    if det3(&axes) < 0.0 {
        for row in axes.iter_mut() {
            row[2] = -row[2];
        }
    }
    let eigen = vals.map(|v| v.max(0.0));
    Moments { centroid: c, axes, eigen, spread: eigen.iter().sum::<f64>().max(f64::MIN_POSITIVE), area, skew: [0.0; 3] }
}

/// A signed axis permutation: its matrix and, per coordinate axis, the axis and sign it goes to.
type AxisMap = ([[f64; 3]; 3], [(usize, f64); 3]);

/// True for a positive number (false for zero, negatives and NaN).
fn positive(x: f64) -> bool {
    x > 0.0
}

/// The 24 proper rotations that permute and flip the coordinate axes, each with the axis and
/// sign it sends every coordinate axis to (`m·e_j = sign·e_k`).
fn axis_candidates() -> Vec<AxisMap> {
    let perms = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let mut out = Vec::with_capacity(24);
    for p in perms {
        for signs in 0..8u32 {
            let mut m = [[0.0; 3]; 3];
            for (r, &c) in p.iter().enumerate() {
                m[r][c] = if signs >> r & 1 == 1 { -1.0 } else { 1.0 };
            }
            if det3(&m) > 0.0 {
                let mut map = [(0usize, 1.0f64); 3];
                for (r, &c) in p.iter().enumerate() {
                    map[c] = (r, m[r][c]);
                }
                out.push((m, map));
            }
        }
    }
    out
}

/// Tuning of [`Reference::register`]; the defaults suit meshes of a few hundred to a million
/// vertices.
#[derive(Debug, Clone)]
pub struct RegisterOptions {
    /// Suspect points of the first, cheap screening of every starting pose.
    pub screen_samples: usize,
    /// Point-to-point ICP iterations of the screening (against surface samples of the original).
    pub screen_iterations: usize,
    /// How many of the best distinct screened poses are ranked properly.
    pub screen_keep: usize,
    /// Suspect points used to rank the screened poses.
    pub coarse_samples: usize,
    /// Point-to-point ICP iterations per ranked pose (then scored on the exact surface).
    pub coarse_iterations: usize,
    /// How many of the best-ranked distinct poses get a point-to-plane refinement.
    pub refine_candidates: usize,
    /// Suspect points used to compare the refined poses.
    pub medium_samples: usize,
    /// Point-to-plane iterations when comparing refined poses.
    pub medium_iterations: usize,
    /// Suspect points of the final refinement of the best pose.
    pub fine_samples: usize,
    /// Most iterations of the final refinement.
    pub fine_iterations: usize,
    /// Smallest share of suspect points the trimming may keep (the least overlap expected).
    pub min_overlap: f64,
    /// How many starting poses come from parts of the original cut off by planes (the distinct
    /// poses whose moments best fit the suspect's), besides the 24 of the whole original: what
    /// finds cropped suspects.
    pub part_candidates: usize,
    /// Also refine the best pose composed with each near-symmetry of the original (turns by
    /// multiples of 45° about its principal axes that map it nearly onto itself).
    pub explore_symmetries: bool,
    /// First refine the suspect where its file puts it (no move at all): when that already fits
    /// as closely as [`IN_PLACE_RMS`] over nearly all of it ([`IN_PLACE_OVERLAP`]) without
    /// leaving that pose, the search over starting poses is skipped. Leaked copies are mostly
    /// left where they were.
    pub try_in_place: bool,
}

/// Largest residual (share of the original's diagonal) at which the suspect's own pose is
/// trusted without a search: above what the mark, light noise or smoothing leave; a heavier
/// attack only costs the search.
pub const IN_PLACE_RMS: f64 = 0.005;

/// Smallest share of suspect points that must fit for the suspect's own pose to be trusted.
pub const IN_PLACE_OVERLAP: f64 = 0.98;

impl Default for RegisterOptions {
    fn default() -> Self {
        RegisterOptions {
            screen_samples: 64,
            screen_iterations: 4,
            screen_keep: 24,
            coarse_samples: 128,
            coarse_iterations: 8,
            refine_candidates: 8,
            medium_samples: 400,
            medium_iterations: 10,
            fine_samples: 2000,
            fine_iterations: 20,
            min_overlap: 0.3,
            part_candidates: 96,
            explore_symmetries: true,
            try_in_place: true,
        }
    }
}

/// The result of a registration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Registration {
    /// Maps suspect coordinates into the original's frame.
    pub transform: Similarity,
    /// Root mean square distance of the kept (inlier) suspect samples to the original surface,
    /// in % of the original's bounding-box diagonal.
    pub rms_percent: f64,
    /// Share of suspect samples kept as inliers (the estimated overlap).
    pub overlap: f64,
    /// Suspect samples the refinement used.
    pub samples: usize,
}

/// The original mesh prepared for registration: normalised copy, its BVH, uniform surface
/// samples with a kd-tree, and the moments of the whole and of parts cut off by planes. Build it
/// once and register many suspects against it.
#[derive(Debug, Clone)]
pub struct Reference {
    center: [f64; 3],
    diag: f64,
    bvh: TriangleBvh,
    /// Unit face normals of the normalised original, by triangle index.
    face_normals: Vec<[f64; 3]>,
    /// kd-tree over area-uniform surface samples, for cheap ranking of starting poses.
    samples: KdTree,
    /// The triangle each surface sample lies on (by sample index): a close starting bound for
    /// exact closest-point queries near that sample.
    sample_triangles: Vec<u32>,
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
/// Shares of the original a plane crop may leave, for the part moments.
const PART_SHARES: [f64; 12] = [0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95];
/// Surface samples behind the part moments.
const PART_SAMPLES: usize = 2048;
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
type Sim = Similarity;

fn bbox_center(points: &[[f64; 3]]) -> [f64; 3] {
    let (lo, hi) = minmax::bounds(points);
    [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])]
}

/// SplitMix64 finaliser: a fixed hash, used to sample points independently of their order.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn position_hash(p: [f64; 3]) -> u64 {
    let b = p.map(|c| (c + 0.0).to_bits());
    mix(b[0] ^ mix(b[1] ^ mix(b[2] ^ 0x5EED)))
}

/// Distinct positions ordered by a hash of their coordinates: any prefix is a well-spread sample,
/// and the order (so the registration) does not depend on how the suspect numbers its vertices.
fn sample_order(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut keyed: Vec<(u64, [f64; 3])> = points.iter().map(|&p| (position_hash(p), p)).collect();
    keyed.sort_by(|a, b| {
        a.0.cmp(&b.0).then(a.1[0].total_cmp(&b.1[0])).then(a.1[1].total_cmp(&b.1[1])).then(a.1[2].total_cmp(&b.1[2]))
    });
    keyed.dedup_by(|a, b| a.1 == b.1);
    keyed.into_iter().map(|(_, p)| p).collect()
}

/// Whether `points` holds at least 3 distinct positions (the count [`sample_order`] keeps).
fn three_distinct(points: &[[f64; 3]]) -> bool {
    let Some(&a) = points.first() else { return false };
    let Some(&b) = points.iter().find(|&&p| p != a) else { return false };
    points.iter().any(|&p| p != a && p != b)
}

/// About `count` points spread uniformly by area over a triangle surface, in an order given by
/// hashes: every triangle's share of samples and their places come from a hash of its corner
/// positions, so neither vertex nor face numbering (nor the corner order within a face) changes
/// the sample set, and any prefix of the result is a uniform random subset.
///
/// Sampling the surface rather than the vertices keeps the fit unbiased for remeshed suspects:
/// a simplifier places vertices outside convex regions, so vertex samples would shrink the
/// estimated scale.
fn hashed_surface_samples(points: &[[f64; 3]], triangles: &[[u32; 3]], count: usize) -> Vec<[f64; 3]> {
    let area = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        0.5 * dot(n, n).sqrt()
    };
    let total: f64 = triangles.iter().map(area).sum();
    if !positive(total) {
        return Vec::new();
    }
    let unit = |h: u64| (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    // Each vertex hashed once rather than once per corner (about six corners per vertex).
    let hashes: Vec<u64> = points.iter().map(|&p| position_hash(p)).collect();
    let mut out: Vec<(u64, [f64; 3])> = Vec::with_capacity(count + count / 8);
    for t in triangles {
        let mut corners = t.map(|i| (hashes[i as usize], points[i as usize]));
        corners.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1[0].total_cmp(&b.1[0]))
                .then(a.1[1].total_cmp(&b.1[1]))
                .then(a.1[2].total_cmp(&b.1[2]))
        });
        let h = mix(corners[0].0 ^ mix(corners[1].0 ^ mix(corners[2].0)));
        let expected = area(t) / total * count as f64;
        let n = (expected + unit(h)).floor() as u64;
        let (a, b, c) = (corners[0].1, corners[1].1, corners[2].1);
        let (ab, ac) = (sub(b, a), sub(c, a));
        for j in 0..n {
            let k = mix(h ^ (j + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let mut r1 = unit(mix(k ^ 1));
            let mut r2 = unit(mix(k ^ 2));
            if r1 + r2 > 1.0 {
                r1 = 1.0 - r1;
                r2 = 1.0 - r2;
            }
            out.push((
                k,
                [a[0] + r1 * ab[0] + r2 * ac[0], a[1] + r1 * ab[1] + r2 * ac[1], a[2] + r1 * ab[2] + r2 * ac[2]],
            ));
        }
    }
    out.sort_by(|a, b| {
        a.0.cmp(&b.0).then(a.1[0].total_cmp(&b.1[0])).then(a.1[1].total_cmp(&b.1[1])).then(a.1[2].total_cmp(&b.1[2]))
    });
    out.into_iter().map(|(_, p)| p).collect()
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
fn trim(d2: &[f64], min_overlap: f64, halves: u32, sorted: &mut Vec<f64>) -> (f64, f64, f64, f64) {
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
fn distinct(a: &Sim, b: &Sim) -> bool {
    /// cos 5°, so the comparison needs no `acos`.
    const COS_5_DEG: f64 = 0.996_194_698_091_745_5;
    let m = mat_mul(&transpose(&a.rotation), &b.rotation);
    let cos = 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0);
    let dt = sub(a.translation, b.translation);
    cos < COS_5_DEG || (a.scale / b.scale - 1.0).abs() > 0.05 || dot(dt, dt) > 0.05 * 0.05
}

/// Whether a fit refined from the suspect's own pose `start` can stand without a search: it
/// fits closely over nearly all of the suspect and stayed near `start` (within the margins of
/// [`distinct`]). A suspect that was moved can still slide into a close fit from there, by
/// shrinking onto a small part of the original: the scale it needs gives it away.
fn trusted_in_place(fit: &Fit, start: &Sim) -> bool {
    fit.rms <= IN_PLACE_RMS && fit.overlap >= IN_PLACE_OVERLAP && !distinct(&fit.sim, start)
}

/// Result of refining one starting pose.
#[derive(Debug, Clone, Copy)]
struct Fit {
    sim: Sim,
    /// Trimming score divided by the scale, so it compares poses in the suspect's own units
    /// (shrinking the suspect onto a small patch cannot look like a good fit).
    score: f64,
    rms: f64,
    overlap: f64,
}

/// 162 well-spread unit directions (the vertices of an icosahedron subdivided twice, at most
/// about 9° from any direction), symmetric under negation, for the planes of the part moments.
fn directions() -> Vec<[f64; 3]> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let unit = |p: [f64; 3]| {
        let l = dot(p, p).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    let mut v: Vec<[f64; 3]> = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-phi, phi] {
            v.push(unit([0.0, a, b]));
            v.push(unit([a, b, 0.0]));
            v.push(unit([b, 0.0, a]));
        }
    }
    // Faces: triples of mutually adjacent vertices (edge length of the unit icosahedron).
    let edge2 = {
        let d = sub(
            v[0],
            v[1..]
                .iter()
                .copied()
                .min_by(|p, q| {
                    let (dp, dq) = (sub(v[0], *p), sub(v[0], *q));
                    dot(dp, dp).total_cmp(&dot(dq, dq))
                })
                .unwrap_or(v[0]),
        );
        dot(d, d)
    };
    let adj = |p: [f64; 3], q: [f64; 3]| {
        let d = sub(p, q);
        (dot(d, d) - edge2).abs() < 1e-9
    };
    let mut faces: Vec<[[f64; 3]; 3]> = Vec::new();
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if adj(v[i], v[j]) && adj(v[j], v[k]) && adj(v[i], v[k]) {
                    faces.push([v[i], v[j], v[k]]);
                }
            }
        }
    }
    for _ in 0..2 {
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            // Midpoints are computed symmetrically, so shared edges give identical points.
            let m = |p: [f64; 3], q: [f64; 3]| unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]);
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let mut out: Vec<[f64; 3]> = faces.iter().flatten().copied().collect();
    out.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])).then(p[2].total_cmp(&q[2])));
    out.dedup();
    out
}

/// `count` points spread uniformly by area over the surface (stratified along the cumulative
/// area, barycentric coordinates from the R2 low-discrepancy sequence): deterministic. Each
/// comes with the index of the triangle it lies on.
fn surface_samples(points: &[[f64; 3]], triangles: &[[u32; 3]], count: usize) -> (Vec<[f64; 3]>, Vec<u32>) {
    let mut cum = Vec::with_capacity(triangles.len());
    let mut total = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        total += 0.5 * dot(cross(sub(b, a), sub(c, a)), cross(sub(b, a), sub(c, a))).sqrt();
        cum.push(total);
    }
    if !positive(total) {
        return triangles.iter().enumerate().map(|(f, t)| (points[t[0] as usize], f as u32)).unzip();
    }
    const A1: f64 = 0.754_877_666_246_692_7;
    const A2: f64 = 0.569_840_290_998_053_2;
    (0..count)
        .map(|k| {
            let u = (k as f64 + 0.5) / count as f64 * total;
            let f = cum.partition_point(|&c| c < u).min(triangles.len() - 1);
            let [a, b, c] = triangles[f].map(|i| points[i as usize]);
            let mut r1 = (0.5 + k as f64 * A1).fract();
            let mut r2 = (0.5 + k as f64 * A2).fract();
            if r1 + r2 > 1.0 {
                r1 = 1.0 - r1;
                r2 = 1.0 - r2;
            }
            let (ab, ac) = (sub(b, a), sub(c, a));
            ([a[0] + r1 * ab[0] + r2 * ac[0], a[1] + r1 * ab[1] + r2 * ac[1], a[2] + r1 * ab[2] + r2 * ac[2]], f as u32)
        })
        .unzip()
}

impl Reference {
    /// Prepares the original (positions and triangles, e.g. of a welded mesh).
    pub fn new(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<Reference> {
        if triangles.is_empty() {
            return Err(MeshmarkError::NoFaces);
        }
        let mut used = vec![false; positions.len()];
        for t in triangles {
            for &i in t {
                match used.get_mut(i as usize) {
                    Some(u) => *u = true,
                    None => {
                        return Err(MeshmarkError::InvalidArgument(format!(
                            "original triangle refers to vertex {i} of {}",
                            positions.len()
                        )))
                    }
                }
            }
        }
        let pts: Vec<[f64; 3]> = positions.iter().zip(&used).filter(|(_, &u)| u).map(|(p, _)| *p).collect();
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
        let face_normals = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| norm[i as usize]);
                let n = cross(sub(b, a), sub(c, a));
                let l = dot(n, n).sqrt();
                if l > 0.0 {
                    [n[0] / l, n[1] / l, n[2] / l]
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        let whole = surface_moments(&norm, triangles);
        let (samples, sample_triangles) = surface_samples(&norm, triangles, SURFACE_SAMPLES);
        // Parts a plane crop could leave: for each direction, the samples below a quantile.
        let (part_samples, _) = surface_samples(&norm, triangles, PART_SAMPLES);
        let samples = KdTree::new(&samples);
        let mut reference = Reference {
            center,
            diag,
            bvh: TriangleBvh::new(&norm, triangles),
            face_normals,
            samples,
            sample_triangles,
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
        let pts: Vec<[f64; 3]> = if triangles.is_empty() {
            positions.to_vec()
        } else {
            let mut used = vec![false; positions.len()];
            for t in triangles {
                for &i in t {
                    match used.get_mut(i as usize) {
                        Some(u) => *u = true,
                        None => {
                            return Err(MeshmarkError::InvalidArgument(format!(
                                "suspect triangle refers to vertex {i} of {}",
                                positions.len()
                            )))
                        }
                    }
                }
            }
            positions.iter().zip(&used).filter(|(_, &u)| u).map(|(p, _)| *p).collect()
        };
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
        let in_place = if opts.try_in_place {
            let k = sdiag / self.diag;
            let start = Sim {
                rotation: IDENTITY3,
                scale: k,
                translation: [0, 1, 2].map(|i| (scenter[i] - self.center[i]) / self.diag),
            };
            let f = self.icp_plane(medium, start, opts.medium_iterations, opts);
            trusted_in_place(&f, &start).then_some(f)
        } else {
            None
        };
        let mut best = match in_place {
            Some(f) => f,
            None => self.search_poses(&samples, &sm, opts),
        };
        if opts.explore_symmetries {
            best = self.explore_symmetries(best, medium, opts);
        }
        let fine = take(opts.fine_samples);
        let best = self.icp_plane(fine, best.sim, opts.fine_iterations, opts);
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
        let mut screened: Vec<Fit> =
            starts.iter().map(|&init| self.icp_point(screen, init, opts.screen_iterations, false, opts)).collect();
        screened.sort_by(|a, b| a.score.total_cmp(&b.score));
        let mut kept: Vec<Sim> = Vec::new();
        for f in &screened {
            if kept.len() >= opts.screen_keep.max(1) {
                break;
            }
            if kept.iter().all(|c| distinct(c, &f.sim)) {
                kept.push(f.sim);
            }
        }
        let coarse = take(opts.coarse_samples);
        let mut fits: Vec<Fit> =
            kept.iter().map(|&init| self.icp_point(coarse, init, opts.coarse_iterations, true, opts)).collect();
        fits.sort_by(|a, b| a.score.total_cmp(&b.score));
        let mut chosen: Vec<Sim> = Vec::new();
        for f in &fits {
            if chosen.len() >= opts.refine_candidates.max(1) {
                break;
            }
            if chosen.iter().all(|c| distinct(c, &f.sim)) {
                chosen.push(f.sim);
            }
        }
        let medium = take(opts.medium_samples);
        let mut best: Option<Fit> = None;
        for init in chosen {
            let f = self.icp_plane(medium, init, opts.medium_iterations, opts);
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
        let step = (self.samples.len() / PROBES).max(1);
        let probes: Vec<[f64; 3]> = (0..self.samples.len()).step_by(step).map(|i| self.samples.point(i)).collect();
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
                    .filter(|&&p| self.samples.nearest_within(turn.apply(p), SCREEN * SCREEN).is_some())
                    .count();
                if (near as f64) < 0.5 * probes.len().min(64) as f64 {
                    continue;
                }
                let f = self.icp_plane(&probes, turn, 6, &opts);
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
            let f = self.icp_plane(medium, turn.after(&best.sim), opts.medium_iterations, opts);
            if f.score < out.score {
                out = f;
            }
        }
        out
    }

    /// Trimmed point-to-point ICP with scale (closed form of Horn/Umeyama on the inliers) against
    /// the surface samples: robust from far-off starts and cheap, used to rank starting poses.
    fn icp_point(&self, pts: &[[f64; 3]], init: Sim, iters: usize, exact: bool, opts: &RegisterOptions) -> Fit {
        let mut sim = init;
        let mut targets = vec![[0.0; 3]; pts.len()];
        let mut d2 = vec![0.0; pts.len()];
        let mut sorted = Vec::with_capacity(pts.len());
        let mut inl = Vec::with_capacity(pts.len());
        // Each point's nearest sample at the previous pose: the next query starts from it.
        let mut near = vec![usize::MAX; pts.len()];
        let order = crate::mesh::spatial::spatial_order(pts);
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
    fn surface_d2(&self, x: [f64; 3]) -> Option<crate::mesh::spatial::SurfacePoint> {
        self.bvh.closest_point_within(x, FAR * FAR)
    }

    /// [`Reference::surface_d2`] starting from the triangle `hint` (`u32::MAX`: none), the
    /// answer for the same point at the previous pose: ICP moves points little between steps,
    /// so the old triangle bounds the search tightly. The answer is the same as without it.
    fn surface_d2_hinted(&self, x: [f64; 3], hint: u32) -> Option<crate::mesh::spatial::SurfacePoint> {
        if hint == u32::MAX {
            self.surface_d2(x)
        } else {
            self.bvh.closest_point_hinted(x, FAR * FAR, hint)
        }
    }

    /// Trimmed point-to-plane ICP with scale (Gauss–Newton on rotation, translation and scale,
    /// with a small point-to-point term against sliding) against the BVH: fast final convergence.
    /// Returns the best state seen (a Gauss–Newton step need not descend).
    fn icp_plane(&self, pts: &[[f64; 3]], init: Sim, iters: usize, opts: &RegisterOptions) -> Fit {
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
        let order = crate::mesh::spatial::spatial_order(pts);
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
            let Some(dx) = solve7(ata, atb) else { break };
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

/// Registers `suspect` onto the original mesh `(positions, triangles)` with default options.
pub fn register(
    original_positions: &[[f64; 3]],
    original_triangles: &[[u32; 3]],
    suspect: &RawMesh,
) -> Result<Registration> {
    Reference::new(original_positions, original_triangles)?.register_mesh(suspect, &RegisterOptions::default())
}

/// Least-squares similarity taking `src[i]` to `dst[i]` over `idx` (Horn's quaternion method,
/// Umeyama's scale). `None` when the points are degenerate.
fn absolute_orientation(src: &[[f64; 3]], dst: &[[f64; 3]], idx: &[usize]) -> Option<Sim> {
    if idx.len() < 3 {
        return None;
    }
    let inv = 1.0 / idx.len() as f64;
    let mut ms = [0.0; 3];
    let mut md = [0.0; 3];
    for &i in idx {
        for k in 0..3 {
            ms[k] += src[i][k] * inv;
            md[k] += dst[i][k] * inv;
        }
    }
    let mut s = [[0.0; 3]; 3];
    let mut var = 0.0;
    for &i in idx {
        let a = sub(src[i], ms);
        let b = sub(dst[i], md);
        var += dot(a, a);
        for r in 0..3 {
            for c in 0..3 {
                s[r][c] += a[r] * b[c];
            }
        }
    }
    if !positive(var) {
        return None;
    }
    let (sxx, sxy, sxz) = (s[0][0], s[0][1], s[0][2]);
    let (syx, syy, syz) = (s[1][0], s[1][1], s[1][2]);
    let (szx, szy, szz) = (s[2][0], s[2][1], s[2][2]);
    let nmat = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let (_, vecs) = sym_eigen::<4>(nmat);
    let q = [vecs[0][0], vecs[1][0], vecs[2][0], vecs[3][0]];
    let ql = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !positive(ql) {
        return None;
    }
    let r = quaternion_to_matrix(q.map(|v| v / ql));
    let mut num = 0.0;
    for &i in idx {
        let a = mat_vec(&r, sub(src[i], ms));
        num += dot(sub(dst[i], md), a);
    }
    let scale = num / var;
    if !positive(scale) || !scale.is_finite() {
        return None;
    }
    let rm = mat_vec(&r, ms);
    Some(Sim { rotation: r, scale, translation: [md[0] - scale * rm[0], md[1] - scale * rm[1], md[2] - scale * rm[2]] })
}

/// Solves a 7×7 system by Gaussian elimination with partial pivoting.
fn solve7(mut a: [[f64; 7]; 7], mut b: [f64; 7]) -> Option<[f64; 7]> {
    for col in 0..7 {
        let piv = (col..7).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()).then(j.cmp(&i)))?;
        if a[piv][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..7 {
            let f = a[r][col] / a[col][col];
            for c in col..7 {
                a[r][c] -= f * a[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 7];
    for r in (0..7).rev() {
        let mut s = b[r];
        for c in r + 1..7 {
            s -= a[r][c] * x[c];
        }
        x[r] = s / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_inverse_and_composition() {
        let s = Similarity {
            rotation: quaternion_to_matrix([0.5, 0.5, 0.5, 0.5]),
            scale: 2.5,
            translation: [1.0, -2.0, 3.0],
        };
        let p = [0.3, 0.7, -1.1];
        let back = s.inverse().apply(s.apply(p));
        for k in 0..3 {
            assert!((back[k] - p[k]).abs() < 1e-12);
        }
        let id = s.inverse().after(&s);
        assert!(id.rotation_angle_to(&Similarity::identity()) < 1e-6);
        assert!((id.scale - 1.0).abs() < 1e-12);
    }

    #[test]
    fn jacobi_eigen_and_axis_candidates() {
        let (vals, vecs) = sym_eigen::<3>([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        assert!((vals[0] - 5.0).abs() < 1e-12 && (vals[1] - 3.0).abs() < 1e-12);
        assert!((vals[2] - 1.0).abs() < 1e-12);
        assert!((vecs[2][0].abs() - 1.0).abs() < 1e-12);
        let c = axis_candidates();
        assert_eq!(c.len(), 24);
        for (m, map) in &c {
            assert!((det3(m) - 1.0).abs() < 1e-12);
            for (j, &(k, sign)) in map.iter().enumerate() {
                assert_eq!(m[k][j], sign);
            }
        }
    }

    #[test]
    fn part_moments_match_the_moments_of_each_part() {
        // A bumpy sphere's surface samples, as `Reference::new` takes them.
        let (pos, tris) = {
            let (nu, nv) = (24usize, 12usize);
            let mut pos = Vec::new();
            for j in 0..=nv {
                for i in 0..nu {
                    let (u, v) =
                        (i as f64 / nu as f64 * std::f64::consts::TAU, j as f64 / nv as f64 * std::f64::consts::PI);
                    let r = 1.0 + 0.2 * (3.0 * u).sin() * v.sin() + 0.1 * v.cos();
                    pos.push([r * v.sin() * u.cos(), 0.7 * r * v.sin() * u.sin(), 1.3 * r * v.cos()]);
                }
            }
            let mut tris = Vec::new();
            for j in 0..nv as u32 {
                for i in 0..nu as u32 {
                    let (a, b) = (j * nu as u32 + i, j * nu as u32 + (i + 1) % nu as u32);
                    tris.push([a, b, a + nu as u32]);
                    tris.push([b, b + nu as u32, a + nu as u32]);
                }
            }
            (pos, tris)
        };
        let (samples, _) = surface_samples(&pos, &tris, 500);
        let parts = part_moments(&samples, 2.0);
        let dirs = directions();
        assert_eq!(parts.len(), dirs.len() * PART_SHARES.len());
        let bits = |m: &Moments| {
            let mut v: Vec<u64> = m.centroid.iter().chain(m.axes.iter().flatten()).map(|x| x.to_bits()).collect();
            v.extend(m.eigen.iter().chain(&m.skew).chain([&m.spread, &m.area]).map(|x| x.to_bits()));
            v
        };
        for (di, d) in dirs.iter().enumerate() {
            let mut keyed: Vec<(f64, usize)> = samples.iter().enumerate().map(|(i, &p)| (dot(p, *d), i)).collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (si, share) in PART_SHARES.iter().enumerate() {
                let k = ((share * keyed.len() as f64).round() as usize).clamp(1, keyed.len());
                let subset: Vec<[f64; 3]> = keyed[..k].iter().map(|&(_, i)| samples[i]).collect();
                let direct = point_moments(&subset, share * 2.0);
                assert_eq!(bits(&parts[di * PART_SHARES.len() + si]), bits(&direct), "direction {di}, share {share}");
            }
        }
    }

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

    #[test]
    fn horn_recovers_an_exact_similarity() {
        let s = Similarity {
            rotation: quaternion_to_matrix([0.8, 0.0, 0.6, 0.0]),
            scale: 1.7,
            translation: [0.1, 0.2, 0.3],
        };
        let src: Vec<[f64; 3]> = (0..20)
            .map(|i| {
                let f = i as f64;
                [f.sin(), (1.3 * f).cos(), 0.1 * f]
            })
            .collect();
        let dst: Vec<[f64; 3]> = src.iter().map(|&p| s.apply(p)).collect();
        let idx: Vec<usize> = (0..20).collect();
        let r = absolute_orientation(&src, &dst, &idx).unwrap();
        assert!(r.rotation_angle_to(&s) < 1e-6);
        assert!((r.scale - 1.7).abs() < 1e-12);
    }
}
