// What the core hands back, turned into plain values: a JSON report parsed (a malformed one is a
// bug, not bad input), an embed's files with the warnings of the input's decoding put first, and
// marked positions; each wasm result object is freed once read.

import type { FileOutput, MeshOutput } from '../wasm/meshmark.js';
import { guard, MeshmarkError } from './errors.js';
import type { MeshFile } from './mesh-file.js';
import type { EmbedReport } from './reports.js';

/**
 * Parses a report the core returned as JSON.
 *
 * @example
 * ```ts
 * const suite = parseReport<AttackSpec[]>(core.attackSuite());
 * ```
 */
export function parseReport<T>(json: string): T {
  try {
    return JSON.parse(json) as T;
  } catch {
    throw new MeshmarkError(
      'INTERNAL',
      `the core returned a malformed report: ${json.slice(0, 80)}`,
    );
  }
}

/**
 * Runs a core call that answers with a JSON report and parses the report.
 *
 * @example
 * ```ts
 * const report = coreReport<ExtractReport>(() => model.extractBlind(key, message, progress));
 * ```
 */
export function coreReport<T>(call: () => string): T {
  return parseReport<T>(guard(call));
}

/**
 * The files and report of a core embed, `warnings` put before the core's own; frees `out`.
 *
 * @example
 * ```ts
 * const { files, report } = takeOutputs(guard(() => core.embedFile(...)), warnings);
 * ```
 */
export function takeOutputs(
  out: FileOutput,
  warnings: readonly string[],
): { files: MeshFile[]; report: EmbedReport } {
  try {
    const report = parseReport<EmbedReport>(guard(() => out.report));
    report.warnings = [...warnings, ...report.warnings];
    const files: MeshFile[] = [{ name: out.mainName, bytes: guard(() => out.takeBytes()) }];
    for (let i = 0; i < out.extraCount; i++) {
      files.push({ name: out.extraName(i), bytes: guard(() => out.takeExtra(i)) });
    }
    return { files, report };
  } finally {
    out.free();
  }
}

/**
 * The marked positions (x, y, z per input vertex, as doubles) and report of a core embed of a
 * mesh; frees `out`.
 *
 * @example
 * ```ts
 * const { positions, report } = takePositions(guard(() => model.embedPositions(key, message)));
 * ```
 */
export function takePositions(out: MeshOutput): { positions: Float64Array; report: EmbedReport } {
  try {
    const report = parseReport<EmbedReport>(guard(() => out.report));
    return { positions: guard(() => out.takePositions()), report };
  } finally {
    out.free();
  }
}
