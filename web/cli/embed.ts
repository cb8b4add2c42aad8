// `meshmark embed`: read INPUT, mark it in the wasm core, write OUTPUT atomically, then print a
// summary or (with --json) one JSON line with the report, the time taken and the paths.

import { basename, extname } from 'node:path';
import { embedFile, ready } from '../lib/index.js';
import { blame } from './failure.js';
import { readInput, writeOutput } from './files.js';
import { percent, seconds } from '../common/numbers.js';
import { UsageError, type EmbedArgs } from './usage.js';

const MESH_EXTENSIONS = new Set(['.obj', '.ply', '.off', '.stl']);

/** The output is written in the input's format; a mesh extension that says otherwise would lie. */
function checkOutputName(input: string, output: string): void {
  const from = extname(input).toLowerCase();
  const to = extname(output).toLowerCase();
  if (MESH_EXTENSIONS.has(to) && MESH_EXTENSIONS.has(from) && to !== from) {
    throw new UsageError(
      `${output}: the output is written in the input's format, so it should end in ${from}`,
      'embed',
    );
  }
}

/** Runs `meshmark embed`; `print` receives each line for stdout. */
export async function runEmbed(args: EmbedArgs, print: (line: string) => void): Promise<void> {
  checkOutputName(args.input, args.output);
  const input = await readInput(args.input);
  await ready(); // load the wasm outside the timed part; a failure here is a bug (exit 2)
  const started = performance.now();
  const { bytes, report } = await blame(
    args.input,
    embedFile(input, basename(args.input), {
      key: args.key,
      message: args.message,
      strength: args.strength,
      scheme: args.scheme,
    }),
  );
  const elapsed = (performance.now() - started) / 1000;
  await writeOutput(args.output, bytes);

  if (args.json) {
    print(JSON.stringify({ ...report, seconds: elapsed, input: args.input, output: args.output }));
    return;
  }
  print(`marked ${args.input} -> ${args.output} in ${seconds(elapsed)}`);
  print(`  payload ${report.payload}, scheme ${report.scheme}, strength ${report.strength}`);
  print(
    `  capacity ${report.capacity} carriers in ${report.patches} patches ` +
      `(${report.vertices} vertices, ${report.faces} faces)`,
  );
  print(
    `  distortion: MRMS ${percent(report.mrmsPercent)}, Hausdorff ${percent(report.hausdorffPercent)} ` +
      `of the bounding-box diagonal`,
  );
}
