// The one error type every front sees: MeshmarkError with a stable `code`, parsed from the core's
// "[CODE] message" exceptions. Also guards each call into the wasm so nothing else escapes it.

/** Codes the core throws, one per kind of failure (see crate/src/error.rs). */
export type CoreErrorCode =
  | 'UNKNOWN_FORMAT'
  | 'PARSE'
  | 'COUNT_TOO_LARGE'
  | 'INDEX_OUT_OF_RANGE'
  | 'NON_FINITE'
  | 'NO_FACES'
  | 'TOO_SMALL'
  | 'MISSING_FILE'
  | 'COMPRESSED'
  | 'TOO_LARGE'
  | 'INVALID_ARGUMENT'
  | 'MISMATCH'
  | 'NUMERICAL';

/**
 * A core code, `INTERNAL` for a failure that is a bug in meshmark rather than a problem with
 * the input (a trap in the wasm, an unparseable report), `ABORTED` for a worker call whose
 * AbortSignal fired (or whose pool was terminated), or `READ_ONLY_FORMAT` for marking a file in
 * a format meshmark reads but does not write (FBX, USD, COLLADA, 3DS, AMF).
 */
export type ErrorCode = CoreErrorCode | 'INTERNAL' | 'ABORTED' | 'READ_ONLY_FORMAT';

const CORE_CODES: ReadonlySet<string> = new Set<CoreErrorCode>([
  'UNKNOWN_FORMAT',
  'PARSE',
  'COUNT_TOO_LARGE',
  'INDEX_OUT_OF_RANGE',
  'NON_FINITE',
  'NO_FACES',
  'TOO_SMALL',
  'MISSING_FILE',
  'COMPRESSED',
  'TOO_LARGE',
  'INVALID_ARGUMENT',
  'MISMATCH',
  'NUMERICAL',
]);

/**
 * A failure reported by meshmark. `message` is written for the person who chose the file and
 * does not name the file: callers add it.
 *
 * @example
 * ```ts
 * try {
 *   await embedFile(bytes, 'cow.obj', { key: 'secret', message: 'hi' });
 * } catch (e) {
 *   if (e instanceof MeshmarkError && e.code === 'INDEX_OUT_OF_RANGE') console.error(`cow.obj: ${e.message}`);
 * }
 * ```
 */
export class MeshmarkError extends Error {
  /** What kind of failure this is; stable across versions. */
  readonly code: ErrorCode;

  constructor(code: ErrorCode, message: string) {
    super(message);
    this.name = 'MeshmarkError';
    this.code = code;
  }
}

const CORE_MESSAGE = /^\[([A-Z_]+)\] ([\s\S]*)$/;

/**
 * Turns anything thrown by the wasm module into a MeshmarkError: the core's "[CODE] message"
 * keeps its code; a trap (RuntimeError) or anything else becomes `INTERNAL`.
 *
 * @example
 * ```ts
 * const e = toMeshmarkError(new Error('[NO_FACES] the mesh has no usable triangles'));
 * e.code; // 'NO_FACES'
 * ```
 */
export function toMeshmarkError(thrown: unknown): MeshmarkError {
  if (thrown instanceof MeshmarkError) return thrown;
  const text = thrown instanceof Error ? thrown.message : String(thrown);
  const m = CORE_MESSAGE.exec(text);
  if (m?.[1] !== undefined && m[2] !== undefined && CORE_CODES.has(m[1])) {
    return new MeshmarkError(m[1] as CoreErrorCode, m[2]);
  }
  const kind =
    thrown instanceof WebAssembly.RuntimeError ? 'the core crashed' : 'unexpected failure';
  return new MeshmarkError(
    'INTERNAL',
    `${kind} (${text}); this is a bug in meshmark, please report it`,
  );
}

/**
 * Runs one call into the core and rethrows whatever it throws as a MeshmarkError.
 *
 * @example
 * ```ts
 * const json = guard(() => core.extractFile(bytes, name, key));
 * ```
 */
export function guard<T>(call: () => T): T {
  try {
    return call();
  } catch (e) {
    throw toMeshmarkError(e);
  }
}
