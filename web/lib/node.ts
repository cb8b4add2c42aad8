// Node's built-in modules, reached through process.getBuiltinModule instead of an import, so that
// a browser bundle of the library never sees a `node:` module; outside Node there are none.

interface NodeProcessLike {
  versions?: { node?: string };
  getBuiltinModule?(id: string): unknown;
}

/**
 * Node's built-in module `id`, typed by the caller (the library builds without @types/node for
 * browsers), or undefined outside Node.
 *
 * @example
 * ```ts
 * const fs = nodeBuiltin<{ readFileSync(path: URL): Uint8Array }>('node:fs');
 * ```
 */
export function nodeBuiltin<T>(id: string): T | undefined {
  const proc = (globalThis as { process?: NodeProcessLike }).process;
  return proc?.versions?.node !== undefined
    ? (proc.getBuiltinModule?.(id) as T | undefined)
    : undefined;
}
