//! Two-lane `f64` kernels for the dense vector work of the spectral solvers: dot products of one
//! vector with several at once and updates by several at once. Each sum has one fixed order
//! (even and odd entries in two lanes, added at the end, then the odd tail), written with explicit
//! SIMD on wasm32 and x86_64 and as scalar code with the same order elsewhere, so the bits are the
//! same on every platform and thread.

/// How many vectors one kernel call handles at most (the register budget on both SIMD targets).
pub const WIDTH: usize = 4;

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod pair {
    use core::arch::wasm32::*;

    /// Two `f64` lanes.
    #[derive(Clone, Copy)]
    pub struct F2(v128);

    impl F2 {
        #[inline(always)]
        pub fn zero() -> F2 {
            F2(f64x2_splat(0.0))
        }
        #[inline(always)]
        pub fn splat(x: f64) -> F2 {
            F2(f64x2_splat(x))
        }
        /// Entries `i` and `i + 1` of `s` (bounds checked by the slice).
        #[inline(always)]
        pub fn load(s: &[f64], i: usize) -> F2 {
            let two = &s[i..i + 2];
            // SAFETY: `two` is two initialised f64s; v128_load allows unaligned addresses.
            F2(unsafe { v128_load(two.as_ptr() as *const v128) })
        }
        #[inline(always)]
        pub fn store(self, s: &mut [f64], i: usize) {
            let two = &mut s[i..i + 2];
            // SAFETY: `two` is two f64s owned mutably here; unaligned stores are allowed.
            unsafe { v128_store(two.as_mut_ptr() as *mut v128, self.0) }
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            F2(f64x2_add(self.0, o.0))
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            F2(f64x2_sub(self.0, o.0))
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            F2(f64x2_mul(self.0, o.0))
        }
        #[inline(always)]
        pub fn sum(self) -> f64 {
            f64x2_extract_lane::<0>(self.0) + f64x2_extract_lane::<1>(self.0)
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod pair {
    use core::arch::x86_64::*;

    /// Two `f64` lanes.
    #[derive(Clone, Copy)]
    pub struct F2(__m128d);

    // SAFETY (every block below): SSE2 is part of the x86_64 baseline, and the loads and stores
    // go through two-element subslices, so they stay in bounds; unaligned forms are used.
    impl F2 {
        #[inline(always)]
        pub fn zero() -> F2 {
            F2(unsafe { _mm_setzero_pd() })
        }
        #[inline(always)]
        pub fn splat(x: f64) -> F2 {
            F2(unsafe { _mm_set1_pd(x) })
        }
        /// Entries `i` and `i + 1` of `s` (bounds checked by the slice).
        #[inline(always)]
        pub fn load(s: &[f64], i: usize) -> F2 {
            let two = &s[i..i + 2];
            F2(unsafe { _mm_loadu_pd(two.as_ptr()) })
        }
        #[inline(always)]
        pub fn store(self, s: &mut [f64], i: usize) {
            let two = &mut s[i..i + 2];
            unsafe { _mm_storeu_pd(two.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            F2(unsafe { _mm_add_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            F2(unsafe { _mm_sub_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            F2(unsafe { _mm_mul_pd(self.0, o.0) })
        }
        #[inline(always)]
        pub fn sum(self) -> f64 {
            let mut out = [0.0f64; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out[0] + out[1]
        }
    }
}

#[cfg(not(any(all(target_arch = "wasm32", target_feature = "simd128"), target_arch = "x86_64")))]
mod pair {
    /// Two `f64` lanes, in plain scalar code with the SIMD targets' order.
    #[derive(Clone, Copy)]
    pub struct F2([f64; 2]);

    impl F2 {
        #[inline(always)]
        pub fn zero() -> F2 {
            F2([0.0; 2])
        }
        #[inline(always)]
        pub fn splat(x: f64) -> F2 {
            F2([x; 2])
        }
        #[inline(always)]
        pub fn load(s: &[f64], i: usize) -> F2 {
            F2([s[i], s[i + 1]])
        }
        #[inline(always)]
        pub fn store(self, s: &mut [f64], i: usize) {
            s[i] = self.0[0];
            s[i + 1] = self.0[1];
        }
        #[inline(always)]
        pub fn add(self, o: F2) -> F2 {
            F2([self.0[0] + o.0[0], self.0[1] + o.0[1]])
        }
        #[inline(always)]
        pub fn sub(self, o: F2) -> F2 {
            F2([self.0[0] - o.0[0], self.0[1] - o.0[1]])
        }
        #[inline(always)]
        pub fn mul(self, o: F2) -> F2 {
            F2([self.0[0] * o.0[0], self.0[1] * o.0[1]])
        }
        #[inline(always)]
        pub fn sum(self) -> f64 {
            self.0[0] + self.0[1]
        }
    }
}

use pair::F2;

/// `x · y` (equal lengths).
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    dots(&[x], y)[0]
}

/// `out[c] = cols[c] · v` for up to [`WIDTH`] vectors of `v`'s length, reading `v` once.
pub fn dots(cols: &[&[f64]], v: &[f64]) -> [f64; WIDTH] {
    let n = v.len();
    let pairs = n / 2 * 2;
    let mut acc = [F2::zero(); WIDTH];
    let mut out = [0.0; WIDTH];
    macro_rules! run {
        ($w:literal) => {{
            let c: [&[f64]; $w] = std::array::from_fn(|k| &cols[k][..n]);
            for i in (0..pairs).step_by(2) {
                let x = F2::load(v, i);
                for k in 0..$w {
                    acc[k] = acc[k].add(F2::load(c[k], i).mul(x));
                }
            }
            for k in 0..$w {
                out[k] = acc[k].sum();
                if pairs < n {
                    out[k] += c[k][n - 1] * v[n - 1];
                }
            }
        }};
    }
    match cols.len() {
        1 => run!(1),
        2 => run!(2),
        3 => run!(3),
        4 => run!(4),
        w => panic!("lanes::dots takes 1 to {WIDTH} vectors, not {w}"),
    }
    out
}

/// `v -= Σ coeffs[c] · cols[c]` for up to [`WIDTH`] vectors, subtracting in column order.
pub fn subtract(v: &mut [f64], cols: &[&[f64]], coeffs: &[f64]) {
    let n = v.len();
    let pairs = n / 2 * 2;
    macro_rules! run {
        ($w:literal) => {{
            let c: [&[f64]; $w] = std::array::from_fn(|k| &cols[k][..n]);
            let s: [F2; $w] = std::array::from_fn(|k| F2::splat(coeffs[k]));
            for i in (0..pairs).step_by(2) {
                let mut x = F2::load(v, i);
                for k in 0..$w {
                    x = x.sub(F2::load(c[k], i).mul(s[k]));
                }
                x.store(v, i);
            }
            if pairs < n {
                for k in 0..$w {
                    v[n - 1] -= c[k][n - 1] * coeffs[k];
                }
            }
        }};
    }
    match cols.len() {
        0 => {}
        1 => run!(1),
        2 => run!(2),
        3 => run!(3),
        4 => run!(4),
        w => panic!("lanes::subtract takes up to {WIDTH} vectors, not {w}"),
    }
}

/// `v += Σ coeffs[c] · cols[c]` over any number of vectors, [`WIDTH`] at a time.
pub fn combine(v: &mut [f64], cols: &[&[f64]], coeffs: &[f64]) {
    let negated: Vec<f64> = coeffs.iter().map(|c| -c).collect();
    for (c, s) in cols.chunks(WIDTH).zip(negated.chunks(WIDTH)) {
        subtract(v, c, s);
    }
}

/// `v`'s Euclidean length.
pub fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vector(n: usize, seed: f64) -> Vec<f64> {
        (0..n).map(|i| ((i as f64 + 1.0) * seed).sin()).collect()
    }

    /// The documented order, in plain scalar code: what every target must reproduce bit for bit.
    fn reference_dot(x: &[f64], y: &[f64]) -> f64 {
        let n = x.len();
        let (mut even, mut odd) = (0.0, 0.0);
        for i in (0..n / 2 * 2).step_by(2) {
            even += x[i] * y[i];
            odd += x[i + 1] * y[i + 1];
        }
        let mut s = even + odd;
        if n % 2 == 1 {
            s += x[n - 1] * y[n - 1];
        }
        s
    }

    #[test]
    fn dots_follow_the_documented_order_exactly() {
        for n in [0, 1, 2, 7, 64, 501] {
            let v = vector(n, 0.37);
            let cols: Vec<Vec<f64>> = (0..WIDTH).map(|k| vector(n, 1.1 + k as f64)).collect();
            for w in 1..=WIDTH {
                let refs: Vec<&[f64]> = cols[..w].iter().map(Vec::as_slice).collect();
                let got = dots(&refs, &v);
                for k in 0..w {
                    assert_eq!(got[k].to_bits(), reference_dot(&cols[k], &v).to_bits(), "n {n} width {w} col {k}");
                }
            }
        }
    }

    #[test]
    fn updates_subtract_in_column_order_exactly() {
        for n in [1, 2, 9, 500] {
            let cols: Vec<Vec<f64>> = (0..6).map(|k| vector(n, 0.3 + k as f64)).collect();
            let coeffs = [0.5, -1.25, 3.0, 0.125, -2.0, 0.75];
            let refs: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
            let mut got = vector(n, 2.2);
            combine(&mut got, &refs, &coeffs);
            let mut want = vector(n, 2.2);
            for (chunk, cs) in cols.chunks(WIDTH).zip(coeffs.chunks(WIDTH)) {
                for (i, x) in want.iter_mut().enumerate() {
                    let mut acc = *x;
                    for (c, s) in chunk.iter().zip(cs) {
                        acc -= c[i] * -s;
                    }
                    *x = acc;
                }
            }
            assert!(got.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "n {n}");
        }
    }
}
