// What a call hands its workers, prepared on the caller's side: arrays and sibling files checked
// (so a bad option fails before any worker starts), the buffers it may transfer, and the wasm
// source in a form workers can receive.

import { MeshmarkError } from '../errors.js';
import type { WasmSource } from '../loader.js';
import { checkFiles, type MeshFile } from '../mesh-file.js';

/** Collects the buffers to transfer: only arrays that are the whole of their buffer. */
export function collect(
  transfer: boolean | undefined,
  views: (ArrayBufferView | undefined)[],
): ArrayBuffer[] {
  if (transfer === false) return [];
  const out: ArrayBuffer[] = [];
  for (const v of views) {
    if (v === undefined || !(v.buffer instanceof ArrayBuffer)) continue;
    if (v.byteOffset !== 0 || v.byteLength !== v.buffer.byteLength || out.includes(v.buffer))
      continue;
    out.push(v.buffer);
  }
  return out;
}

/** Throws unless `value` is a `type` (a Float64Array or Uint32Array). */
export function requireArray<T extends Float64Array | Uint32Array>(
  what: string,
  value: unknown,
  type: { new (n: number): T; name: string },
): T {
  if (!(value instanceof type)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be a ${type.name}`);
  }
  return value;
}

/** Checks a list of sibling files' shape (the worker packs them). */
export function siblingsOf(what: string, files: MeshFile[] | undefined): MeshFile[] | undefined {
  return files === undefined ? undefined : checkFiles(what, files);
}

/**
 * What the workers load, worked out on first use and then shared: a URL as its text, bytes or a
 * Response compiled once into a module every worker instantiates; undefined for the default.
 */
export function wasmFor(
  source: WasmSource | undefined,
): () => Promise<string | WebAssembly.Module | undefined> {
  let loaded: Promise<string | WebAssembly.Module | undefined> | undefined;
  const convert = async (): Promise<string | WebAssembly.Module | undefined> => {
    if (source === undefined || typeof source === 'string') return source;
    if (source instanceof URL) return source.href;
    if (source instanceof WebAssembly.Module) return source;
    if (typeof Response !== 'undefined' && source instanceof Response) {
      return WebAssembly.compile(await source.arrayBuffer());
    }
    return WebAssembly.compile(source as BufferSource);
  };
  return () =>
    (loaded ??= convert().catch((e: unknown) => {
      throw new MeshmarkError(
        'INTERNAL',
        `could not load the meshmark wasm module: ${e instanceof Error ? e.message : String(e)}`,
      );
    }));
}
