// `meshmark extract`: read SUSPECT (and --original), look for the mark in the wasm core, trace a
// recipients list (--recipients, a CSV or a batch manifest: who leaked the copy, by the core's
// candidate tests), write a verification report (--report), then print a verdict in plain words or
// (with --json) one JSON line with the report, its `trace` and the time taken.

import { basename, dirname, join } from 'node:path';
import { probability, seconds } from '../common/numbers.js';
import { hashedFile, reportText, verificationReport, type CheckResult } from '../common/report.js';
import { listWords, recipientCount } from '../common/tracing.js';
import {
  coreVersion,
  extractFile,
  traceReport,
  type ExtractReport,
  type MeshFile,
  type Recipient,
  type RecipientTrace,
  type TraceReport,
} from '../lib/index.js';
import { blame } from './failure.js';
import { readInput, readRecipients, readSiblings, samePath, writeOutputs } from './files.js';
import { timed } from './timed.js';
import { UsageError, type ExtractArgs } from './usage.js';
import { verdict } from './verdict.js';

function verdictLine(report: ExtractReport): string {
  // Found by the test of --message: its bound is the one that counts (the undirected read's
  // p-value can be large where the bits do not all decode).
  const where = report.part === undefined ? '' : `, in part "${report.part}"`;
  if (report.messageFound === true) {
    return `mark of --message found (p-value ${probability(report.messagePValue ?? 1)}, ${report.evidence}${where})`;
  }
  const how = `p-value ${probability(report.pValue)}, ${report.evidence}${where}`;
  return report.detected ? `mark found (${how})` : `no mark found for this key (${how})`;
}

/** The lines naming who leaked the copy, in words, never anyone not in `trace.named`. */
function traceLines(trace: TraceReport, list: string): string[] {
  const n = recipientCount(trace.recipients);
  const bound = probability(trace.falseAccusationBound);
  const figures = (r: RecipientTrace): string =>
    `p-value ${probability(r.pValue)}, ${probability(r.listPValue)} over the ${n}`;
  const named = trace.results.filter((r) => r.named);
  const lines: string[] = [];
  if (named.length === 1) {
    lines.push(`  leaked by ${named[0]!.id} (${figures(named[0]!)} in ${list})`);
  } else if (named.length > 1) {
    lines.push(`  combined copies of ${listWords(named.map((r) => r.id))}:`);
    for (const r of named) lines.push(`    ${r.id} (${figures(r)})`);
  } else {
    const best = trace.results[0];
    lines.push(
      `  none of the ${n} in ${list} can be named` +
        (best === undefined ? '' : ` (strongest: ${best.id}, ${figures(best)})`),
    );
  }
  lines.push(
    `  chance of naming an innocent: at most ${bound} over the list (${trace.evidence} evidence)`,
  );
  for (const r of trace.results) {
    if (r.note !== undefined) lines.push(`  not named: ${r.id}: ${r.note}`);
  }
  for (const w of trace.warnings) lines.push(`  warning: ${w}`);
  return lines;
}

/** Runs `meshmark extract`; `print` receives each line for stdout. */
export async function runExtract(args: ExtractArgs, print: (line: string) => void): Promise<void> {
  const report = args.report;
  for (const input of [args.suspect, args.original, args.recipients]) {
    if (report !== undefined && input !== undefined && samePath(input, report)) {
      throw new UsageError(`${report}: the report would overwrite the input`, 'extract');
    }
  }
  const suspect = await readInput(args.suspect);
  const siblings = await readSiblings(args.suspect, suspect);
  let original: MeshFile | undefined;
  if (args.original !== undefined) {
    const bytes = await readInput(args.original);
    original = {
      bytes,
      name: basename(args.original),
      siblings: await readSiblings(args.original, bytes),
    };
  }
  // Read before the (long) extraction, so a bad list fails at once.
  let list: { recipients: Recipient[]; bytes: Uint8Array } | undefined;
  if (args.recipients !== undefined) list = await readRecipients(args.recipients, args.key);
  // The core does not say which of the two files a parse error is in, so both are named.
  const label =
    args.original === undefined
      ? args.suspect
      : `${args.suspect} (against original ${args.original})`;
  const [found, elapsed] = await timed(label, (onProgress) =>
    extractFile(suspect, basename(args.suspect), {
      key: args.key,
      original,
      message: args.message,
      scheme: args.scheme,
      siblings,
      onProgress,
    }),
  );
  const result: CheckResult =
    list === undefined || args.recipients === undefined
      ? found
      : {
          ...found,
          trace: await blame(
            args.recipients,
            traceReport(found, list.recipients, { key: args.key }),
          ),
        };

  if (report !== undefined) {
    const buffers = await Promise.all([
      ...siblings.map((s) => hashedFile(join(dirname(args.suspect), s.name), s.bytes)),
      ...(original?.siblings ?? []).map((s) =>
        hashedFile(join(dirname(args.original ?? ''), s.name), s.bytes),
      ),
    ]);
    const record = verificationReport({
      tool: 'meshmark command line',
      files: {
        suspect: await hashedFile(args.suspect, suspect),
        ...(original && args.original
          ? { original: await hashedFile(args.original, original.bytes) }
          : {}),
        ...(buffers.length > 0 ? { buffers } : {}),
        ...(list && args.recipients
          ? { recipients: await hashedFile(args.recipients, list.bytes) }
          : {}),
      },
      expectedMessage: args.message,
      coreVersion: await coreVersion(),
      verdict: verdict(result, args.message),
      result,
    });
    const format = report.toLowerCase().endsWith('.html') ? 'html' : 'json';
    const text = reportText(record, format);
    await writeOutputs([{ path: report, bytes: new TextEncoder().encode(text) }]);
  }

  if (args.json) {
    print(
      JSON.stringify({
        ...result,
        seconds: elapsed,
        suspect: args.suspect,
        original: args.original, // dropped by JSON.stringify when undefined
        recipientsFile: args.recipients,
        reportFile: report,
      }),
    );
    return;
  }
  print(`${args.suspect}: ${verdictLine(found)} in ${seconds(elapsed)}`);
  if (found.format !== undefined) print(`  read as ${found.format}`);
  if (found.detected) {
    // A payload read with bit errors is not the message: it is shown in hex only.
    const exact = found.bitErrors === undefined || found.bitErrors === 0;
    const text =
      found.message === null || !exact ? '' : `message ${JSON.stringify(found.message)}, `;
    print(`  ${text}payload ${exact ? '' : 'read '}${found.payload}`);
  }
  if (found.bitErrors !== undefined) {
    print(`  ${found.bitErrors} of 64 bits differ from --message`);
  }
  if (found.messageFound !== undefined && args.message !== undefined) {
    const p = `p-value ${probability(found.messagePValue ?? 1)}`;
    const wrong =
      found.bitErrors !== undefined && found.bitErrors > 0
        ? `, though ${found.bitErrors} of its 64 bits read wrong`
        : '';
    print(
      found.messageFound
        ? `  the owner's mark ${JSON.stringify(args.message)} is present (${p})${wrong}`
        : `  the mark of ${JSON.stringify(args.message)} is not shown to be present (${p})`,
    );
  }
  // Other copies in the file: the message asked for, or what was read there under this key.
  for (const copy of found.copies ?? []) {
    const text = copy.message === null ? '' : ` ${JSON.stringify(copy.message)}`;
    const what =
      copy.messageFound === true
        ? `the mark of ${JSON.stringify(args.message)}`
        : `a mark under this key, payload read ${copy.payload}${text}`;
    print(`  also in "${copy.part}": ${what} (p-value ${probability(copy.pValue)})`);
  }
  if (result.trace !== undefined && args.recipients !== undefined) {
    for (const line of traceLines(result.trace, args.recipients)) print(line);
  }
  if (report !== undefined) print(`  report written to ${report}`);
}
