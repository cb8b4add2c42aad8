//! Candidate tests: is a given payload's mark in the soft evidence of a read, and how sure can a
//! verdict be that a recipient is not named by chance. This file owns the per-recipient payloads
//! (a keyed hash of the id), the soft evidence a read leaves, and two kinds of bound on a score.
//!
//! A candidate's score is `S = Σ_j s_j w_j`: its codeword's signs `s_j` (±1) against the soft
//! evidence `w_j` (positive reads 1). Two nulls bound it:
//!
//! - *No mark under this key* (an unmarked file, a wrong key): the keyed chips are random and
//!   independent of the file, so for any fixed candidate each `s_j w_j` is a centred variable of
//!   known law (sub-Gaussian with unit variance proxy for the informed layer's normalised
//!   correlations, uniform on [−1, 1] for the blind layer's lattice offsets). This is the bound for
//!   the owner's own message.
//! - *This recipient is innocent*: their payload is a keyed hash of their id, so to anyone without
//!   the key it is a uniform 64-bit value independent of the file, whatever other recipients'
//!   marks the file holds (colluders averaged, mixed or edited). Given the evidence `w`,
//!   `P(S ≥ t) ≤ min_λ E_u[e^{λ S(u)}] e^{−λ t}` (Chernoff), with the expectation over uniform
//!   payloads computed exactly: on the code's trellis for the informed layer's codeword, as
//!   `Π cosh(λ w_b)` for the blind layer's 64 uncoded bits. The bound holds for every evidence, so
//!   a list of N recipients names an innocent with probability at most N times the threshold.

use crate::numeric::random::Stream;
use crate::schemes::code::{self, CODED_BITS, MEMORY, STATES};
use crate::schemes::key::Key;
use crate::schemes::payload::{bit, PAYLOAD_BITS};

/// The payload of recipient `id` under `key`: the first 64 bits of a keyed stream labelled with
/// the id. Any two ids get independent-looking payloads (their codewords differ in about half
/// their coded bits), and nobody without the passphrase can compute or steer one.
pub fn recipient_payload(key: &Key, id: &str) -> u64 {
    let mut s: Stream = key.stream(&format!("meshmark/recipient/v1/{id}"), 0);
    s.next_u64()
}

/// What a read leaves for candidate tests: one soft value per transmitted bit, positive where
/// the bit reads 1.
#[derive(Debug, Clone, PartialEq)]
pub enum Evidence {
    /// The informed layer's coded bits (`CODED_BITS` of them): each correlation over its null
    /// standard deviation, 0 where a coded bit lost every carrier.
    Coded(Vec<f64>),
    /// The blind layer's 64 payload bits: `1 − 4·d/Δ` towards the lattice of a 1, with `d` the
    /// distance of the bit's projection to that lattice (so ±1 on a lattice, 0 halfway).
    Uncoded(Vec<f64>),
}

impl Evidence {
    /// The soft values.
    pub fn values(&self) -> &[f64] {
        match self {
            Evidence::Coded(v) | Evidence::Uncoded(v) => v,
        }
    }

    /// The score of `payload`: its signs against the soft values.
    pub fn score(&self, payload: u64) -> f64 {
        match self {
            Evidence::Coded(w) => code::correlation(payload, w),
            Evidence::Uncoded(v) => (0..PAYLOAD_BITS).map(|b| if bit(payload, b) { v[b] } else { -v[b] }).sum(),
        }
    }

    /// `ln` of the bound on the chance that a file without this key's mark of `payload` (an
    /// unmarked file or another key's) scores as high as this one does.
    pub fn ln_p_unmarked(&self, payload: u64) -> f64 {
        let t = self.score(payload);
        if t <= 0.0 {
            return 0.0;
        }
        match self {
            // Hoeffding for a sum of m unit-proxy sub-Gaussian terms.
            Evidence::Coded(w) => {
                let m = w.iter().filter(|x| **x != 0.0).count() as f64;
                if m == 0.0 {
                    0.0
                } else {
                    (-t * t / (2.0 * m)).min(0.0)
                }
            }
            // Chernoff for 64 independent uniforms on [−1, 1]: E e^{λx} = sinh λ / λ.
            Evidence::Uncoded(v) => {
                let n = v.len() as f64;
                let ln_m = |l: f64| n * ln_sinhc(l);
                ChernoffTable::new(n.sqrt() / 3f64.sqrt(), ln_m).ln_p(t)
            }
        }
    }

    /// The table bounding an innocent recipient's score (see the module notes), built once per
    /// read for any number of candidates.
    pub fn innocent_table(&self) -> ChernoffTable {
        let sd = self.values().iter().map(|x| x * x).sum::<f64>().sqrt();
        match self {
            Evidence::Coded(w) => ChernoffTable::new(sd, |l| ln_mgf_coded(w, l)),
            Evidence::Uncoded(v) => ChernoffTable::new(sd, |l| ln_mgf_uncoded(v, l)),
        }
    }
}

/// `ln(sinh λ / λ)`, stable for large λ.
fn ln_sinhc(l: f64) -> f64 {
    if l < 1e-4 {
        return l * l / 6.0;
    }
    // sinh λ = e^λ (1 − e^{−2λ}) / 2.
    l + (-(-2.0 * l).exp()).ln_1p() - std::f64::consts::LN_2 - l.ln()
}

/// `ln(e^a + e^b)` without overflow.
fn log_add(a: f64, b: f64) -> f64 {
    if a == f64::NEG_INFINITY {
        return b;
    }
    if b == f64::NEG_INFINITY {
        return a;
    }
    let m = a.max(b);
    m + ((a - m).exp() + (b - m).exp()).ln()
}

/// `ln E_u[exp(λ Σ_j s_j(u) w_j)]` over payloads `u` uniform in {0,1}⁶⁴, where `s(u)` is the ±1
/// codeword of `u`: a forward pass over the encoder's trellis (each payload bit a fair coin, the
/// tail zeros), exact.
pub fn ln_mgf_coded(w: &[f64], lambda: f64) -> f64 {
    assert_eq!(w.len(), CODED_BITS, "one soft value per coded bit");
    let mut alpha = vec![f64::NEG_INFINITY; STATES];
    alpha[0] = 0.0;
    let half = -std::f64::consts::LN_2;
    for t in 0..PAYLOAD_BITS + MEMORY {
        let mut next = vec![f64::NEG_INFINITY; STATES];
        let inputs: &[bool] = if t < PAYLOAD_BITS { &[false, true] } else { &[false] };
        let prior = if t < PAYLOAD_BITS { half } else { 0.0 };
        for (s, &a) in alpha.iter().enumerate() {
            if a == f64::NEG_INFINITY {
                continue;
            }
            for &u in inputs {
                let (n, out) = code::step(s, u);
                let branch: f64 = out.iter().zip(&w[3 * t..3 * t + 3]).map(|(&o, &x)| if o { x } else { -x }).sum();
                next[n] = log_add(next[n], a + prior + lambda * branch);
            }
        }
        alpha = next;
    }
    alpha[0]
}

/// `ln E_s[exp(λ Σ_b s_b v_b)]` for independent fair signs: `Σ ln cosh(λ v_b)`.
pub fn ln_mgf_uncoded(v: &[f64], lambda: f64) -> f64 {
    v.iter()
        .map(|&x| {
            let a = (lambda * x).abs();
            // ln cosh a = a + ln(1 + e^{−2a}) − ln 2, stable for large a.
            a + (-2.0 * a).exp().ln_1p() - std::f64::consts::LN_2
        })
        .sum()
}

/// A Chernoff bound `P(S ≥ t) ≤ min_λ exp(ln M(λ) − λ t)` tabulated on a grid of λ, so any
/// number of candidates is bounded at the cost of one table. Every grid point gives a valid
/// bound; the grid only loses a little tightness.
#[derive(Debug, Clone)]
pub struct ChernoffTable {
    lambdas: Vec<f64>,
    ln_m: Vec<f64>,
}

/// Grid points per factor of ten in λ.
const GRID_PER_DECADE: usize = 24;
/// Decades the grid spans: λ from 10⁻²/σ to 10³/σ, σ the score's null standard deviation (the
/// optimum is near t/σ² for Gaussian-like scores and grows without end where the score is at
/// its maximum, as for a clean blind read).
const GRID_DECADES: usize = 5;

impl ChernoffTable {
    /// The table for a score whose log-MGF is `ln_m` and whose null standard deviation is about
    /// `scale`.
    pub fn new(scale: f64, ln_m: impl Fn(f64) -> f64) -> ChernoffTable {
        let scale = if scale > 0.0 && scale.is_finite() { scale } else { 1.0 };
        let points = GRID_DECADES * GRID_PER_DECADE + 1;
        let lambdas: Vec<f64> =
            (0..points).map(|i| 10f64.powf(-2.0 + i as f64 / GRID_PER_DECADE as f64) / scale).collect();
        let ln_m = lambdas.iter().map(|&l| ln_m(l)).collect();
        ChernoffTable { lambdas, ln_m }
    }

    /// `ln` of the bound on `P(S ≥ t)` (0 for `t ≤ 0`).
    pub fn ln_p(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        self.lambdas.iter().zip(&self.ln_m).map(|(l, m)| m - l * t).fold(0.0, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::random::Stream;

    fn gaussian(s: &mut Stream) -> f64 {
        // Box–Muller from two uniforms in (0, 1].
        let u1 = ((s.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (s.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    #[test]
    fn recipient_payloads_are_keyed_and_far_apart() {
        let key = Key::from_passphrase("shop");
        let a = recipient_payload(&key, "buyer001");
        let b = recipient_payload(&key, "buyer011");
        assert_ne!(a, b);
        assert_eq!(a, recipient_payload(&key, "buyer001"));
        assert_ne!(a, recipient_payload(&Key::from_passphrase("other"), "buyer001"));
        let differ = code::encode(a).iter().zip(code::encode(b)).filter(|(x, y)| **x != *y).count();
        assert!((70..=140).contains(&differ), "{differ} of {CODED_BITS} coded bits differ");
    }

    #[test]
    fn the_trellis_mgf_is_exact_on_a_short_check() {
        // At λ = 0 the MGF is 1; its derivative is the mean score, 0 (every coded bit is a fair
        // sign except where the zero tail fixes it, and w is zero there).
        let mut w = vec![0.0; CODED_BITS];
        for (j, x) in w.iter_mut().enumerate().take(3 * PAYLOAD_BITS) {
            *x = ((j * 37 % 11) as f64 - 5.0) / 3.0;
        }
        assert!(ln_mgf_coded(&w, 0.0).abs() < 1e-12);
        let h = 1e-5;
        let slope = (ln_mgf_coded(&w, h) - ln_mgf_coded(&w, -h)) / (2.0 * h);
        assert!(slope.abs() < 1e-6, "{slope}");
        // The second derivative is the variance of the score over uniform payloads (not Σ w²:
        // the first step's three coded bits are one input bit), checked against sampling.
        let var = (ln_mgf_coded(&w, h) + ln_mgf_coded(&w, -h) - 2.0 * ln_mgf_coded(&w, 0.0)) / (h * h);
        let mut s = Stream::from_seed([5; 32]);
        let n = 40_000;
        let scores: Vec<f64> = (0..n).map(|_| code::correlation(s.next_u64(), &w)).collect();
        let mean = scores.iter().sum::<f64>() / n as f64;
        let sampled = scores.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((var - sampled).abs() < 0.03 * sampled, "{var} vs {sampled}");
    }

    #[test]
    fn innocent_bounds_hold_on_random_payloads() {
        // Evidence from the mean of two marked codewords plus noise; ten thousand random
        // payloads (innocents) against it: the observed tail never exceeds the bound.
        let mut s = Stream::from_seed([7; 32]);
        let (a, b) = (s.next_u64(), s.next_u64());
        let (ca, cb) = (code::encode(a), code::encode(b));
        let w: Vec<f64> = (0..CODED_BITS)
            .map(|j| 1.5 * ((ca[j] as i32 * 2 - 1) + (cb[j] as i32 * 2 - 1)) as f64 / 2.0 + gaussian(&mut s))
            .collect();
        let ev = Evidence::Coded(w);
        let table = ev.innocent_table();
        let scores: Vec<f64> = (0..10_000).map(|_| ev.score(s.next_u64())).collect();
        for t in [5.0, 10.0, 20.0, 30.0] {
            let observed = scores.iter().filter(|&&x| x >= t).count() as f64 / scores.len() as f64;
            let bound = table.ln_p(t).exp();
            assert!(observed <= bound + 3.0 * (bound / 10_000.0).sqrt() + 1e-4, "t {t}: {observed} > {bound}");
        }
        // Both colluders stand far above every innocent.
        let worst = table.ln_p(ev.score(a)).max(table.ln_p(ev.score(b)));
        assert!(worst < (1e-8f64).ln(), "{worst}");
    }

    #[test]
    fn a_blind_two_colluder_mean_names_both_and_costs_an_innocent_half_the_bits() {
        // Averaging two QIM marks puts the bits they differ on halfway between the lattices
        // (value 0) and keeps the others: an innocent must match every kept bit by chance.
        let mut s = Stream::from_seed([9; 32]);
        let (a, b) = (s.next_u64(), s.next_u64());
        let v: Vec<f64> = (0..PAYLOAD_BITS)
            .map(|i| match (bit(a, i), bit(b, i)) {
                (true, true) => 1.0,
                (false, false) => -1.0,
                _ => 0.0,
            })
            .collect();
        let agree = v.iter().filter(|x| **x != 0.0).count() as f64;
        let ev = Evidence::Uncoded(v);
        let lp = ev.innocent_table().ln_p(ev.score(a));
        assert!((lp - (-agree * std::f64::consts::LN_2)).abs() < 0.05 * agree, "{lp} vs 2^-{agree}");
        assert_eq!(ev.score(a), ev.score(b));
    }

    #[test]
    fn unmarked_bounds_are_valid_for_uniform_offsets() {
        let mut s = Stream::from_seed([3; 32]);
        let mut hits = 0;
        let trials = 20_000;
        let payload = 0x0123_4567_89ab_cdef;
        let mut worst: f64 = 0.0;
        for _ in 0..trials {
            let v: Vec<f64> =
                (0..PAYLOAD_BITS).map(|_| 2.0 * ((s.next_u64() >> 11) as f64 / (1u64 << 53) as f64) - 1.0).collect();
            let lp = Evidence::Uncoded(v).ln_p_unmarked(payload);
            worst = worst.min(lp);
            if lp < (1e-2f64).ln() {
                hits += 1;
            }
        }
        assert!((hits as f64) < 0.01 * trials as f64 * 1.5, "{hits} of {trials} below 1 %");
        assert!(worst > (1e-5f64).ln(), "{worst}");
    }
}
