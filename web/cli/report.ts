// The verification report `meshmark extract --report` writes: SHA-256 of every file checked, the
// parameters (never the passphrase), the full result, the verdict in words and a timestamp, as
// JSON or a self-contained HTML page. Same JSON shape as the browser app's report (web/app/
// verify-report.ts), which Node cannot import from dist; the CLI adds buffers and recipients.

import { createHash } from 'node:crypto';
import type { ExtractReport } from '../lib/index.js';
import type { RecipientMatch } from '../lib/recipients.js';
import { probability } from '../common/numbers.js';

/** A file as the report identifies it. */
export interface HashedFile {
  name: string;
  bytes: number;
  /** Lower-case hex SHA-256 of the file's bytes. */
  sha256: string;
}

/** The verdict in words: a headline and a sentence or two of detail. */
export interface Verdict {
  found: boolean;
  headline: string;
  detail: string;
}

/** The extraction result as the CLI's JSON gives it: the core's report plus the match. */
export type CheckResult = ExtractReport & Partial<RecipientMatch>;

/** Everything the report says. */
export interface VerificationReport {
  tool: string;
  coreVersion: string;
  createdAt: string;
  files: {
    suspect: HashedFile;
    original?: HashedFile;
    /** External buffers of a `.gltf` suspect or original. */
    buffers?: HashedFile[];
    /** The recipients list compared against. */
    recipients?: HashedFile;
  };
  parameters: {
    evidence: ExtractReport['evidence'];
    scheme: string;
    expectedMessage?: string;
    passphrase: string;
  };
  verdict: Verdict;
  result: CheckResult;
}

/** Identifies a file for the report. */
export function hashedFile(name: string, bytes: Uint8Array): HashedFile {
  return { name, bytes: bytes.byteLength, sha256: sha256(bytes) };
}

/** Lower-case hex SHA-256. */
export function sha256(bytes: Uint8Array): string {
  return createHash('sha256').update(bytes).digest('hex');
}

/** The verdict of an extraction (and, given recipients, of the match) in plain words. */
export function verdict(result: CheckResult): Verdict {
  const against = result.evidence === 'informed' ? ', compared against the original' : '';
  const chance = `An unmarked model would look this marked with a chance of ${probability(result.pValue)}.`;
  if (!result.detected) {
    const closest =
      result.closestRecipient === undefined || result.closestRecipient === null
        ? ''
        : ` The payload read is no recipient's: the closest, ${result.closestRecipient}, differs in ${result.recipientBitErrors} of 64 bits.`;
    return {
      found: false,
      headline: 'No mark made with this passphrase was found.',
      detail: `The model reads like an unmarked one${against}. ${chance}${closest}`,
    };
  }
  const what =
    result.message !== null ? `the message “${result.message}”` : `the payload ${result.payload}`;
  const base = `The mark was made with this passphrase${against} and carries ${what}. ${chance}`;
  if (result.recipientCount === undefined) {
    return { found: true, headline: `Marked: this model carries ${what}.`, detail: base };
  }
  const of = `${result.recipientCount} recipient${result.recipientCount === 1 ? '' : 's'}`;
  const near =
    `a payload unrelated to all ${of} would come this close to one of them with a chance of ` +
    `${probability(result.recipientPValue ?? 1)}`;
  const next =
    result.runnerUp === null || result.runnerUp === undefined
      ? ''
      : ` The next closest, ${result.runnerUp}, differs in ${result.runnerUpBitErrors} bits.`;
  if (result.recipient !== null && result.recipient !== undefined) {
    return {
      found: true,
      headline: `Marked: this is the copy made for ${result.recipient}.`,
      detail:
        `${base} It differs from ${result.recipient}'s payload in ${result.recipientBitErrors} of ` +
        `64 bits; ${near}.${next}`,
    };
  }
  return {
    found: true,
    headline: `Marked, but not conclusively as any of the ${of}' copies.`,
    detail:
      `${base} The closest recipient, ${result.closestRecipient ?? 'none'}, differs in ` +
      `${result.recipientBitErrors} of 64 bits; ${near}.${next}`,
  };
}

/** Assembles the report; `now` is injectable so the output is testable. */
export function verificationReport(input: {
  files: VerificationReport['files'];
  expectedMessage?: string;
  coreVersion: string;
  result: CheckResult;
  now?: Date;
}): VerificationReport {
  return {
    tool: 'meshmark command line',
    coreVersion: input.coreVersion,
    createdAt: (input.now ?? new Date()).toISOString(),
    files: input.files,
    parameters: {
      evidence: input.result.evidence,
      scheme: input.result.scheme,
      ...(input.expectedMessage !== undefined ? { expectedMessage: input.expectedMessage } : {}),
      passphrase: 'given, not recorded',
    },
    verdict: verdict(input.result),
    result: input.result,
  };
}

function escapeHtml(text: string): string {
  const entities: Record<string, string> = {
    '&': '&amp;',
    '<': '&lt;',
    '>': '&gt;',
    '"': '&quot;',
    "'": '&#39;',
  };
  return text.replace(/[&<>"']/g, (c) => entities[c] ?? c);
}

/**
 * The report as an HTML page for people: no scripts, no external resources, and the JSON
 * verbatim at the end so a machine can still read it.
 */
export function reportHtml(report: VerificationReport): string {
  const r = report.result;
  const rows: [string, string][] = [];
  const file = (role: string, f: HashedFile): void => {
    rows.push([`${role}`, `${f.name} (${f.bytes} bytes)`], [`${role} SHA-256`, f.sha256]);
  };
  file('Suspect', report.files.suspect);
  if (report.files.original) file('Original', report.files.original);
  for (const b of report.files.buffers ?? []) file('Buffer', b);
  if (report.files.recipients) file('Recipients list', report.files.recipients);
  rows.push(
    ['Checked', report.createdAt],
    ['Read', r.evidence === 'informed' ? 'against the original (informed)' : 'blind'],
    ['Scheme', r.scheme],
    ['Payload read', r.message === null ? r.payload : `${r.payload} (“${r.message}”)`],
    ['Chance that an unmarked model scores this well (p-value)', String(r.pValue)],
  );
  if (r.bitErrors !== undefined)
    rows.push(['Bit errors against the message', `${r.bitErrors} of 64`]);
  if (r.recipientCount !== undefined) {
    rows.push(
      ['Recipient', r.recipient ?? 'none conclusively'],
      [
        'Closest recipient',
        `${r.closestRecipient ?? 'none'} (${r.recipientBitErrors} of 64 bits differ)`,
      ],
      ['Chance of coming this close to one of the recipients', String(r.recipientPValue)],
    );
  }
  rows.push(['meshmark core', report.coreVersion]);
  const table = rows
    .map(([k, v]) => `<tr><th scope="row">${escapeHtml(k)}</th><td>${escapeHtml(v)}</td></tr>`)
    .join('\n');
  const colour = report.verdict.found ? '#1f8a4c' : '#b3261e';
  return `<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>meshmark verification: ${escapeHtml(report.files.suspect.name)}</title>
<style>body{font-family:system-ui,sans-serif;max-width:48rem;margin:2rem auto;padding:0 1rem;line-height:1.45}
th{text-align:left;font-weight:500;padding:.2rem 1rem .2rem 0;vertical-align:top}td{overflow-wrap:anywhere}
.verdict{border-left:4px solid ${colour};padding-left:.8rem}pre{white-space:pre-wrap;font-size:.8rem}</style></head>
<body><h1>meshmark verification report</h1>
<div class="verdict"><p><strong>${escapeHtml(report.verdict.headline)}</strong></p><p>${escapeHtml(report.verdict.detail)}</p></div>
<table>
${table}
</table>
<h2>Machine-readable record</h2><pre>${escapeHtml(JSON.stringify(report, null, 2))}</pre>
</body></html>
`;
}
