// Argument checks at the wasm boundary: wrong JS types are reported as INVALID_ARGUMENT before
// wasm-bindgen turns them into obscure TypeErrors or silently coerces them.

import { MeshmarkError } from './errors.js';

/** Throws unless `value` is a Uint8Array. */
export function requireBytes(what: string, value: unknown): Uint8Array {
  if (!(value instanceof Uint8Array)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be a Uint8Array`);
  }
  return value;
}

/** Throws unless `value` is a string. */
export function requireString(what: string, value: unknown): string {
  if (typeof value !== 'string') {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be a string`);
  }
  return value;
}

/** Throws unless `value` is undefined or a string. */
export function optionalString(what: string, value: unknown): string | undefined {
  return value === undefined ? undefined : requireString(what, value);
}

/** Throws unless `value` is undefined or a finite number. */
export function optionalNumber(what: string, value: unknown): number | undefined {
  if (value === undefined) return undefined;
  if (typeof value !== 'number' || !Number.isFinite(value)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be a finite number`);
  }
  return value;
}

/** Parses a report the core returned as JSON; a malformed one is a bug, not bad input. */
export function parseReport<T>(json: string): T {
  try {
    return JSON.parse(json) as T;
  } catch {
    throw new MeshmarkError(
      'INTERNAL',
      `the core returned a malformed report: ${json.slice(0, 80)}`,
    );
  }
}
