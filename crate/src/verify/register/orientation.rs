//! Absolute orientation: the least-squares similarity between two matched point sets, by Horn's
//! quaternion method with Umeyama's scale, the closed-form step of point-to-point ICP.

// Matrix and moment arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use super::sampling::positive;
use crate::numeric::dense::sym_eigen;
use crate::numeric::mat3::{mat_vec, quaternion_to_matrix};
use crate::numeric::similarity::Similarity;
use crate::numeric::vec3::{dot, sub};

/// Least-squares similarity taking `src[i]` to `dst[i]` over `idx` (Horn's quaternion method,
/// Umeyama's scale). `None` when the points are degenerate.
pub(super) fn absolute_orientation(src: &[[f64; 3]], dst: &[[f64; 3]], idx: &[usize]) -> Option<Similarity> {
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
    Some(Similarity {
        rotation: r,
        scale,
        translation: [md[0] - scale * rm[0], md[1] - scale * rm[1], md[2] - scale * rm[2]],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
