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

/** Throws unless `bytes` is a Uint8Array and `name` a string (`prefix` names whose: `original.`). */
export function checkFile(bytes: unknown, name: unknown, prefix = ''): void {
  requireBytes(`${prefix}bytes`, bytes);
  requireString(`${prefix}name`, name);
}

/** The checked passphrase, message and strength of a call that marks. */
export function markOptions(options: { key: unknown; message: unknown; strength?: unknown }): {
  key: string;
  message: string;
  strength?: number;
} {
  return {
    key: requireString('key', options.key),
    message: requireString('message', options.message),
    strength: optionalNumber('strength', options.strength),
  };
}

/** The checked passphrase and expected message of a call that reads. */
export function readOptions(options: { key: unknown; message?: unknown }): {
  key: string;
  message?: string;
} {
  return {
    key: requireString('key', options.key),
    message: optionalString('message', options.message),
  };
}
