// Blender as an editor for the bench: installs the `bpy` package (Blender 5.0.1 as a Python
// module) into a venv in the bench cache on first use, and runs blender_edit.py on a marked file
// for every Blender case at once (one process: importing bpy takes seconds).

import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { benchCache } from './cache.mjs';

const BPY_VERSION = '5.0.1';
const script = fileURLToPath(new URL('./blender_edit.py', import.meta.url));

/** The Blender cases: the re-export alone through each exporter, then modifiers applied. */
export const blenderCases = [
  { id: 'blender glb export', format: 'glb' },
  { id: 'blender obj export', format: 'obj' },
  { id: 'blender decimate 0.5', format: 'glb', modifier: 'decimate' },
  { id: 'blender smooth 3', format: 'glb', modifier: 'smooth' },
  { id: 'blender weld', format: 'glb', modifier: 'weld' },
  { id: 'blender voxel remesh', format: 'glb', modifier: 'remesh' },
];

function venvPython() {
  return join(benchCache(), 'venv-bpy', 'bin', 'python');
}

function hasBpy(python) {
  const r = spawnSync(python, ['-c', 'import bpy, sys; sys.stdout.write(bpy.app.version_string)'], {
    encoding: 'utf8',
  });
  return r.status === 0 ? r.stdout.trim() : null;
}

/** Runs a setup step with its output shown, so a long first install is visible. */
function step(cmd, args) {
  console.log(`  $ ${[cmd, ...args].join(' ')}`);
  const r = spawnSync(cmd, args, { stdio: 'inherit' });
  return r.status === 0;
}

/**
 * The venv's Python with bpy importable, installing it on first use; null (with the reason
 * printed) when it cannot be had. Needs python3.11: bpy 5.0 wheels are built for CPython 3.11.
 */
export function ensureBlender() {
  const python = venvPython();
  if (existsSync(python)) {
    const version = hasBpy(python);
    if (version) return { python, version };
  }
  const base = process.env.MESHMARK_PYTHON311 ?? 'python3.11';
  if (spawnSync(base, ['--version']).status !== 0) {
    console.log(`Blender: skipped, ${base} is not on PATH (bpy ${BPY_VERSION} needs Python 3.11)`);
    return null;
  }
  console.log(`Blender: installing bpy ${BPY_VERSION} into ${join(benchCache(), 'venv-bpy')}`);
  console.log('  (first run only: a download of about 400 MB, a few minutes)');
  mkdirSync(benchCache(), { recursive: true });
  const ok =
    (existsSync(python) || step(base, ['-m', 'venv', join(benchCache(), 'venv-bpy')])) &&
    step(python, ['-m', 'pip', 'install', '--quiet', `bpy==${BPY_VERSION}`]);
  const version = ok ? hasBpy(python) : null;
  if (!version) {
    console.log(`Blender: skipped, bpy ${BPY_VERSION} could not be installed or imported`);
    return null;
  }
  return { python, version };
}

/**
 * Runs every Blender case on one marked file. Returns, per case id, `{ ok, seconds, error }`,
 * with the output written to `case.output`.
 */
export function runBlender(blender, input, cases) {
  return new Promise((resolve, reject) => {
    const child = spawn(
      blender.python,
      [script, '--input', input, '--cases', JSON.stringify(cases)],
      {
        stdio: ['ignore', 'pipe', 'pipe'],
      },
    );
    const results = new Map();
    let out = '';
    let err = '';
    child.stdout.on('data', (d) => (out += d));
    child.stderr.on('data', (d) => (err += d));
    child.on('error', reject);
    child.on('close', (code) => {
      for (const line of out.split('\n')) {
        if (!line.startsWith('MESHMARK-CASE ')) continue;
        const r = JSON.parse(line.slice('MESHMARK-CASE '.length));
        results.set(r.id, r);
      }
      // A crash mid-way leaves the remaining cases without a line: say why.
      for (const c of cases)
        if (!results.has(c.id))
          results.set(c.id, {
            ok: false,
            error: `Blender exited ${code}: ${err.trim().split('\n').pop()}`,
          });
      resolve(results);
    });
  });
}
