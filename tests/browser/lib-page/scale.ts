// What tests/browser/scale.test.ts drives in Chromium: one embed and one informed read of a
// million-vertex mesh, on the page's own thread or through a worker pool, timed, with the phases
// its progress events named.

import { embedFile, extractFile, type Progress } from '../../../web/lib/index.js';
import { createMeshmarkWorker } from '../../../web/lib/workers/index.js';
import { served } from './served.js';

/** What one run found; the test asserts on it and prints the times. */
export interface ScaleRun {
  embedSeconds: number;
  informedSeconds: number;
  detected: boolean;
  bitErrors: number | undefined;
  phases: string[];
}

/** Marks and reads back the served mesh `name`, on the page's thread (0 workers) or a pool. */
export async function meshmarkScale(name: string, workers: number): Promise<ScaleRun> {
  const input = await served(name);
  const phases: string[] = [];
  const onProgress = ({ phase }: Progress): void => {
    if (!phases.includes(phase)) phases.push(phase);
  };
  const options = { key: 'scale key', message: 'buyer42', onProgress };
  const pool = workers > 0 ? createMeshmarkWorker({ workers }) : undefined;
  try {
    const embed = pool?.embedFile.bind(pool) ?? embedFile;
    const extract = pool?.extractFile.bind(pool) ?? extractFile;
    let t = performance.now();
    const marked = await embed(input.slice(), name, options);
    const embedSeconds = (performance.now() - t) / 1000;
    t = performance.now();
    const found = await extract(marked.bytes, name, {
      ...options,
      original: { bytes: input.slice(), name },
    });
    const informedSeconds = (performance.now() - t) / 1000;
    return {
      embedSeconds,
      informedSeconds,
      detected: found.detected,
      bitErrors: found.bitErrors,
      phases,
    };
  } finally {
    pool?.terminate();
  }
}
