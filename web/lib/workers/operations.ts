// What a worker does with the core for one request: prepare the mesh (PreparedModel), let the
// pool solve its patch jobs elsewhere if it shares them, install the bases, then mark or read.
// Runs inside the worker; the caller's side only ever sees plain buffers and reports.

import type { PreparedModel } from '../../wasm/meshmark.js';
import { compressionOf, decompressGltf } from '../decompress.js';
import type { EmbedReport } from '../embed.js';
import { guard } from '../errors.js';
import type { ExtractReport, MeshFile } from '../extract.js';
import { parseReport } from '../check.js';
import { loadCore } from '../loader.js';
import { packFiles } from '../siblings.js';
import type { Action, ActionResult, MeshSource } from './protocol.js';

/** The core's progress callback shape. */
export type Progress = (phase: string, done: number, total: number) => void;

/** How a shared run hands its jobs out and gets the solved bases back. */
export type ShareJobs = (jobs: Uint32Array[]) => Promise<{ patch: number; basis: Float64Array }[]>;

/** Compressed glTF decoded the way the library's embedFile and extractFile decode it. */
async function plain(file: MeshFile): Promise<MeshFile & { decoded: string[] }> {
  const decoded = compressionOf(file.bytes, file.name);
  if (decoded.length === 0) return { ...file, decoded };
  const bytes = (await decompressGltf(file.bytes, file.name, file.siblings ?? [])).bytes;
  return { bytes, name: file.name, decoded };
}

/** The warning embedFile gives for a compressed input (same words as the library's). */
function decodedWarning(extensions: string[]): string {
  return (
    `the input was compressed (${extensions.join(', ')}); it was decoded and the marked file ` +
    'is written uncompressed (re-compressing would move the positions again and weaken the mark)'
  );
}

/**
 * Prepares `source`, shares its patch jobs when `share` is given (installing the bases that come
 * back, in whatever order), then runs `action` on it and frees the model.
 */
export async function run(
  source: MeshSource,
  scheme: string | undefined,
  action: Action,
  progress: Progress,
  share?: ShareJobs,
): Promise<ActionResult> {
  const core = await loadCore();
  let warnings: string[] = [];
  let model: PreparedModel;
  if (source.kind === 'file') {
    const file = await plain(source);
    if (file.decoded.length > 0) warnings = [decodedWarning(file.decoded)];
    model = guard(() =>
      core.PreparedModel.fromFile(
        file.bytes,
        file.name,
        scheme,
        ...packFiles('siblings', file.siblings),
      ),
    );
  } else {
    model = guard(() => core.PreparedModel.fromMesh(source.positions, source.indices, scheme));
  }
  try {
    if (share !== undefined) {
      const jobs: Uint32Array[] = [];
      for (let i = 0; i < model.patchCount; i++) jobs.push(guard(() => model.patchJob(i)));
      for (const { patch, basis } of await share(jobs)) {
        guard(() => model.installBasis(patch, basis));
      }
    }
    return await act(model, action, progress, warnings);
  } finally {
    model.free();
  }
}

async function act(
  model: PreparedModel,
  action: Action,
  progress: Progress,
  warnings: string[],
): Promise<ActionResult> {
  switch (action.kind) {
    case 'embedFile': {
      const { key, message, strength, outputName } = action;
      const out = guard(() => model.embedFile(key, message, strength, outputName, progress));
      try {
        const report = parseReport<EmbedReport>(guard(() => out.report));
        report.warnings = [...warnings, ...report.warnings];
        const files: MeshFile[] = [{ name: out.mainName, bytes: guard(() => out.takeBytes()) }];
        for (let i = 0; i < out.extraCount; i++) {
          files.push({ name: out.extraName(i), bytes: guard(() => out.takeExtra(i)) });
        }
        return { kind: 'embedFile', files, report };
      } finally {
        out.free();
      }
    }
    case 'embedPositions': {
      const { key, message, strength } = action;
      const out = guard(() => model.embedPositions(key, message, strength, progress));
      try {
        const report = parseReport<EmbedReport>(guard(() => out.report));
        return { kind: 'embedPositions', positions: guard(() => out.takePositions()), report };
      } finally {
        out.free();
      }
    }
    case 'extractBlind': {
      const json = guard(() => model.extractBlind(action.key, action.message, progress));
      return { kind: 'extract', report: parseReport<ExtractReport>(json) };
    }
    case 'extractFile': {
      const s = await plain({
        bytes: action.suspect,
        name: action.name,
        siblings: action.siblings,
      });
      const json = guard(() =>
        model.extractFile(
          s.bytes,
          s.name,
          action.key,
          action.message,
          ...packFiles('siblings', s.siblings),
          progress,
        ),
      );
      return { kind: 'extract', report: parseReport<ExtractReport>(json) };
    }
    case 'extractMesh': {
      const { positions, indices, key, message } = action;
      const json = guard(() => model.extractMesh(positions, indices, key, message, progress));
      return { kind: 'extract', report: parseReport<ExtractReport>(json) };
    }
  }
}

/**
 * Solves one patch job in this worker's own wasm instance (the bits are the same as solving it
 * in the instance that made the job).
 */
export async function solve(job: Uint32Array): Promise<Float64Array> {
  const core = await loadCore();
  return guard(() => core.solvePatchJob(job));
}
