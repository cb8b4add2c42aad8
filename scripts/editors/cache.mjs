// Where the benches keep what they install or make on first run, outside the repository:
// $MESHMARK_BENCH_CACHE, else $XDG_CACHE_HOME/meshmark-bench, else ~/.cache/meshmark-bench.

import { homedir } from 'node:os';
import { join } from 'node:path';

export function benchCache() {
  if (process.env.MESHMARK_BENCH_CACHE) return process.env.MESHMARK_BENCH_CACHE;
  return join(process.env.XDG_CACHE_HOME ?? join(homedir(), '.cache'), 'meshmark-bench');
}
