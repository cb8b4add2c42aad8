//! Similarity transforms `x ↦ s·R·x + t` (rotation, uniform scale, translation): what the
//! similarity attack applies and what registration finds, composed and inverted exactly.

use super::mat3::{mat_mul, mat_vec, transpose, IDENTITY3};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::mat3::quaternion_to_matrix;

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
}
