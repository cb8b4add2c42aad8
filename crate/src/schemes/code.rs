//! The channel code of the robust scheme's informed layer: the 64-bit payload is sent as a
//! rate-1/3 convolutional codeword (constraint length 7, zero tail) and read back by soft Viterbi
//! decoding, which corrects the scattered weak bits that spread spectrum alone leaves at low SNR
//! (about 5 dB of coding gain at the same distortion, so smaller meshes and harder attacks still
//! read exactly).

use crate::schemes::payload::{bit, PAYLOAD_BITS};

/// Generator polynomials (octal 133, 145, 175): the rate-1/3, K = 7 code of largest free distance (15).
const GENERATORS: [u32; 3] = [0o133, 0o145, 0o175];
/// Memory of the encoder (constraint length − 1): the zero tail's length.
pub(crate) const MEMORY: usize = 6;
/// Encoder states.
pub(crate) const STATES: usize = 1 << MEMORY;

/// Coded bits per payload: (64 + 6 tail) × 3.
pub const CODED_BITS: usize = (PAYLOAD_BITS + MEMORY) * GENERATORS.len();

/// The codeword of `payload`: `CODED_BITS` bits, in send order.
pub fn encode(payload: u64) -> Vec<bool> {
    let mut out = Vec::with_capacity(CODED_BITS);
    let mut state = 0usize;
    for t in 0..PAYLOAD_BITS + MEMORY {
        let u = t < PAYLOAD_BITS && bit(payload, t);
        let (next, outputs) = step(state, u);
        out.extend_from_slice(&outputs);
        state = next;
    }
    out
}

/// One encoder step from `state` with input `u`: the next state and the three output bits. The
/// register holds the newest input in its top bit.
pub(crate) fn step(state: usize, u: bool) -> (usize, [bool; 3]) {
    let reg = ((u as usize) << MEMORY) | state;
    let outputs = GENERATORS.map(|g| (reg as u32 & g).count_ones() % 2 == 1);
    (reg >> 1, outputs)
}

/// The payload whose codeword has the largest correlation `Σ ±soft[j]` with the soft values
/// (positive reads 1, 0 for an erased coded bit), and that correlation. Ties go to the lower
/// state and then to input 0, so every platform decodes alike.
pub fn decode(soft: &[f64]) -> (u64, f64) {
    assert_eq!(soft.len(), CODED_BITS, "soft values must cover the codeword");
    let steps = PAYLOAD_BITS + MEMORY;
    let mut metric = vec![f64::NEG_INFINITY; STATES];
    metric[0] = 0.0;
    // For each step and state reached: the state it came from (its input is that state's top bit).
    let mut from = vec![[0u8; STATES]; steps];
    for t in 0..steps {
        let mut next_metric = vec![f64::NEG_INFINITY; STATES];
        let inputs: &[bool] = if t < PAYLOAD_BITS { &[false, true] } else { &[false] };
        for (s, &here) in metric.iter().enumerate() {
            if here == f64::NEG_INFINITY {
                continue;
            }
            for &u in inputs {
                let (n, outputs) = step(s, u);
                let branch: f64 =
                    outputs.iter().zip(&soft[3 * t..3 * t + 3]).map(|(&o, &x)| if o { x } else { -x }).sum();
                let m = here + branch;
                if m > next_metric[n] {
                    next_metric[n] = m;
                    from[t][n] = s as u8;
                }
            }
        }
        metric = next_metric;
    }
    let mut state = 0usize;
    let mut payload = 0u64;
    for t in (0..steps).rev() {
        let input = (state >> (MEMORY - 1)) & 1 == 1;
        if t < PAYLOAD_BITS && input {
            payload |= 1u64 << (63 - t);
        }
        state = from[t][state] as usize;
    }
    (payload, metric[0])
}

/// Correlation `Σ ±soft[j]` of the codeword of `payload` with the soft values.
pub fn correlation(payload: u64, soft: &[f64]) -> f64 {
    encode(payload).iter().zip(soft).map(|(&c, &x)| if c { x } else { -x }).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn as_soft(code: &[bool]) -> Vec<f64> {
        code.iter().map(|&c| if c { 1.0 } else { -1.0 }).collect()
    }

    #[test]
    fn clean_codewords_decode_to_their_payload() {
        for p in [0u64, u64::MAX, 0x0123_4567_89ab_cdef, 0x8000_0000_0000_0001] {
            let c = encode(p);
            assert_eq!(c.len(), CODED_BITS);
            let (d, m) = decode(&as_soft(&c));
            assert_eq!(d, p);
            assert_eq!(m, CODED_BITS as f64);
            assert_eq!(correlation(p, &as_soft(&c)), m);
        }
    }

    #[test]
    fn corrects_errors_and_erasures() {
        let p = 0xdead_beef_cafe_f00d;
        let mut soft = as_soft(&encode(p));
        // Seven flipped bits spread out (the free distance is 15) and a run of erasures.
        for j in [3, 40, 77, 101, 140, 170, 200] {
            soft[j] = -soft[j];
        }
        for x in &mut soft[20..29] {
            *x = 0.0;
        }
        assert_eq!(decode(&soft).0, p);
    }

    #[test]
    fn decoding_maximises_the_correlation() {
        // Noisy soft values: the decoded payload's correlation equals the Viterbi metric and is at
        // least the true payload's.
        let p = 0x5555_0000_ffff_1234;
        let mut s = 12345u64;
        let soft: Vec<f64> = as_soft(&encode(p))
            .iter()
            .map(|x| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                x * 0.3 + ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0
            })
            .collect();
        let (d, m) = decode(&soft);
        assert!((correlation(d, &soft) - m).abs() < 1e-9);
        assert!(m >= correlation(p, &soft) - 1e-9);
    }
}
