// `meshmark attack`: read INPUT, apply one attack of the robustness benchmark in the wasm core,
// write OUTPUT atomically, then print a summary or (with --json) one JSON line with the report.

import { basename } from 'node:path';
import { seconds } from '../common/numbers.js';
import { attackFile } from '../lib/index.js';
import { readInput, writeOutputs } from './files.js';
import { timed } from './timed.js';
import type { AttackArgs } from './usage.js';

/** Runs `meshmark attack`; `print` receives each line for stdout. */
export async function runAttack(args: AttackArgs, print: (line: string) => void): Promise<void> {
  const input = await readInput(args.input);
  const [{ bytes, report }, elapsed] = await timed(args.input, () =>
    attackFile(input, basename(args.input), {
      attack: args.attack,
      level: args.level,
      seed: args.seed,
      outputName: basename(args.output),
    }),
  );
  await writeOutputs([{ path: args.output, bytes }]);
  if (args.json) {
    print(JSON.stringify({ ...report, seconds: elapsed, input: args.input, output: args.output }));
    return;
  }
  print(
    `${report.attack} ${report.level} (seed ${report.seed}): ${args.input} -> ${args.output} ` +
      `in ${seconds(elapsed)}`,
  );
  print(
    `  ${report.inputVertices} vertices, ${report.inputFaces} faces -> ` +
      `${report.vertices} vertices, ${report.faces} faces (${report.format}` +
      `${report.inPlace ? ', positions rewritten in place' : ', new file'})`,
  );
}
