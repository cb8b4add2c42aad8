//! Recipients and tracing across the boundary: the payload a recipient's copy carries, and the
//! candidate tests of a recipients list against an extraction report's soft evidence.

use super::boundary::{js_err, json};
use crate::error::MeshmarkError;
use crate::pipeline::{self, Recipient, SoftReport};
use crate::schemes::key::Key;
use crate::schemes::payload::payload_hex;
use crate::schemes::trace::recipient_payload;
use serde::Deserialize;
use wasm_bindgen::prelude::*;

/// The payload of recipient `id` under the passphrase `key`, as the message to mark their copy
/// with: `hex:` + 16 hex digits.
#[wasm_bindgen(js_name = recipientMessage)]
pub fn recipient_message(key: &str, id: &str) -> String {
    format!("hex:{}", payload_hex(recipient_payload(&Key::from_passphrase(key), id)))
}

/// What tracing needs of an extraction report.
#[derive(Deserialize)]
struct ReportEvidence {
    payload: String,
    scheme: String,
    soft: Option<SoftReport>,
}

/// Tests every recipient of `recipients` (JSON `[{ "id", "message"? }]`) against the soft
/// evidence of `report` (the JSON an extraction returned, read under `key`); `level` is the
/// false-accusation bound (undefined: 1e-6). Returns the trace report as JSON.
#[wasm_bindgen(js_name = traceRecipients)]
pub fn trace_recipients(report: &str, key: &str, recipients: &str, level: Option<f64>) -> Result<String, JsError> {
    let bad = |what: &str, e: serde_json::Error| js_err(MeshmarkError::InvalidArgument(format!("{what}: {e}")));
    let r: ReportEvidence = serde_json::from_str(report).map_err(|e| bad("extraction report", e))?;
    let list: Vec<Recipient> = serde_json::from_str(recipients).map_err(|e| bad("recipients", e))?;
    let level = level.filter(|l| !l.is_nan());
    json(&pipeline::trace_soft(r.soft.as_ref(), &r.scheme, &r.payload, key, &list, level).map_err(js_err)?)
}
