// The verification report a user attaches to a takedown request: SHA-256 hashes of the files
// checked, the parameters, the core's full result, the verdict in words and a timestamp, as JSON
// or as a self-contained HTML page. The passphrase itself is never written into it.

import type { ExtractReport } from '../lib/index.js';
import type { Verdict } from './words.js';

/** A file as the report identifies it. */
export interface HashedFile {
  name: string;
  bytes: number;
  /** Lower-case hex SHA-256, or a note when the browser offers no crypto.subtle. */
  sha256: string;
}

/** Everything the report says. */
export interface VerificationReport {
  tool: string;
  coreVersion: string;
  createdAt: string;
  files: { suspect: HashedFile; original?: HashedFile };
  parameters: {
    evidence: ExtractReport['evidence'];
    scheme: string;
    expectedMessage?: string;
    passphrase: string;
  };
  verdict: Verdict;
  result: ExtractReport;
}

/** SHA-256 of `bytes` as hex; crypto.subtle exists on https and localhost pages only. */
export async function sha256(bytes: Uint8Array): Promise<string> {
  if (globalThis.crypto?.subtle === undefined) {
    return 'unavailable: the page is not served from a secure origin';
  }
  const digest = await crypto.subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>);
  return [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('');
}

/** Identifies a file for the report. */
export async function hashedFile(name: string, bytes: Uint8Array): Promise<HashedFile> {
  return { name, bytes: bytes.byteLength, sha256: await sha256(bytes) };
}

/** Assembles the report; `now` is injectable so the output is testable. */
export function verificationReport(input: {
  suspect: HashedFile;
  original?: HashedFile;
  expectedMessage?: string;
  coreVersion: string;
  verdict: Verdict;
  result: ExtractReport;
  now?: Date;
}): VerificationReport {
  return {
    tool: 'meshmark browser app',
    coreVersion: input.coreVersion,
    createdAt: (input.now ?? new Date()).toISOString(),
    files: { suspect: input.suspect, ...(input.original ? { original: input.original } : {}) },
    parameters: {
      evidence: input.result.evidence,
      scheme: input.result.scheme,
      ...(input.expectedMessage ? { expectedMessage: input.expectedMessage } : {}),
      passphrase: 'given, not recorded',
    },
    verdict: input.verdict,
    result: input.result,
  };
}

/** "suspect.obj" -> "suspect.verification.json" (or ".html"). */
export function reportName(suspect: string, ext: 'json' | 'html' = 'json'): string {
  const dot = suspect.lastIndexOf('.');
  return `${dot > 0 ? suspect.slice(0, dot) : suspect}.verification.${ext}`;
}

function escapeHtml(text: string): string {
  return text.replace(
    /[&<>"']/g,
    (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c] ?? c,
  );
}

/**
 * The same report as a self-contained HTML page for people (no scripts, no external resources),
 * with the JSON embedded verbatim at the end so a machine can still read it.
 */
export function reportHtml(report: VerificationReport): string {
  const rows = (pairs: [string, string][]): string =>
    pairs
      .map(([k, v]) => `<tr><th scope="row">${escapeHtml(k)}</th><td>${escapeHtml(v)}</td></tr>`)
      .join('');
  const file = (role: string, f: HashedFile): [string, string][] => [
    [`${role} file`, `${f.name} (${f.bytes.toLocaleString('en')} bytes)`],
    [`${role} SHA-256`, f.sha256],
  ];
  const r = report.result;
  const table = rows([
    ...file('Suspect', report.files.suspect),
    ...(report.files.original ? file('Original', report.files.original) : []),
    ['Checked', report.createdAt],
    ['Read', r.evidence === 'informed' ? 'against the original (informed)' : 'blind'],
    ['Scheme', r.scheme],
    ['Message read', r.message ?? `payload ${r.payload}`],
    ...(r.bitErrors !== undefined
      ? ([['Bit errors', `${r.bitErrors} of 64`]] as [string, string][])
      : []),
    ['Chance that an unmarked model scores this well (p-value)', String(r.pValue)],
    ['meshmark core', report.coreVersion],
  ]);
  return `<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>meshmark verification: ${escapeHtml(report.files.suspect.name)}</title>
<style>body{font-family:system-ui,sans-serif;max-width:48rem;margin:2rem auto;padding:0 1rem;line-height:1.45}
th{text-align:left;font-weight:500;opacity:.75;padding:.2rem 1rem .2rem 0;vertical-align:top}td{font-variant-numeric:tabular-nums;overflow-wrap:anywhere}
.verdict{border-left:4px solid ${report.verdict.found ? '#1f8a4c' : '#b3261e'};padding-left:.8rem}pre{white-space:pre-wrap;font-size:.8rem;opacity:.8}</style></head>
<body><h1>meshmark verification report</h1>
<div class="verdict"><p><strong>${escapeHtml(report.verdict.headline)}</strong></p><p>${escapeHtml(report.verdict.detail)}</p></div>
<table>${table}</table>
<h2>Machine-readable record</h2><pre>${escapeHtml(JSON.stringify(report, null, 2))}</pre>
</body></html>
`;
}
