// Process and path helpers shared by the project scripts (setup, build, test, start, bench).
// Plain Node with no dependencies, because setup.mjs runs before node_modules exists.

import { spawnSync } from 'node:child_process';
import { homedir } from 'node:os';
import { delimiter, dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

/** The repository root (this file lives in scripts/). */
export const root = dirname(dirname(fileURLToPath(import.meta.url)));

/** The Rust crate. */
export const crateDir = join(root, 'crate');

/** A project-local binary installed by npm, e.g. `bin('vite')`. */
export function bin(name) {
  return join(root, 'node_modules', '.bin', name);
}

/**
 * The environment for child processes: cargo's bin folder is on PATH even when the login shell
 * did not add it, so a freshly installed wasm-bindgen is found.
 */
export function childEnv(extra = {}) {
  const cargoBin = join(process.env.CARGO_HOME ?? join(homedir(), '.cargo'), 'bin');
  const path = [cargoBin, process.env.PATH ?? ''].join(delimiter);
  return { ...process.env, PATH: path, ...extra };
}

/** Runs a command with inherited stdio; returns true when it exits 0. */
export function run(cmd, args, { cwd = root, env = {} } = {}) {
  console.log(`$ ${[cmd, ...args].join(' ')}${cwd === root ? '' : `   (in ${cwd})`}`);
  const r = spawnSync(cmd, args, { cwd, env: childEnv(env), stdio: 'inherit' });
  if (r.error) console.error(`could not start ${cmd}: ${r.error.message}`);
  return r.status === 0;
}

/** Like run, but a failure ends this script with the command's exit code. */
export function mustRun(cmd, args, opts) {
  if (!run(cmd, args, opts)) {
    console.error(`failed: ${[cmd, ...args].join(' ')}`);
    process.exit(1);
  }
}

/** Runs a command quietly and returns its stdout, or null when it cannot run or fails. */
export function capture(cmd, args, { cwd = root } = {}) {
  const r = spawnSync(cmd, args, { cwd, env: childEnv(), encoding: 'utf8' });
  return r.status === 0 ? r.stdout : null;
}

/** True when this module is the script node was started with. */
export function isMain(meta) {
  return process.argv[1] !== undefined && fileURLToPath(meta.url) === resolve(process.argv[1]);
}
