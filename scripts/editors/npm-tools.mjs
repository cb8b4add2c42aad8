// The npm-packaged glTF tools for the bench: glTF-Transform's CLI and gltfpack, each case one
// command line run on a marked GLB (gltfpack also takes OBJ). Both are devDependencies; a
// checkout whose node_modules predates them gets them from `npm install` on first use.

import { spawn, spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { bin, root } from '../tools.mjs';

/** Each case: an id and the arguments, given the input and output paths. */
export const gltfTransformCases = [
  { id: 'gltf-transform optimize', args: (i, o) => ['optimize', i, o] },
  {
    id: 'gltf-transform optimize --compress meshopt',
    args: (i, o) => ['optimize', i, o, '--compress', 'meshopt'],
  },
  {
    id: 'gltf-transform optimize --compress draco',
    args: (i, o) => ['optimize', i, o, '--compress', 'draco'],
  },
  {
    id: 'gltf-transform optimize --compress quantize',
    args: (i, o) => ['optimize', i, o, '--compress', 'quantize'],
  },
  { id: 'gltf-transform weld', args: (i, o) => ['weld', i, o] },
  { id: 'gltf-transform simplify', args: (i, o) => ['simplify', i, o] },
  {
    id: 'gltf-transform simplify --ratio 0.5',
    args: (i, o) => ['simplify', i, o, '--ratio', '0.5'],
  },
  { id: 'gltf-transform draco', args: (i, o) => ['draco', i, o] },
  { id: 'gltf-transform quantize', args: (i, o) => ['quantize', i, o] },
];

export const gltfpackCases = [
  { id: 'gltfpack', args: (i, o) => ['-i', i, '-o', o] },
  { id: 'gltfpack -si 0.5', args: (i, o) => ['-i', i, '-o', o, '-si', '0.5'] },
];

let installTried = false;

/**
 * The path of an npm tool's binary, running `npm install` once when a devDependency is missing;
 * null (with the reason printed) when it still is.
 */
export function ensureNpmTool(name) {
  const path = bin(name);
  if (existsSync(path)) return path;
  if (!installTried) {
    installTried = true;
    console.log(`${name}: not in node_modules; installing the devDependencies (npm install)`);
    spawnSync('npm', ['install', '--no-audit', '--no-fund'], { cwd: root, stdio: 'inherit' });
  }
  if (existsSync(path)) return path;
  console.log(`${name}: skipped, it could not be installed (a devDependency of this package)`);
  return null;
}

/** Runs one tool command; resolves to `{ ok, seconds, error }` (stderr's last line on failure). */
export function runTool(path, args) {
  const start = performance.now();
  return new Promise((resolve) => {
    const child = spawn(path, args, { stdio: ['ignore', 'ignore', 'pipe'] });
    let err = '';
    child.stderr.on('data', (d) => (err += d));
    child.on('error', (e) => resolve({ ok: false, seconds: 0, error: e.message }));
    child.on('close', (code) => {
      const seconds = (performance.now() - start) / 1000;
      const last = err.trim().split('\n').pop() ?? '';
      resolve(
        code === 0 ? { ok: true, seconds } : { ok: false, seconds, error: `exit ${code}: ${last}` },
      );
    });
  });
}
