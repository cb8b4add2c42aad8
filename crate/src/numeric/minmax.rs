//! Minimum and maximum of floats as one compare and select. On wasm32, `f32::min` and `f64::min`
//! become calls to `fminf` / `fmin` (their NaN rule has no single instruction there), which
//! showed in the profiles of box building, line queries and distortion; the inputs of those are
//! finite, so the NaN rule is never needed.

/// The smaller of `a` and `b` (`a` when they compare equal).
#[inline(always)]
pub fn min<T: PartialOrd + Copy>(a: T, b: T) -> T {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of `a` and `b` (`a` when they compare equal).
#[inline(always)]
pub fn max<T: PartialOrd + Copy>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

/// The corners `(lo, hi)` of the axis-aligned box around `points` (infinite and reversed when
/// there are none).
pub fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = min(lo[k], p[k]);
            hi[k] = max(hi[k], p[k]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_the_standard_library_on_finite_values() {
        let xs = [-3.5f64, -0.25, 0.0, 1e-300, 2.0, f64::INFINITY, f64::NEG_INFINITY];
        for &a in &xs {
            for &b in &xs {
                assert_eq!(min(a, b), a.min(b));
                assert_eq!(max(a, b), a.max(b));
                assert_eq!(min(a as f32, b as f32), (a as f32).min(b as f32));
            }
        }
    }
}
