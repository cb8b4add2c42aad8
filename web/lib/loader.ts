// Loads and instantiates the wasm core once per realm, for Node and browsers alike: Node reads the
// .wasm bytes from disk next to this module, a browser (or bundler) fetches it by URL.
// Callers may inject their own source first (a CDN-free bundler URL, bytes, a compiled module).

import init, * as core from '../wasm/meshmark.js';
import type { InitOutput } from '../wasm/meshmark.js';
import { MeshmarkError } from './errors.js';
import { nodeBuiltin } from './node.js';

/** The raw wasm-bindgen exports; the typed wrappers in this folder are the public API. */
export type Core = typeof core;

/** Anything wasm-bindgen's init accepts: a URL to fetch, the bytes, a Response or a compiled module. */
export type WasmSource = URL | string | Response | BufferSource | WebAssembly.Module;

// Written as `new URL(literal, import.meta.url)` so bundlers (Vite) see the asset and emit it.
const defaultWasmUrl = new URL('../wasm/meshmark_bg.wasm', import.meta.url);

function defaultSource(): WasmSource {
  // Node's fetch cannot read file: URLs, and wasm-bindgen's --target web init needs the bytes there.
  const fs =
    defaultWasmUrl.protocol === 'file:'
      ? nodeBuiltin<{ readFileSync(path: URL): Uint8Array }>('node:fs')
      : undefined;
  return fs !== undefined ? fs.readFileSync(defaultWasmUrl) : defaultWasmUrl;
}

let loading: Promise<InitOutput> | undefined;
let exports: InitOutput | undefined;

/**
 * Instantiates the core. Calling it is optional (every function awaits it), but it lets an app
 * load the wasm early, or point at where a bundler put the .wasm file. The first call wins.
 *
 * @example
 * ```ts
 * import { ready } from 'meshmark';
 * await ready(); // or: await ready(new URL('/assets/meshmark_bg.wasm', location.href))
 * ```
 */
export function ready(source?: WasmSource): Promise<void> {
  // Inside a promise chain, so a missing .wasm file rejects like any other load failure.
  loading ??= Promise.resolve()
    .then(() => init({ module_or_path: source ?? defaultSource() }))
    .then(
      (out) => (exports = out),
      (e: unknown) => {
        loading = undefined; // let a later call retry, e.g. with another source
        throw new MeshmarkError(
          'INTERNAL',
          `could not load the meshmark wasm module: ${e instanceof Error ? e.message : String(e)}`,
        );
      },
    );
  return loading.then(() => undefined);
}

/**
 * The core's functions, once loaded.
 *
 * @example
 * ```ts
 * const core = await loadCore();
 * core.version();
 * ```
 */
export async function loadCore(): Promise<Core> {
  await ready();
  return core;
}

/**
 * Current size of the wasm linear memory in bytes (it only grows), or 0 before loading: the
 * high-water mark of what the core has taken so far. Once a mesh is admitted the core takes
 * part of its working memory ahead, in one step, so this can exceed what it has touched; pages
 * never touched take no physical memory.
 *
 * @example
 * ```ts
 * await embedFile(bytes, 'bunny.obj', opts);
 * console.log(wasmMemoryBytes() / 2 ** 20, 'MiB');
 * ```
 */
export function wasmMemoryBytes(): number {
  return exports?.memory.buffer.byteLength ?? 0;
}
