//! The 64-bit payload: parsing a message ("hex:" + 16 digits, or up to 8 UTF-8 bytes of text),
//! turning it back into text, and the statistics behind a verdict (vote tallies, p-values).

use crate::error::{MeshmarkError, Result};

/// Payload length in bits.
pub const PAYLOAD_BITS: usize = 64;

/// A verdict is "detected" when the chance that an unmarked mesh or a wrong key scores as high
/// is below this.
pub const DETECTION_P: f64 = 1e-6;

/// Parses a message: `hex:` followed by exactly 16 hex digits, or text of at most 8 UTF-8 bytes
/// (packed big-endian, zero-padded).
pub fn parse_message(msg: &str) -> Result<u64> {
    if let Some(hex) = msg.strip_prefix("hex:") {
        if hex.len() != 16 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(MeshmarkError::InvalidArgument(format!(
                "message 'hex:{hex}' must be 'hex:' followed by exactly 16 hex digits"
            )));
        }
        return u64::from_str_radix(hex, 16).map_err(|e| MeshmarkError::InvalidArgument(e.to_string()));
    }
    let b = msg.as_bytes();
    if b.is_empty() {
        return Err(MeshmarkError::InvalidArgument("the message is empty".into()));
    }
    if b.len() > 8 {
        return Err(MeshmarkError::InvalidArgument(format!(
            "the message '{msg}' is {} bytes; at most 8 UTF-8 bytes fit in 64 bits (or use hex: and 16 hex digits)",
            b.len()
        )));
    }
    let mut buf = [0u8; 8];
    buf[..b.len()].copy_from_slice(b);
    Ok(u64::from_be_bytes(buf))
}

/// The payload as 16 lowercase hex digits.
pub fn payload_hex(p: u64) -> String {
    format!("{p:016x}")
}

/// The payload as text, when it is printable UTF-8 padded with zero bytes; otherwise `None`.
pub fn payload_text(p: u64) -> Option<String> {
    let bytes = p.to_be_bytes();
    let len = bytes.iter().rposition(|&b| b != 0).map(|i| i + 1)?;
    if bytes[..len].contains(&0) {
        return None;
    }
    let s = std::str::from_utf8(&bytes[..len]).ok()?;
    if s.chars().any(|c| c.is_control()) {
        return None;
    }
    Some(s.to_string())
}

/// Bit `i` (0 = most significant) of a payload.
pub fn bit(p: u64, i: usize) -> bool {
    (p >> (63 - i)) & 1 == 1
}

/// Builds a payload from bits (index 0 = most significant).
pub fn from_bits(bits: &[bool]) -> u64 {
    bits.iter().take(64).enumerate().fold(0u64, |acc, (i, &b)| acc | ((b as u64) << (63 - i)))
}

/// `ln(n choose k)`.
pub fn ln_choose(n: u64, k: u64) -> f64 {
    ln_factorial(n) - ln_factorial(k) - ln_factorial(n - k)
}

fn ln_factorial(n: u64) -> f64 {
    // Exact sum for small n, Stirling with two correction terms beyond (error < 1e-12).
    if n < 64 {
        (2..=n).map(|i| (i as f64).ln()).sum()
    } else {
        let x = n as f64;
        x * x.ln() - x + 0.5 * (std::f64::consts::TAU * x).ln() + 1.0 / (12.0 * x) - 1.0 / (360.0 * x.powi(3))
    }
}

/// `P(Binomial(n, 1/2) >= k)`, computed in log space so tiny tails do not vanish.
pub fn binomial_tail_half(n: u64, k: u64) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if k > n {
        return 0.0;
    }
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    let terms: Vec<f64> = (k..=n).map(|i| ln_choose(n, i) + ln_half_n).collect();
    log_sum_exp(&terms).exp().min(1.0)
}

/// `ln(sum(exp(x)))` without overflow.
pub fn log_sum_exp(xs: &[f64]) -> f64 {
    let m = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + xs.iter().map(|x| (x - m).exp()).sum::<f64>().ln()
}

/// Upper-tail probability of the standard normal, `P(Z >= z)`, accurate far into the tail.
pub fn normal_tail(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Complementary error function (Numerical Recipes' Chebyshev fit, relative error < 1.2e-7).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Hard-vote tallies for each payload bit: `(ones, zeros)`.
#[derive(Debug, Clone)]
pub struct Tally {
    /// Votes per bit: (ones, zeros).
    pub votes: Vec<(u32, u32)>,
}

impl Tally {
    /// An empty tally over `bits` bits.
    pub fn new(bits: usize) -> Tally {
        Tally { votes: vec![(0, 0); bits] }
    }

    /// Adds one vote.
    pub fn add(&mut self, bit: usize, value: bool) {
        if value {
            self.votes[bit].0 += 1;
        } else {
            self.votes[bit].1 += 1;
        }
    }

    /// The majority value of each bit (ties and empty bits read 0) and the number of bits with no vote.
    pub fn decide(&self) -> (Vec<bool>, usize) {
        let bits = self.votes.iter().map(|&(o, z)| o > z).collect();
        let empty = self.votes.iter().filter(|&&(o, z)| o + z == 0).count();
        (bits, empty)
    }

    /// Total votes cast.
    pub fn total(&self) -> u64 {
        self.votes.iter().map(|&(o, z)| (o + z) as u64).sum()
    }

    /// Sum over bits of the majority's votes.
    pub fn agreement(&self) -> u64 {
        self.votes.iter().map(|&(o, z)| o.max(z) as u64).sum()
    }

    /// Probability that independent fair coin votes (an unmarked mesh, or a wrong key, which
    /// whitens every vote) reach at least this tally's agreement. Exact (a convolution of each
    /// bit's majority-count distribution) up to [`EXACT_VOTES`] votes; beyond, Hoeffding's bound,
    /// which can only overstate the p-value.
    pub fn p_value(&self) -> f64 {
        let observed = self.agreement();
        let total = self.total();
        if total == 0 {
            return 1.0;
        }
        if total > EXACT_VOTES {
            // Each bit's majority count lies in [n/2, n]: a range of n/2.
            let mean: f64 = self.votes.iter().map(|&(o, z)| majority_mean((o + z) as u64)).sum();
            let t = observed as f64 - mean;
            if t <= 0.0 {
                return 1.0;
            }
            let ranges: f64 = self.votes.iter().map(|&(o, z)| ((o + z) as f64 / 2.0).powi(2)).sum();
            return (-2.0 * t * t / ranges).exp();
        }
        let mut dist: Vec<f64> = vec![1.0];
        for &(o, z) in &self.votes {
            let n = (o + z) as u64;
            if n == 0 {
                continue;
            }
            let pm = majority_pmf(n);
            let lo = n.div_ceil(2) as usize;
            let mut next = vec![0.0; dist.len() + n as usize];
            for (s, &ps) in dist.iter().enumerate() {
                if ps == 0.0 {
                    continue;
                }
                for (i, &q) in pm.iter().enumerate() {
                    next[s + lo + i] += ps * q;
                }
            }
            dist = next;
        }
        let observed = observed as usize;
        if observed >= dist.len() {
            return 0.0;
        }
        dist[observed..].iter().sum::<f64>().min(1.0)
    }
}

/// Votes up to which [`Tally::p_value`] is computed exactly.
pub const EXACT_VOTES: u64 = 6000;

/// `P(max(B, n − B) = m)` for `B ~ Binomial(n, 1/2)`, `m = ceil(n/2) ..= n`.
fn majority_pmf(n: u64) -> Vec<f64> {
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    (n.div_ceil(2)..=n)
        .map(|m| {
            let ways = if 2 * m == n { ln_choose(n, m) } else { ln_choose(n, m) + std::f64::consts::LN_2 };
            (ways + ln_half_n).exp()
        })
        .collect()
}

fn majority_mean(n: u64) -> f64 {
    majority_pmf(n).iter().enumerate().map(|(i, &p)| (n.div_ceil(2) as usize + i) as f64 * p).sum()
}

/// `ln` of an upper bound on the chance that `offsets`, each uniform on [0, 1] and independent
/// (a dithered quantizer's distances to its nearer lattice, in quarter steps, on an unmarked mesh
/// or under a wrong key), sum to as little as they do: by Chernoff,
/// `P(Σ offsets ≤ s) ≤ min_θ e^{θs} ((1 − e^{−θ})/θ)^n`.
pub fn uniform_offsets_ln_p(offsets: &[f64]) -> f64 {
    let s: f64 = offsets.iter().sum();
    let n = offsets.len() as f64;
    if s >= n / 2.0 {
        return 0.0;
    }
    let f = |theta: f64| theta * s + n * ((1.0 - (-theta).exp()) / theta).ln();
    // f is convex in θ; golden-section search on a wide bracket.
    let (mut la, mut lb) = (1e-6f64.ln(), 1e6f64.ln());
    for _ in 0..200 {
        let m1 = la + (lb - la) * 0.382;
        let m2 = la + (lb - la) * 0.618;
        if f(m1.exp()) < f(m2.exp()) {
            lb = m2;
        } else {
            la = m1;
        }
    }
    f(0.5 * (la.exp() + lb.exp())).min(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip() {
        assert_eq!(parse_message("hex:0123456789abcdef").unwrap(), 0x0123456789abcdef);
        let p = parse_message("ACME#42").unwrap();
        assert_eq!(payload_text(p).as_deref(), Some("ACME#42"));
        assert_eq!(payload_hex(p).len(), 16);
        assert!(parse_message("123456789").is_err());
        assert!(parse_message("hex:12").is_err());
        assert!(parse_message("").is_err());
        assert_eq!(payload_text(0x0102030405060708), None);
        let bits: Vec<bool> = (0..64).map(|i| bit(p, i)).collect();
        assert_eq!(from_bits(&bits), p);
    }

    #[test]
    fn binomial_tails() {
        assert!((binomial_tail_half(64, 0) - 1.0).abs() < 1e-12);
        assert!((binomial_tail_half(64, 64) - 2f64.powi(-64)).abs() / 2f64.powi(-64) < 1e-9);
        assert!((binomial_tail_half(10, 8) - 56.0 / 1024.0).abs() < 1e-12);
        assert!((normal_tail(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_tail(3.0) - 0.0013498980).abs() < 1e-7);
    }

    #[test]
    fn tally_p_value_matches_enumeration() {
        // Two bits with 3 and 2 votes: enumerate all 32 outcomes.
        let mut t = Tally::new(2);
        t.add(0, true);
        t.add(0, true);
        t.add(0, false);
        t.add(1, true);
        t.add(1, true);
        let observed = t.agreement();
        let mut hits = 0;
        for mask in 0u32..32 {
            let ones0 = (mask & 7).count_ones();
            let ones1 = (mask >> 3).count_ones();
            let a = ones0.max(3 - ones0) + ones1.max(2 - ones1);
            if a as u64 >= observed {
                hits += 1;
            }
        }
        assert!((t.p_value() - hits as f64 / 32.0).abs() < 1e-12);
    }
}
