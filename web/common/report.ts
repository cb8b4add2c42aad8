// The verification report a user attaches to a takedown request, one builder for the command line
// (`meshmark extract --report`) and the browser app (Download the report): SHA-256 of every file
// checked, the parameters (never the passphrase), the full result, the verdict in words and a
// timestamp, as JSON or as a self-contained HTML page with the JSON inside.

import type { ExtractReport, TraceReport } from '../lib/index.js';
import { traceRows } from './tracing.js';

/** A file as the report identifies it. */
export interface HashedFile {
  name: string;
  bytes: number;
  /** Lower-case hex SHA-256, or a note when the browser offers no crypto.subtle. */
  sha256: string;
}

/** The verdict in words: a headline and a sentence or two of detail. */
export interface Verdict {
  found: boolean;
  headline: string;
  detail: string;
}

/** The extraction result as the report records it: the core's report, plus a recipients trace. */
export type CheckResult = ExtractReport & { trace?: TraceReport };

/** Everything the report says. */
export interface VerificationReport {
  /** Which front wrote it: "meshmark command line" or "meshmark browser app". */
  tool: string;
  coreVersion: string;
  createdAt: string;
  files: {
    suspect: HashedFile;
    original?: HashedFile;
    /** External buffers of a `.gltf` suspect or original. */
    buffers?: HashedFile[];
    /** The recipients list traced (CSV or batch manifest). */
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

/** SHA-256 of `bytes` as hex (WebCrypto: Node and browsers; a page has it on https and localhost only). */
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
  tool: string;
  files: VerificationReport['files'];
  expectedMessage?: string;
  coreVersion: string;
  verdict: Verdict;
  result: CheckResult;
  now?: Date;
}): VerificationReport {
  return {
    tool: input.tool,
    coreVersion: input.coreVersion,
    createdAt: (input.now ?? new Date()).toISOString(),
    files: input.files,
    parameters: {
      evidence: input.result.evidence,
      scheme: input.result.scheme,
      ...(input.expectedMessage !== undefined ? { expectedMessage: input.expectedMessage } : {}),
      passphrase: 'given, not recorded',
    },
    verdict: input.verdict,
    result: input.result,
  };
}

/** "suspect.obj" -> "suspect.verification.json" (or ".html"). */
export function reportName(suspect: string, format: 'json' | 'html' = 'json'): string {
  const dot = suspect.lastIndexOf('.');
  return `${dot > 0 ? suspect.slice(0, dot) : suspect}.verification.${format}`;
}

/** The report as a file's text: indented JSON, or the HTML page. */
export function reportText(report: VerificationReport, format: 'json' | 'html'): string {
  return format === 'html' ? reportHtml(report) : `${JSON.stringify(report, null, 2)}\n`;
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
    rows.push([role, `${f.name} (${f.bytes} bytes)`], [`${role} SHA-256`, f.sha256]);
  };
  file('Suspect', report.files.suspect);
  if (report.files.original) file('Original', report.files.original);
  for (const b of report.files.buffers ?? []) file('Buffer', b);
  if (report.files.recipients) file('Recipients list', report.files.recipients);
  rows.push(
    ['Checked', report.createdAt],
    ['Read', r.evidence === 'informed' ? 'against the original (informed)' : 'blind'],
    ...(r.part === undefined ? [] : [['Found in part', r.part] as [string, string]]),
    ...(r.copies ?? []).map(
      (c) =>
        [
          'Also found in',
          `${c.part}: payload ${c.payload}${c.message === null ? '' : ` (“${c.message}”)`}, p-value ${c.pValue}`,
        ] as [string, string],
    ),
    ['Scheme', r.scheme],
    ['Payload read', r.message === null ? r.payload : `${r.payload} (“${r.message}”)`],
    ['Chance that an unmarked model scores this well (p-value)', String(r.pValue)],
  );
  if (r.bitErrors !== undefined)
    rows.push(['Bit errors against the message', `${r.bitErrors} of 64`]);
  if (r.messageFound !== undefined) {
    rows.push([
      'Mark of the expected message',
      `${r.messageFound ? 'present' : 'not shown'} (p-value ${r.messagePValue})`,
    ]);
  }
  const t = r.trace;
  if (t !== undefined) {
    rows.push(
      ['Recipients traced', `${t.recipients} (${t.evidence} evidence)`],
      ['Named', t.named.length === 0 ? 'nobody' : t.named.join(', ')],
      ['Bound on naming any innocent on the list', String(t.falseAccusationBound)],
    );
    for (const w of t.warnings) rows.push(['Warning', w]);
  }
  rows.push(['meshmark core', report.coreVersion]);
  const table = rows
    .map(([k, v]) => `<tr><th scope="row">${escapeHtml(k)}</th><td>${escapeHtml(v)}</td></tr>`)
    .join('\n');
  const cells = (tag: string, row: string[]): string =>
    `<tr>${row.map((c) => `<${tag}>${escapeHtml(c)}</${tag}>`).join('')}</tr>`;
  const traced =
    t === undefined
      ? ''
      : `<h2>Every recipient, most certain first</h2>
<p>p-value: a bound on the chance that this recipient, if innocent, scores this high; over the list: that times the ${t.recipients} recipients. Named when it is at most ${escapeHtml(String(t.falseAccusationBound))}.</p>
<table class="trace">
${cells('th', ['Recipient', 'Score', 'p-value', 'Over the list', 'Verdict'])}
${traceRows(t)
  .map((row) => cells('td', row))
  .join('\n')}
</table>
`;
  const colour = report.verdict.found ? '#1f8a4c' : '#b3261e';
  return `<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>meshmark verification: ${escapeHtml(report.files.suspect.name)}</title>
<style>body{font-family:system-ui,sans-serif;max-width:48rem;margin:2rem auto;padding:0 1rem;line-height:1.45}
th{text-align:left;font-weight:500;padding:.2rem 1rem .2rem 0;vertical-align:top}td{overflow-wrap:anywhere}
.verdict{border-left:4px solid ${colour};padding-left:.8rem}.trace td,.trace th{padding:.1rem .8rem .1rem 0;text-align:left}pre{white-space:pre-wrap;font-size:.8rem}</style></head>
<body><h1>meshmark verification report</h1>
<div class="verdict"><p><strong>${escapeHtml(report.verdict.headline)}</strong></p><p>${escapeHtml(report.verdict.detail)}</p></div>
<table>
${table}
</table>
${traced}<h2>Machine-readable record</h2><pre>${escapeHtml(JSON.stringify(report, null, 2))}</pre>
</body></html>
`;
}
