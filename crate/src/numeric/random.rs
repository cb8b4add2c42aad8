//! Deterministic pseudo-random streams: ChaCha20 seeded by a key's derived seed or by an attack's
//! seed, and the draws both take from it (integers without modulo bias, uniform floats, signs,
//! unit vectors, rotations, permutations). Only arithmetic and `sqrt` sit on top of the cipher
//! (no `sin` or `ln`, whose last bit may differ between platforms' math libraries), so a seed
//! draws the same numbers natively and in wasm.

use super::mat3::quaternion_to_matrix;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

/// A seeded stream of numbers, the same on every platform.
pub struct Stream {
    rng: ChaCha20Rng,
}

impl Stream {
    /// The stream of a 256-bit seed.
    pub fn from_seed(seed: [u8; 32]) -> Stream {
        Stream { rng: ChaCha20Rng::from_seed(seed) }
    }

    /// The stream of a 64-bit seed (expanded as `rand_core`'s `seed_from_u64` does).
    pub fn from_u64(seed: u64) -> Stream {
        Stream { rng: ChaCha20Rng::seed_from_u64(seed) }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// A uniform integer in `0..n` (`n > 0`), without modulo bias.
    pub fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let v = self.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }

    /// A uniform float in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// A random sign, +1 or −1.
    pub fn sign(&mut self) -> f64 {
        if self.next_u64() & 1 == 1 {
            1.0
        } else {
            -1.0
        }
    }

    /// A uniformly random unit vector (rejection from the cube, so only `sqrt` is needed).
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let v = [self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0)];
            let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if l2 > 1e-4 && l2 <= 1.0 {
                let l = l2.sqrt();
                return [v[0] / l, v[1] / l, v[2] / l];
            }
        }
    }

    /// A uniformly random rotation matrix (a uniform unit quaternion by rejection in 4D).
    pub fn rotation(&mut self) -> [[f64; 3]; 3] {
        let q = loop {
            let q =
                [self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0)];
            let l2: f64 = q.iter().map(|x| x * x).sum();
            if l2 > 1e-4 && l2 <= 1.0 {
                let l = l2.sqrt();
                break q.map(|x| x / l);
            }
        };
        quaternion_to_matrix(q)
    }

    /// A random permutation of `0..n` (Fisher–Yates): `p[new] = old`.
    pub fn permutation(&mut self, n: usize) -> Vec<u32> {
        let mut p: Vec<u32> = (0..n as u32).collect();
        for i in (1..n).rev() {
            let j = self.below(i as u64 + 1) as usize;
            p.swap(i, j);
        }
        p
    }
}
