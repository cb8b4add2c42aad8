// Installs what a fresh machine lacks to build and test meshmark: npm packages, the wasm32 Rust
// target, clippy/rustfmt, wasm-bindgen-cli at the crate's pinned version, and (for tests) Chromium.
// Plain Node with no dependencies: it runs before node_modules exists.

import { existsSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { capture, crateDir, isMain, mustRun, root, run } from './tools.mjs';

/** Must match the `wasm-bindgen = "=…"` pin in crate/Cargo.toml: the CLI and the crate must agree. */
export const WASM_BINDGEN_VERSION = '0.2.130';

/** Where the browser tests expect Debian's Chromium. */
export const CHROMIUM = '/usr/bin/chromium';

/** npm records what it installed here; a lockfile newer than it means node_modules is stale. */
const installedLock = join(root, 'node_modules', '.package-lock.json');

function ensureNodeModules() {
  const lock = join(root, 'package-lock.json');
  const fresh =
    existsSync(installedLock) &&
    (!existsSync(lock) || statSync(lock).mtimeMs <= statSync(installedLock).mtimeMs);
  if (existsSync(join(root, 'node_modules')) && fresh) return;
  mustRun('npm', ['install', '--no-audit', '--no-fund']);
}

function ensureRust() {
  if (capture('cargo', ['--version']) === null || capture('rustup', ['--version']) === null) {
    console.error(
      'meshmark needs Rust (cargo and rustup). Install it from your system packages or with rustup, then run this again.',
    );
    process.exit(1);
  }
  const targets = capture('rustup', ['target', 'list', '--installed']) ?? '';
  if (!targets.split('\n').includes('wasm32-unknown-unknown')) {
    mustRun('rustup', ['target', 'add', 'wasm32-unknown-unknown']);
  }
  const missing = [];
  if (capture('cargo', ['clippy', '--version'], { cwd: crateDir }) === null) missing.push('clippy');
  if (capture('cargo', ['fmt', '--version'], { cwd: crateDir }) === null) missing.push('rustfmt');
  if (missing.length > 0) mustRun('rustup', ['component', 'add', ...missing]);
}

function ensureWasmBindgen() {
  const have = capture('wasm-bindgen', ['--version']) ?? '';
  if (have.includes(WASM_BINDGEN_VERSION)) return;
  console.log(
    `wasm-bindgen ${WASM_BINDGEN_VERSION} not found (have: ${have.trim() || 'none'}); building it, this takes a few minutes`,
  );
  mustRun('cargo', ['install', 'wasm-bindgen-cli', '--version', WASM_BINDGEN_VERSION]);
}

/** Returns true when Chromium is there (after installing it if we may). */
function ensureChromium() {
  if (existsSync(CHROMIUM)) return true;
  const isRoot = typeof process.getuid === 'function' && process.getuid() === 0;
  if (isRoot && capture('apt-get', ['--version']) !== null) {
    const env = { DEBIAN_FRONTEND: 'noninteractive' };
    if (
      run('apt-get', ['update'], { env }) &&
      run('apt-get', ['install', '-y', 'chromium'], { env })
    ) {
      return existsSync(CHROMIUM);
    }
  }
  console.warn(
    `Browser tests need Chromium at ${CHROMIUM}. On Debian or Ubuntu: sudo apt-get update && sudo apt-get install -y chromium`,
  );
  return false;
}

/**
 * Brings the machine to a state where `npm run build` works; with `browser`, also where the
 * browser tests can run. Returns whether Chromium is available.
 */
export function setup({ browser = false } = {}) {
  ensureNodeModules();
  ensureRust();
  ensureWasmBindgen();
  return browser ? ensureChromium() : true;
}

if (isMain(import.meta)) {
  setup({ browser: process.argv.includes('--browser') });
}
