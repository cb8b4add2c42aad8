// Checks of a call's arguments on the caller's side (so a bad option fails before any worker
// starts), the buffers a call may transfer, and the wasm source in a form workers can receive.

import { optionalNumber, optionalString, requireBytes, requireString } from '../check.js';
import { MeshmarkError } from '../errors.js';
import type { MeshFile } from '../extract.js';
import type { WasmSource } from '../loader.js';

/** The checked options of a call that marks. */
export function markArgs(options: {
  key: unknown;
  message: unknown;
  strength?: unknown;
  scheme?: unknown;
}): { key: string; message: string; strength?: number; scheme?: string } {
  return {
    key: requireString('key', options.key),
    message: requireString('message', options.message),
    strength: optionalNumber('strength', options.strength),
    scheme: optionalString('scheme', options.scheme),
  };
}

/** The checked options of a call that reads. */
export function readArgs(options: { key: unknown; message?: unknown; scheme?: unknown }): {
  key: string;
  message?: string;
  scheme?: string;
} {
  return {
    key: requireString('key', options.key),
    message: optionalString('message', options.message),
    scheme: optionalString('scheme', options.scheme),
  };
}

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
  if (files === undefined) return undefined;
  if (!Array.isArray(files)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be an array of { bytes, name }`);
  }
  return files.map((f, i) => ({
    bytes: requireBytes(`${what}[${i}].bytes`, f.bytes),
    name: requireString(`${what}[${i}].name`, f.name),
  }));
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
