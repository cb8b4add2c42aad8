// `meshmark embed`: read INPUT, mark it in the wasm core, write OUTPUT atomically, then print a
// summary or (with --json) one JSON line with the report, the time taken and the paths.

import { basename, dirname, extname, join } from 'node:path';
import { percent, seconds } from '../common/numbers.js';
import { embedFile } from '../lib/index.js';
import { readInput, readSiblings, samePath, writeOutputs } from './files.js';
import { timed } from './timed.js';
import { UsageError, type EmbedArgs } from './usage.js';

const MESH_EXTENSIONS = new Set(['.obj', '.ply', '.off', '.stl', '.glb', '.gltf', '.3mf']);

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
  if (samePath(args.input, args.output)) {
    throw new UsageError(`${args.output}: the output would overwrite the input`, 'embed');
  }
  const input = await readInput(args.input);
  const siblings = await readSiblings(args.input, input);
  const [{ files, report }, elapsed] = await timed(args.input, (onProgress) =>
    embedFile(input, basename(args.input), {
      key: args.key,
      message: args.message,
      strength: args.strength,
      recompress: args.recompress,
      scheme: args.scheme,
      siblings,
      outputName: basename(args.output),
      onProgress,
    }),
  );
  // Rewritten buffers of a .gltf go beside the output, under the names its URIs now give.
  const outputs = files.map((f, i) => ({
    path: i === 0 ? args.output : join(dirname(args.output), f.name),
    bytes: f.bytes,
  }));
  const inputs = [args.input, ...siblings.map((s) => join(dirname(args.input), s.name))];
  for (const o of outputs) {
    const clash = inputs.find((i) => samePath(i, o.path));
    if (clash !== undefined) {
      throw new UsageError(`${o.path}: writing it would overwrite the input ${clash}`, 'embed');
    }
  }
  await writeOutputs(outputs);

  if (args.json) {
    print(
      JSON.stringify({
        ...report,
        seconds: elapsed,
        input: args.input,
        output: args.output,
        outputs: outputs.map((o) => o.path),
      }),
    );
    return;
  }
  print(`marked ${args.input} -> ${outputs.map((o) => o.path).join(', ')} in ${seconds(elapsed)}`);
  print(`  payload ${report.payload}, scheme ${report.scheme}, strength ${report.strength}`);
  print(
    `  capacity ${report.capacity} carriers in ${report.patches} patches ` +
      `(${report.vertices} vertices, ${report.faces} faces)`,
  );
  print(
    `  distortion: MRMS ${percent(report.mrmsPercent)}, Hausdorff ${percent(report.hausdorffPercent)} ` +
      `of the bounding-box diagonal`,
  );
  for (const w of report.warnings) print(`  warning: ${w}`);
}
