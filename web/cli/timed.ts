// One library call as every command makes it: the wasm loaded outside the clock (a failure to
// load is a bug: exit 2), a progress bar on stderr while it runs, its failure worded against the
// file(s) it was for, and the seconds it took.

import { ready, type OnProgress } from '../lib/index.js';
import { blame } from './failure.js';
import { ProgressBar } from './progress.js';

/**
 * Runs `work` for the file(s) named by `label`, handing it the bar's `onProgress` (undefined
 * when stderr is not a terminal), and returns its result and the seconds it took.
 */
export async function timed<T>(
  label: string,
  work: (onProgress: OnProgress | undefined) => Promise<T>,
): Promise<[result: T, seconds: number]> {
  await ready();
  const started = performance.now();
  const bar = ProgressBar.forStderr();
  const result = await blame(label, work(bar?.phase)).finally(() => bar?.clear());
  return [result, (performance.now() - started) / 1000];
}
