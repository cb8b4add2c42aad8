// Attacking a mesh file with the core's attack suite (the robustness benchmark of
// docs/attacks.md): how the app's robustness report and `meshmark attack` damage a marked copy
// before reading it back.

import { checkFile, optionalNumber, optionalString, requireString } from './check.js';
import { guard, MeshmarkError } from './errors.js';
import { loadCore } from './loader.js';
import { coreReport, parseReport } from './results.js';

/** Which attack, how hard, and with which randomness. */
export interface AttackOptions {
  /** Attack name, one of {@link attackSuite}'s (e.g. `"noise"`, `"simplify"`). */
  attack: string;
  /** Attack level in the attack's unit (ignored by attacks without one). */
  level: number;
  /** Seed of the attack's randomness, a whole number in [0, 2^53); default 0. */
  seed?: number;
  /** Output file name; its extension picks the output format (default: the input's). */
  outputName?: string;
}

/** What an attack did (field names as in the CLI's JSON). */
export interface AttackReport {
  /** Attack name. */
  attack: string;
  /** Level applied. */
  level: number;
  /** Seed used. */
  seed: number;
  /** Output format, e.g. "OBJ". */
  format: string;
  /** Whether the output is the input file with only vertex positions changed. */
  inPlace: boolean;
  /** Vertices in the input file. */
  inputVertices: number;
  /** Triangles in the input file. */
  inputFaces: number;
  /** Vertices in the output. */
  vertices: number;
  /** Triangles in the output. */
  faces: number;
}

/** An attacked file and what the attack did. */
export interface AttackResult {
  /** The attacked file. */
  bytes: Uint8Array;
  /** The attack's report. */
  report: AttackReport;
}

/** One attack of the suite with its standard levels. */
export interface AttackSpec {
  /** Name accepted by {@link attackFile}. */
  name: string;
  /** Standard levels (a single 0 for attacks without a level). */
  levels: number[];
  /** What the level means, e.g. "bits". */
  unit: string;
}

/**
 * Applies one attack of the suite to a mesh file: noise, smoothing, quantization, subdivision,
 * simplification, cropping, reordering, a similarity transform or the combined attack. Attacks
 * that only move vertices rewrite the file in place; the others write a new file. Deterministic
 * for a given seed, in every browser and in Node.
 *
 * @example
 * ```ts
 * import { readFile } from 'node:fs/promises';
 * import { attackFile, extractFile } from 'meshmark';
 *
 * const marked = await readFile('spot.marked.obj');
 * const noisy = await attackFile(marked, 'spot.marked.obj', { attack: 'noise', level: 0.3, seed: 1 });
 * const report = await extractFile(noisy.bytes, 'noisy.obj', { key: 'correct horse battery staple' });
 * console.log(report.detected);
 * ```
 */
export async function attackFile(
  bytes: Uint8Array,
  name: string,
  options: AttackOptions,
): Promise<AttackResult> {
  checkFile(bytes, name);
  const attack = requireString('attack', options.attack);
  const level = optionalNumber('level', options.level);
  if (level === undefined)
    throw new MeshmarkError('INVALID_ARGUMENT', 'level must be a finite number');
  const seed = optionalNumber('seed', options.seed) ?? 0;
  const outputName = optionalString('outputName', options.outputName);
  const core = await loadCore();
  const out = guard(() => core.attackFile(bytes, name, attack, level, seed, outputName));
  try {
    return {
      bytes: guard(() => out.takeBytes()),
      report: parseReport<AttackReport>(guard(() => out.report)),
    };
  } finally {
    out.free();
  }
}

/**
 * The attack suite with its standard levels, in benchmark order.
 *
 * @example
 * ```ts
 * import { attackSuite } from 'meshmark';
 *
 * for (const { name, levels, unit } of await attackSuite()) console.log(name, levels, unit);
 * ```
 */
export async function attackSuite(): Promise<AttackSpec[]> {
  const core = await loadCore();
  return coreReport<AttackSpec[]>(() => core.attackSuite());
}
