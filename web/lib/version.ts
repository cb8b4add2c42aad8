// The version of the wasm core this library runs, for bug reports and `meshmark --version`.

import { loadCore } from './loader.js';

/**
 * The core's version (the Rust crate's), e.g. "0.1.0".
 *
 * @example
 * ```ts
 * console.log(`meshmark core ${await coreVersion()}`);
 * ```
 */
export async function coreVersion(): Promise<string> {
  return (await loadCore()).version();
}
