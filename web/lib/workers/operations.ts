// What a worker does with the core for one request: prepare the mesh (PreparedModel), let the
// pool solve its patch jobs elsewhere if it shares them, install the bases, then mark or read (and
// trace a recipients list against the read, when asked).
// Runs inside the worker; the caller's side only ever sees plain buffers and reports.

import type { PreparedModel } from '../../wasm/meshmark.js';
import { plainInput } from '../decompress.js';
import { notMarkable, withFormat } from '../formats/index.js';
import { guard } from '../errors.js';
import { loadCore } from '../loader.js';
import { packFiles } from '../mesh-file.js';
import type { CoreProgress } from '../progress.js';
import type { ExtractReport } from '../reports.js';
import { coreReport, takeOutputs, takePositions } from '../results.js';
import { traceWith } from '../trace.js';
import type { Action, ActionResult, MeshSource } from './protocol.js';

/** How a shared run hands its jobs out and gets the solved bases back. */
export type ShareJobs = (jobs: Uint32Array[]) => Promise<{ patch: number; basis: Float64Array }[]>;

/**
 * Prepares `source`, shares its patch jobs when `share` is given (installing the bases that come
 * back, in whatever order), then runs `action` on it and frees the model.
 */
export async function run(
  source: MeshSource,
  scheme: string | undefined,
  action: Action,
  progress: CoreProgress,
  share?: ShareJobs,
): Promise<ActionResult> {
  const core = await loadCore();
  let warnings: string[] = [];
  let model: PreparedModel;
  if (source.kind === 'file') {
    const plain = await plainInput(source);
    if (plain.foreign !== undefined && action.kind === 'embedFile')
      throw notMarkable(plain.foreign);
    const file = plain.file;
    warnings = plain.warnings;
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
    // A read against this model needs only its mesh and bases: its file goes first (on a big
    // scan, about a gigabyte of the wasm memory the suspect then needs).
    if (action.kind === 'extractFile' || action.kind === 'extractMesh') model.releaseFile();
    let result = await act(model, action, progress, warnings);
    // A blind read's suspect is the source: name the format it came in.
    if (result.kind === 'extract' && action.kind === 'extractBlind' && source.kind === 'file') {
      result = { ...result, report: withFormat(result.report, source.bytes, source.name) };
    }
    if (result.kind === 'extract' && 'trace' in action && action.trace !== undefined) {
      const { recipients, level } = action.trace;
      return {
        ...result,
        trace: traceWith(core, result.report, recipients, { key: action.key, level }),
      };
    }
    return result;
  } finally {
    model.free();
  }
}

async function act(
  model: PreparedModel,
  action: Action,
  progress: CoreProgress,
  warnings: string[],
): Promise<ActionResult> {
  switch (action.kind) {
    case 'embedFile': {
      const { key, message, strength, outputName } = action;
      const out = guard(() => model.embedFile(key, message, strength, outputName, progress));
      return { kind: 'embedFile', ...takeOutputs(out, warnings) };
    }
    case 'embedPositions': {
      const { key, message, strength } = action;
      const out = guard(() => model.embedPositions(key, message, strength, progress));
      return { kind: 'embedPositions', ...takePositions(out) };
    }
    case 'extractBlind': {
      const report = coreReport<ExtractReport>(() =>
        model.extractBlind(action.key, action.message, progress),
      );
      return { kind: 'extract', report };
    }
    case 'extractFile': {
      const { file: s } = await plainInput({
        bytes: action.suspect,
        name: action.name,
        siblings: action.siblings,
      });
      const report = coreReport<ExtractReport>(() =>
        model.extractFile(
          s.bytes,
          s.name,
          action.key,
          action.message,
          ...packFiles('siblings', s.siblings),
          progress,
        ),
      );
      return { kind: 'extract', report: withFormat(report, action.suspect, action.name) };
    }
    case 'extractMesh': {
      const { positions, indices, key, message } = action;
      const report = coreReport<ExtractReport>(() =>
        model.extractMesh(positions, indices, key, message, progress),
      );
      return { kind: 'extract', report };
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
