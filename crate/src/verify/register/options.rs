//! How a registration is tuned and what it returns.

use crate::numeric::similarity::Similarity;

/// Tuning of [`Reference::register`](super::Reference::register); the defaults suit meshes of a few hundred to a million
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
