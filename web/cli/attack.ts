// `meshmark attack`: read INPUT, apply one attack of the robustness benchmark in the wasm core,
// write OUTPUT atomically, then print a summary or (with --json) one JSON line with the report.

import { basename } from 'node:path';
import { attackFile, ready } from '../lib/index.js';
import { seconds } from '../common/numbers.js';
import { blame } from './failure.js';
import { readInput, writeOutputs } from './files.js';
import type { AttackArgs } from './usage.js';

/** Runs `meshmark attack`; `print` receives each line for stdout. */
export async function runAttack(args: AttackArgs, print: (line: string) => void): Promise<void> {
  const input = await readInput(args.input);
  await ready();
  const started = performance.now();
  const { bytes, report } = await blame(
    args.input,
    attackFile(input, basename(args.input), {
      attack: args.attack,
      level: args.level,
      seed: args.seed,
      outputName: basename(args.output),
    }),
  );
  const elapsed = (performance.now() - started) / 1000;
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
