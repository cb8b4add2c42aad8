//! The robust scheme's truncated patch bases against the full dense decomposition, over every
//! patch of every mesh in tests/fixtures/meshes: same eigenvalues, vectors in the same
//! eigenspaces, orthonormal. Whichever solver a patch takes (Lanczos shifted into the band,
//! below the spectrum, or dense), the harmonics must be the true lowest ones.

mod common;

use meshmark::mesh::partition::partition;
use meshmark::schemes::robust::params::harmonics_needed;
use meshmark::spectral::PatchBasis;
use meshmark::spectral::DEFAULT_PATCH_SIZE;

fn fixture_names() -> Vec<String> {
    let dir = format!("{}/../tests/fixtures/meshes", env!("CARGO_MANIFEST_DIR"));
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| meshmark::io::detect(n, &[]).is_ok())
        .collect();
    names.sort();
    names
}

#[test]
fn truncated_bases_are_the_lowest_harmonics_of_every_fixture_patch() {
    let names = fixture_names();
    assert!(names.len() >= 6, "fixtures missing: {names:?}");
    let mut patches_checked = 0;
    for name in &names {
        let mesh = common::welded(name);
        let adj = mesh.adjacency();
        let p = partition(&adj, DEFAULT_PATCH_SIZE);
        for (index, patch) in p.patches.iter().enumerate() {
            let count = harmonics_needed(patch.len(), p.patches.len()).min(patch.len());
            let low = PatchBasis::compute_low(patch, &adj, count).unwrap();
            let dense = PatchBasis::compute(patch, &adj).unwrap();
            let n = patch.len();
            let at = |k: usize| format!("{name} patch {index} ({n} vertices) harmonic {k}");
            assert_eq!(low.harmonics(), count, "{}", at(0));
            for k in 0..count {
                let lambda = low.eigenvalues[k];
                assert!(
                    (lambda - dense.eigenvalues[k]).abs() < 1e-9,
                    "{}: λ {lambda} vs {}",
                    at(k),
                    dense.eigenvalues[k]
                );
                // Symmetric patches have repeated eigenvalues, whose vectors are any basis of
                // their eigenspace: the test is the vector's share inside that eigenspace.
                let inside: f64 = (0..n)
                    .filter(|&j| (dense.eigenvalues[j] - lambda).abs() < 1e-7)
                    .map(|j| (0..n).map(|i| low.w[(i, k)] * dense.w[(i, j)]).sum::<f64>().powi(2))
                    .sum();
                assert!(inside > 1.0 - 1e-8, "{}: only {inside} inside its eigenspace", at(k));
                for l in 0..=k {
                    let dot: f64 = (0..n).map(|i| low.w[(i, k)] * low.w[(i, l)]).sum();
                    let expected = if l == k { 1.0 } else { 0.0 };
                    assert!((dot - expected).abs() < 1e-10, "{}: dot with {l} is {dot}", at(k));
                }
            }
            patches_checked += 1;
        }
    }
    assert!(patches_checked > 100, "{patches_checked} patches");
}
