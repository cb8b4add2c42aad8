// `meshmark extract`: read SUSPECT (and --original), look for the mark in the wasm core, print a
// verdict in plain words or (with --json) one JSON line with the report and the time taken.

import { basename } from 'node:path';
import { extractFile, ready, type ExtractReport } from '../lib/index.js';
import { blame } from './failure.js';
import { readInput, readSiblings } from './files.js';
import { probability, seconds } from '../common/numbers.js';
import type { ExtractArgs } from './usage.js';

function verdict(report: ExtractReport): string {
  const how = `p-value ${probability(report.pValue)}, ${report.evidence}`;
  return report.detected ? `mark found (${how})` : `no mark found for this key (${how})`;
}

/** Runs `meshmark extract`; `print` receives each line for stdout. */
export async function runExtract(args: ExtractArgs, print: (line: string) => void): Promise<void> {
  const suspect = await readInput(args.suspect);
  const siblings = await readSiblings(args.suspect, suspect);
  let original;
  if (args.original !== undefined) {
    const bytes = await readInput(args.original);
    original = {
      bytes,
      name: basename(args.original),
      siblings: await readSiblings(args.original, bytes),
    };
  }
  // The core does not say which of the two files a parse error is in, so both are named.
  const label =
    args.original === undefined
      ? args.suspect
      : `${args.suspect} (against original ${args.original})`;
  await ready(); // outside the timed part
  const started = performance.now();
  const report = await blame(
    label,
    extractFile(suspect, basename(args.suspect), {
      key: args.key,
      original,
      message: args.message,
      scheme: args.scheme,
      siblings,
    }),
  );
  const elapsed = (performance.now() - started) / 1000;

  if (args.json) {
    print(
      JSON.stringify({
        ...report,
        seconds: elapsed,
        suspect: args.suspect,
        original: args.original, // dropped by JSON.stringify when undefined
      }),
    );
    return;
  }
  print(`${args.suspect}: ${verdict(report)} in ${seconds(elapsed)}`);
  if (report.detected) {
    const text = report.message === null ? '' : `message ${JSON.stringify(report.message)}, `;
    print(`  ${text}payload ${report.payload}`);
  }
  if (report.bitErrors !== undefined) {
    print(`  ${report.bitErrors} of 64 bits differ from --message`);
  }
}
