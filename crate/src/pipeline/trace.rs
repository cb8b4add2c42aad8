//! Tracing: which recipients of a list a read's evidence names. Every recipient is tested on
//! its own codeword (never by decoding first and comparing afterwards), and named only when its
//! bound, multiplied by the size of the list, is at most the false-accusation level: then the
//! chance that any innocent of the list is named is at most that level, whatever the file holds.

use super::{ExtractReport, SoftReport};
use crate::error::{MeshmarkError, Result};
use crate::schemes::key::Key;
use crate::schemes::payload;
use crate::schemes::trace::{recipient_payload, Evidence};
use serde::{Deserialize, Serialize};

/// The chance, over a whole list, of naming an innocent that tracing allows by default.
pub const FALSE_ACCUSATION: f64 = 1e-6;

/// One recipient of a list: an id and, for copies marked with a message of their own (older
/// batches, or a list that says so), that message.
#[derive(Debug, Clone, Deserialize)]
pub struct Recipient {
    /// The recipient's id (a buyer's name, an order number).
    pub id: String,
    /// The message their copy carries when it is not the one derived from the id
    /// ([`recipient_payload`]): `hex:` + 16 hex digits or up to 8 bytes of text.
    #[serde(default)]
    pub message: Option<String>,
}

/// What tracing found for one recipient.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RecipientResult {
    /// The recipient's id.
    pub id: String,
    /// Their payload, 16 lowercase hex digits.
    pub payload: String,
    /// Whether the payload is derived from the id under the key (collusion-safe) or a message of
    /// its own.
    pub derived: bool,
    /// The codeword's score against the evidence.
    pub score: f64,
    /// Bound on the chance that this recipient scores this high while innocent (derived
    /// payloads) or while the file holds no mark of theirs under this key (own messages).
    pub p_value: f64,
    /// `log10` of `pValue`, meaningful where it underflows.
    pub log10_p_value: f64,
    /// `pValue` times the number of recipients (at most 1): the bound over the whole list.
    pub list_p_value: f64,
    /// Whether the evidence names this recipient.
    pub named: bool,
    /// Why a recipient whose bound passed is not named, when that happens.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// What tracing a list found.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TraceReport {
    /// "informed" or "blind": the read the evidence came from.
    pub evidence: String,
    /// Recipients tested.
    pub recipients: usize,
    /// The false-accusation level: the chance that any innocent of the list is named is at most this.
    pub false_accusation_bound: f64,
    /// Ids of the recipients named, most certain first.
    pub named: Vec<String>,
    /// Every recipient, most certain first.
    pub results: Vec<RecipientResult>,
    /// What the user should know (e.g. that own messages are not collusion-safe).
    pub warnings: Vec<String>,
}

/// Tests every recipient of `recipients` against the soft evidence of `report` (read under
/// `key`), naming those whose list bound is at most `level` (`None`: [`FALSE_ACCUSATION`]).
pub fn trace(report: &ExtractReport, key: &str, recipients: &[Recipient], level: Option<f64>) -> Result<TraceReport> {
    trace_soft(report.soft.as_ref(), &report.scheme, &report.payload, key, recipients, level)
}

/// [`trace`] on the parts of a report it needs (as the wasm boundary receives them): the soft
/// evidence, if any, the scheme that read it and the payload it decoded (16 hex digits).
pub fn trace_soft(
    soft: Option<&SoftReport>,
    scheme: &str,
    payload: &str,
    key: &str,
    recipients: &[Recipient],
    level: Option<f64>,
) -> Result<TraceReport> {
    let soft = soft.ok_or_else(|| {
        MeshmarkError::InvalidArgument(format!(
            "the {scheme} scheme leaves no soft evidence to trace recipients with; use the robust scheme"
        ))
    })?;
    let decoded = u64::from_str_radix(payload, 16).unwrap_or(0);
    trace_chosen(&soft.readings()?, soft.structures.max(1), &soft.layer, decoded, key, recipients, level)
}

/// Tests every recipient against the evidence of one or more readings of a read (the blind
/// reader's chosen reading and its default one; `layer` names the read, `decoded` is the payload
/// it decoded): a derived recipient's bound is the smallest over the readings times their
/// number (a union bound, since each reading's bound holds on its own); own messages are tested
/// on the first reading.
pub fn trace_readings(
    readings: &[Evidence],
    layer: &str,
    decoded: u64,
    key: &str,
    recipients: &[Recipient],
    level: Option<f64>,
) -> Result<TraceReport> {
    trace_chosen(readings, 1, layer, decoded, key, recipients, level)
}

/// [`trace_readings`] for evidence a read chose among `structures` readings of the file (the
/// current and the legacy structure, see [`read_prepared`](super::read_prepared)): every
/// derived recipient's bound pays that factor as well, so the choice cannot name an innocent.
pub fn trace_chosen(
    readings: &[Evidence],
    structures: usize,
    layer: &str,
    decoded: u64,
    key: &str,
    recipients: &[Recipient],
    level: Option<f64>,
) -> Result<TraceReport> {
    let evidence = readings
        .first()
        .ok_or_else(|| MeshmarkError::InvalidArgument("no soft evidence to trace recipients with".into()))?;
    let level = level.unwrap_or(FALSE_ACCUSATION);
    if !(level > 0.0 && level < 1.0) {
        return Err(MeshmarkError::InvalidArgument(format!(
            "the false-accusation level must lie in (0, 1), got {level}"
        )));
    }
    if recipients.is_empty() {
        return Err(MeshmarkError::InvalidArgument("the recipients list is empty".into()));
    }
    let mut seen = std::collections::BTreeSet::new();
    for r in recipients {
        if r.id.is_empty() {
            return Err(MeshmarkError::InvalidArgument("a recipient has an empty id".into()));
        }
        if !seen.insert(r.id.as_str()) {
            return Err(MeshmarkError::InvalidArgument(format!("recipient '{}' is listed twice", r.id)));
        }
    }
    let key = Key::from_passphrase(key);
    let payloads: Vec<(u64, bool)> = recipients
        .iter()
        .map(|r| match r.message.as_deref().filter(|m| !m.is_empty()) {
            Some(m) => payload::parse_message(m).map(|p| (p, false)),
            None => Ok((recipient_payload(&key, &r.id), true)),
        })
        .collect::<Result<_>>()?;
    let n = recipients.len() as f64;
    let ln_level = level.ln();
    let tables: Vec<_> = readings.iter().map(|e| (e, e.innocent_table())).collect();
    let ln_readings = ((readings.len() * structures.max(1)) as f64).ln();
    let own: Vec<u64> = payloads.iter().filter(|p| !p.1).map(|p| p.0).collect();
    let mut results: Vec<RecipientResult> = recipients
        .iter()
        .zip(&payloads)
        .map(|(r, &(payload, derived))| {
            let (score, ln_p) = if derived {
                tables
                    .iter()
                    .map(|(e, t)| {
                        let score = e.score(payload);
                        (score, (t.ln_p(score) + ln_readings).min(0.0))
                    })
                    .fold((0.0, 0.0), |best, x| if x.1 < best.1 { x } else { best })
            } else {
                (evidence.score(payload), evidence.ln_p_unmarked(payload))
            };
            let ln_list = (ln_p + n.ln()).min(0.0);
            let passes = ln_list <= ln_level;
            let note = if passes && !derived { own_message_doubt(payload, decoded, &own) } else { None };
            RecipientResult {
                id: r.id.clone(),
                payload: payload::payload_hex(payload),
                derived,
                score,
                p_value: ln_p.exp().max(f64::MIN_POSITIVE),
                log10_p_value: ln_p / std::f64::consts::LN_10,
                list_p_value: ln_list.exp(),
                named: passes && note.is_none(),
                note,
            }
        })
        .collect();
    // Most certain first; ties (equal bounds) by id, so every front lists alike.
    results.sort_by(|a, b| a.log10_p_value.total_cmp(&b.log10_p_value).then_with(|| a.id.cmp(&b.id)));
    let mut warnings = Vec::new();
    if !own.is_empty() {
        warnings.push(format!(
            "{} of {} recipients carry a message of their own instead of one derived from their id: \
             copies combined by two or more buyers can blend such messages into another buyer's, so \
             those recipients are named only when the file reads exactly their message and no two \
             others' messages blend into it; mark new copies with derived ids",
            own.len(),
            recipients.len()
        ));
    }
    Ok(TraceReport {
        evidence: layer.to_string(),
        recipients: recipients.len(),
        false_accusation_bound: level,
        named: results.iter().filter(|r| r.named).map(|r| r.id.clone()).collect(),
        results,
        warnings,
    })
}

/// Why a recipient with a message of their own is not named although their bound passed: the
/// file must read exactly their message, and no two other own messages may blend into it (a
/// bit-wise mix of two copies keeps the bits they share, so it can equal a third message that
/// agrees with both wherever they agree).
fn own_message_doubt(payload: u64, decoded: u64, own: &[u64]) -> Option<String> {
    if decoded != payload {
        return Some(format!(
            "the file reads {} and not this recipient's own message exactly",
            payload::payload_hex(decoded)
        ));
    }
    for (i, &a) in own.iter().enumerate() {
        for &b in &own[i + 1..] {
            if a != payload && b != payload && (a ^ payload) & (b ^ payload) == 0 {
                return Some(format!(
                    "two other recipients' messages ({} and {}) blend into this one",
                    payload::payload_hex(a),
                    payload::payload_hex(b)
                ));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schemes::code::{self, CODED_BITS};

    fn ids(n: usize) -> Vec<Recipient> {
        (0..n).map(|i| Recipient { id: format!("buyer{i:04}"), message: None }).collect()
    }

    #[test]
    fn evidence_chosen_among_structures_pays_for_the_choice() {
        let key = Key::from_passphrase("shop");
        let list = ids(20);
        let leaker = recipient_payload(&key, "buyer0003");
        let w: Vec<f64> = code::encode(leaker).iter().map(|&b| if b { 0.02 } else { -0.02 }).collect();
        let one = trace_readings(&[Evidence::Coded(w.clone())], "informed", leaker, "shop", &list, None).unwrap();
        let two = trace_chosen(&[Evidence::Coded(w)], 2, "informed", leaker, "shop", &list, None).unwrap();
        assert_eq!(one.named, vec!["buyer0003".to_string()]);
        assert_eq!(two.named, one.named);
        for a in &one.results {
            let b = two.results.iter().find(|b| b.id == a.id).unwrap();
            if a.p_value < 0.5 {
                assert!((b.log10_p_value - a.log10_p_value - 2f64.log10()).abs() < 1e-9, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn a_clean_leak_names_its_recipient_and_nobody_else() {
        let key = Key::from_passphrase("shop");
        let list = ids(1000);
        let leaker = recipient_payload(&key, "buyer0123");
        let w: Vec<f64> = code::encode(leaker).iter().map(|&b| if b { 2.0 } else { -2.0 }).collect();
        let t = trace_readings(&[Evidence::Coded(w)], "informed", leaker, "shop", &list, None).unwrap();
        assert_eq!(t.named, vec!["buyer0123".to_string()]);
        assert_eq!(t.results[0].id, "buyer0123");
        assert!(t.results[1].list_p_value > 1e-3, "{:?}", t.results[1]);
    }

    #[test]
    fn no_evidence_names_nobody() {
        let t =
            trace_readings(&[Evidence::Coded(vec![0.0; CODED_BITS])], "informed", 0, "shop", &ids(50), None).unwrap();
        assert!(t.named.is_empty());
        assert!(t.results.iter().all(|r| r.list_p_value == 1.0));
    }

    #[test]
    fn own_messages_blended_by_two_buyers_do_not_frame_a_third() {
        // Messages a and b differ in two bits; c agrees with both where they agree, so the
        // bit-wise mix of a's and b's copies can read exactly c.
        let a = 0x6275_7965_7230_3031u64; // "buyer001"
        let b = a ^ 0b11;
        let c = a ^ 0b01;
        let list: Vec<Recipient> = [("a", a), ("b", b), ("c", c)]
            .iter()
            .map(|(id, p)| Recipient { id: id.to_string(), message: Some(format!("hex:{}", payload::payload_hex(*p))) })
            .collect();
        let w: Vec<f64> = code::encode(c).iter().map(|&x| if x { 3.0 } else { -3.0 }).collect();
        let t = trace_readings(&[Evidence::Coded(w)], "informed", c, "shop", &list, None).unwrap();
        let rc = t.results.iter().find(|r| r.id == "c").unwrap();
        assert!(!rc.named && rc.note.as_deref().unwrap().contains("blend"), "{rc:?}");
        assert!(!t.warnings.is_empty());
    }

    #[test]
    fn bad_lists_are_refused() {
        let ev = [Evidence::Coded(vec![0.0; CODED_BITS])];
        assert!(trace_readings(&ev, "informed", 0, "k", &[], None).is_err());
        let twice = vec![Recipient { id: "x".into(), message: None }, Recipient { id: "x".into(), message: None }];
        assert!(trace_readings(&ev, "informed", 0, "k", &twice, None).unwrap_err().to_string().contains("twice"));
        let bad = vec![Recipient { id: "x".into(), message: Some("much too long text".into()) }];
        assert!(trace_readings(&ev, "informed", 0, "k", &bad, None).is_err());
    }
}
