// `meshmark extract`: read SUSPECT (and --original), look for the mark in the wasm core, name the
// recipient whose copy it is (--recipients), write a verification report (--report), then print
// a verdict in plain words or (with --json) one JSON line with the report and the time taken.

import { basename, dirname, join } from 'node:path';
import { probability, seconds } from '../common/numbers.js';
import { hashedFile, reportText, verificationReport, type CheckResult } from '../common/report.js';
import {
  coreVersion,
  extractFile,
  matchRecipient,
  type ExtractReport,
  type MeshFile,
  type Recipient,
} from '../lib/index.js';
import { readInput, readRecipients, readSiblings, samePath, writeOutputs } from './files.js';
import { timed } from './timed.js';
import { UsageError, type ExtractArgs } from './usage.js';
import { verdict } from './verdict.js';

function verdictLine(report: ExtractReport): string {
  const how = `p-value ${probability(report.pValue)}, ${report.evidence}`;
  return report.detected ? `mark found (${how})` : `no mark found for this key (${how})`;
}

/** The lines about which recipient's copy this is. */
function recipientLines(result: CheckResult, list: string): string[] {
  const n = result.recipientCount ?? 0;
  const bits = (errors: number | null | undefined): string => `${errors} of 64 bits differ`;
  const chance =
    `chance that an unrelated payload comes this close to one of the ${n}: ` +
    probability(result.recipientPValue ?? 1);
  const next =
    result.runnerUp === null || result.runnerUp === undefined
      ? []
      : [`  next closest: ${result.runnerUp} (${bits(result.runnerUpBitErrors)})`];
  if (result.recipient !== null && result.recipient !== undefined) {
    return [
      `  recipient: ${result.recipient} (${bits(result.recipientBitErrors)}; ${chance})`,
      ...next,
    ];
  }
  return [
    `  recipient: none of the ${n} in ${list} conclusively` +
      ` (closest ${result.closestRecipient}, ${bits(result.recipientBitErrors)}; ${chance})`,
    ...next,
  ];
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
  if (args.recipients !== undefined) list = await readRecipients(args.recipients);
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
    list === undefined
      ? found
      : { ...found, ...matchRecipient(found.payload, found.detected, list.recipients) };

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
      verdict: verdict(result),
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
  if (found.detected) {
    const text = found.message === null ? '' : `message ${JSON.stringify(found.message)}, `;
    print(`  ${text}payload ${found.payload}`);
  }
  if (found.bitErrors !== undefined) {
    print(`  ${found.bitErrors} of 64 bits differ from --message`);
  }
  if (args.recipients !== undefined) {
    for (const line of recipientLines(result, args.recipients)) print(line);
  }
  if (report !== undefined) print(`  report written to ${report}`);
}
