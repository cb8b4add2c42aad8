// The two steps every embed front shares around the core: a compressed glTF input decoded first
// (with the warning its marked copy carries), and the core's FileOutput turned into plain files
// and a report (the wasm object freed).

import type { FileOutput } from '../wasm/meshmark.js';
import { parseReport } from './check.js';
import { compressionOf, decompressGltf } from './decompress.js';
import type { EmbedReport } from './embed.js';
import { guard } from './errors.js';
import type { MeshFile } from './extract.js';

/**
 * `file` as the core reads it: a Draco- or meshopt-compressed glTF decoded (its buffers are then
 * inside, so it has no siblings), other files as they are; `warnings` holds what an embed of it
 * must say about the decoding.
 *
 * @example
 * ```ts
 * const { file, warnings } = await plainInput({ bytes, name: 'duck.glb' });
 * ```
 */
export async function plainInput(input: MeshFile): Promise<{ file: MeshFile; warnings: string[] }> {
  const compressed = compressionOf(input.bytes, input.name);
  if (compressed.length === 0) return { file: input, warnings: [] };
  const bytes = (await decompressGltf(input.bytes, input.name, input.siblings ?? [])).bytes;
  const warning =
    `the input was compressed (${compressed.join(', ')}); it was decoded and the marked file ` +
    'is written uncompressed (re-compressing would move the positions again and weaken the mark)';
  return { file: { bytes, name: input.name }, warnings: [warning] };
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
