// Builds everything the fronts run: the wasm core (web/wasm), the Node library and CLI (tsc into
// dist/, with the wasm copied to dist/wasm so `node dist/cli/main.js` needs no bundler), and the
// browser app (Vite into dist/app).

import { chmodSync, cpSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { buildWasm, wasmOutDir } from './build-wasm.mjs';
import { bin, isMain, mustRun, root } from './tools.mjs';

const dist = join(root, 'dist');

export function build() {
  buildWasm();
  // Start from empty folders so a deleted source leaves no stale module behind.
  for (const folder of ['lib', 'cli', 'common', 'wasm']) {
    rmSync(join(dist, folder), { recursive: true, force: true });
  }
  mustRun(bin('tsc'), ['-p', 'tsconfig.json']);
  cpSync(wasmOutDir, join(dist, 'wasm'), {
    recursive: true,
    filter: (path) => !path.endsWith('.sha256'),
  });
  chmodSync(join(dist, 'cli', 'main.js'), 0o755);
  mustRun(bin('vite'), ['build', '--logLevel', 'warn']);
}

if (isMain(import.meta)) build();
