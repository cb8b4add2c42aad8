// Builds the Rust core to WebAssembly for every front: cargo (wasm32, SIMD on), then wasm-bindgen
// (--target web, into web/wasm), then wasm-opt from the binaryen npm package.
// Skips bindgen and wasm-opt when cargo's output is byte-for-byte the one already processed.

import { createHash } from 'node:crypto';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { bin, crateDir, isMain, mustRun, root } from './tools.mjs';

/** wasm-bindgen's output folder; gitignored, copied into dist/wasm by the build. */
export const wasmOutDir = join(root, 'web', 'wasm');

/**
 * Features the wasm uses: simd128 from RUSTFLAGS, the rest are on by default for
 * wasm32-unknown-unknown in current Rust; wasm-opt rejects a module that uses a feature it was not
 * told about.
 */
const WASM_OPT_FEATURES = [
  '--enable-simd',
  '--enable-bulk-memory',
  '--enable-nontrapping-float-to-int',
  '--enable-sign-ext',
  '--enable-mutable-globals',
  '--enable-multivalue',
  '--enable-reference-types',
];

/**
 * wasm-opt's level, and no inlining of functions with one caller: that inlining merges the
 * Lanczos loop with its vector kernels into one function V8 compiles worse, and it made the
 * spectra 40 % slower in Node (measured on the bunny with `npm run bench -- --profile`); the other
 * inlining of -O3 is what keeps registration and resampling fast.
 */
const WASM_OPT_LEVEL = ['-O3', '--one-caller-inline-max-function-size=1'];

const stampFile = join(wasmOutDir, '.cargo-output.sha256');

function sha256(file) {
  return createHash('sha256').update(readFileSync(file)).digest('hex');
}

/** Builds web/wasm/meshmark.js and meshmark_bg.wasm; returns the path of the .wasm. */
export function buildWasm() {
  // RUSTFLAGS from here, not from crate/.cargo/config.toml: the native build (cargo test, the
  // bench binary) must not get wasm-only flags.
  // --lib: the wasm is the cdylib; the crate's binaries (bench, ...) are native tools.
  mustRun('cargo', ['build', '--release', '--target', 'wasm32-unknown-unknown', '--lib'], {
    cwd: crateDir,
    env: { RUSTFLAGS: '-C target-feature=+simd128' },
  });
  const targetDir = process.env.CARGO_TARGET_DIR ?? join(crateDir, 'target');
  const cargoWasm = join(targetDir, 'wasm32-unknown-unknown', 'release', 'meshmark.wasm');
  const outWasm = join(wasmOutDir, 'meshmark_bg.wasm');
  // The stamp covers the wasm-opt flags too, so changing them reprocesses the module.
  const hash = `${sha256(cargoWasm)} ${[...WASM_OPT_LEVEL, ...WASM_OPT_FEATURES].join(' ')}`;
  if (existsSync(outWasm) && existsSync(stampFile) && readFileSync(stampFile, 'utf8') === hash) {
    console.log('web/wasm is up to date');
    return outWasm;
  }
  mustRun('wasm-bindgen', ['--target', 'web', '--out-dir', wasmOutDir, cargoWasm]);
  mustRun(bin('wasm-opt'), [...WASM_OPT_LEVEL, ...WASM_OPT_FEATURES, outWasm, '-o', outWasm]);
  writeFileSync(stampFile, hash);
  return outWasm;
}

if (isMain(import.meta)) buildWasm();
