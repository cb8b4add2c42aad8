// `meshmark embed INPUT --recipients CSV --out-dir DIR`: one marked copy per recipient (the payload
// derived from the passphrase and the id, or the CSV's message), the input prepared once
// (web/lib/batch.ts), every copy and the manifest DIR/recipients.json (each entry's payloadKind
// saying which) written all or nothing; a summary in words or (with --json) one JSON line.

import { basename, dirname, join } from 'node:path';
import { percent, seconds } from '../common/numbers.js';
import { sha256 } from '../common/report.js';
import {
  copyFileName,
  coreVersion,
  prepareFile,
  ready,
  recipientMessage,
  type EmbedReport,
  type PayloadKind,
  type Recipient,
} from '../lib/index.js';
import { blame, CliError } from './failure.js';
import { readInput, readRecipients, readSiblings, samePath, StagedFiles } from './files.js';
import { ProgressBar } from './progress.js';
import type { BatchArgs } from './usage.js';

/** The manifest's name inside --out-dir. */
export const MANIFEST = 'recipients.json';

/** One copy as the manifest and the JSON output describe it. */
interface Copy {
  id: string;
  line: number;
  /** The message the copy was marked with (`hex:` + the payload when derived). */
  message: string;
  payload: string;
  /** How the payload was made: derived from the passphrase and the id, or the CSV's message. */
  payloadKind: PayloadKind;
  /** The main file, relative to the manifest's folder. */
  file: string;
  sha256: string;
  bytes: number;
  /** Every file of the copy (the main one, then a .gltf's rewritten buffers). */
  files: { file: string; sha256: string; bytes: number }[];
  mrmsPercent: number;
  hausdorffPercent: number;
  maxDisplacementPercent: number;
}

/** Each recipient's main output name; two that would give the same file are an error. */
function outputNames(input: string, csv: string, recipients: Recipient[]): string[] {
  const taken = new Map<string, Recipient>();
  return recipients.map((r) => {
    const name = copyFileName(basename(input), r.id);
    // Case-insensitive: on macOS and Windows 'Bob' and 'bob' are one file.
    const other = taken.get(name.toLowerCase());
    if (other !== undefined || name.toLowerCase() === MANIFEST) {
      throw new CliError(
        `${csv}: line ${r.line}: the id '${r.id}' gives the file name ${name}` +
          (other === undefined
            ? ', which is the manifest'
            : `, as '${other.id}' on line ${other.line} does`),
      );
    }
    taken.set(name.toLowerCase(), r);
    return name;
  });
}

/** Runs batch `meshmark embed`; `print` receives each line for stdout. */
export async function runBatch(args: BatchArgs, print: (line: string) => void): Promise<void> {
  const input = await readInput(args.input);
  const siblings = await readSiblings(args.input, input);
  const { recipients, bytes: csvBytes } = await readRecipients(args.recipients);
  if (recipients.some((r) => r.line === 0)) {
    // A manifest lists copies already made; new copies are made from the list a shop keeps.
    throw new CliError(
      `${args.recipients}: is a batch manifest; batch mode marks from the recipients CSV`,
    );
  }
  const names = outputNames(args.input, args.recipients, recipients);
  const inputs = [
    args.input,
    args.recipients,
    ...siblings.map((s) => join(dirname(args.input), s.name)),
  ];
  const guardInputs = (path: string): void => {
    const clash = inputs.find((i) => samePath(i, path));
    if (clash !== undefined)
      throw new CliError(`${path}: writing it would overwrite the input ${clash}`);
  };
  guardInputs(join(args.outDir, MANIFEST));
  for (const name of names) guardInputs(join(args.outDir, name));

  await ready(); // outside the timed part
  const started = performance.now();
  const bar = ProgressBar.forStderr();
  const staged = new StagedFiles();
  const copies: Copy[] = [];
  let first: EmbedReport | undefined;
  const warnings = new Set<string>(); // the same note on every copy is said once
  let prepareSeconds: number;
  try {
    const prepared = await blame(
      args.input,
      prepareFile(input, basename(args.input), { scheme: args.scheme, siblings }),
    );
    try {
      await blame(
        args.input,
        Promise.resolve().then(() => prepared.computeBases(bar?.phase)),
      );
    } catch (e) {
      prepared.dispose();
      throw e;
    }
    prepareSeconds = (performance.now() - started) / 1000;
    try {
      for (const [i, r] of recipients.entries()) {
        bar?.copies(i, recipients.length);
        const message = await recipientMessage(args.key, r);
        const { files, report } = await blame(
          `${args.input} (the copy for '${r.id}', ${args.recipients} line ${r.line})`,
          Promise.resolve().then(() =>
            prepared.embedFile({
              key: args.key,
              message,
              strength: args.strength,
              outputName: names[i],
              onProgress: bar?.phase,
            }),
          ),
        );
        first ??= report;
        for (const w of report.warnings) warnings.add(w);
        const written: Copy['files'] = [];
        for (const f of files) {
          const path = join(args.outDir, f.name);
          guardInputs(path);
          await staged.add(path, f.bytes, { mkdir: true });
          written.push({ file: f.name, sha256: await sha256(f.bytes), bytes: f.bytes.byteLength });
        }
        copies.push({
          id: r.id,
          line: r.line,
          message,
          payload: report.payload,
          payloadKind: r.message === undefined ? 'derived' : 'message',
          ...written[0]!,
          files: written,
          mrmsPercent: report.mrmsPercent,
          hausdorffPercent: report.hausdorffPercent,
          maxDisplacementPercent: report.maxDisplacementPercent,
        });
      }
      bar?.copies(recipients.length, recipients.length);
    } finally {
      prepared.dispose();
    }
    const manifest = {
      tool: 'meshmark command line',
      coreVersion: await coreVersion(),
      createdAt: new Date().toISOString(),
      input: { name: basename(args.input), bytes: input.byteLength, sha256: await sha256(input) },
      recipients: { name: basename(args.recipients), sha256: await sha256(csvBytes) },
      scheme: first!.scheme,
      strength: first!.strength,
      passphrase: 'given, not recorded',
      copies,
    };
    const text = `${JSON.stringify(manifest, null, 2)}\n`;
    await staged.add(join(args.outDir, MANIFEST), new TextEncoder().encode(text), { mkdir: true });
    await staged.commit();
  } catch (e) {
    await staged.abort();
    throw e;
  } finally {
    bar?.clear();
  }
  const elapsed = (performance.now() - started) / 1000;
  const report = first!;
  const manifestPath = join(args.outDir, MANIFEST);

  if (args.json) {
    // Per-copy figures are in `copies`; the rest of the report is the same for every copy.
    const shared: Partial<EmbedReport> = { ...report };
    delete shared.payload;
    delete shared.mrmsPercent;
    delete shared.hausdorffPercent;
    print(
      JSON.stringify({
        ...shared,
        warnings: [...warnings],
        maxDisplacementPercent: Math.max(...copies.map((c) => c.maxDisplacementPercent)),
        input: args.input,
        recipients: args.recipients,
        outDir: args.outDir,
        manifest: manifestPath,
        copies: copies.map((c) => ({
          ...c,
          file: join(args.outDir, c.file),
          outputs: c.files.map((f) => join(args.outDir, f.file)),
          files: undefined,
        })),
        prepareSeconds,
        seconds: elapsed,
      }),
    );
    return;
  }
  const each = copies.length > 0 ? (elapsed - prepareSeconds) / copies.length : 0;
  print(
    `marked ${copies.length} ${copies.length === 1 ? 'copy' : 'copies'} of ${args.input} into ` +
      `${args.outDir} in ${seconds(elapsed)} (preparing ${seconds(prepareSeconds)}, then ` +
      `${seconds(each)} a copy)`,
  );
  for (const c of copies) {
    print(
      `  ${c.id} -> ${c.files.map((f) => join(args.outDir, f.file)).join(', ')} (payload ${c.payload})`,
    );
  }
  print(`  manifest ${manifestPath}`);
  print(
    `  scheme ${report.scheme}, strength ${report.strength}, capacity ${report.capacity} carriers ` +
      `in ${report.patches} patches (${report.vertices} vertices, ${report.faces} faces)`,
  );
  const most = (f: (c: Copy) => number): string => percent(Math.max(...copies.map(f)));
  print(
    `  distortion: MRMS up to ${most((c) => c.mrmsPercent)}, Hausdorff up to ` +
      `${most((c) => c.hausdorffPercent)} of the bounding-box diagonal`,
  );
  for (const w of warnings) print(`  warning: ${w}`);
}
