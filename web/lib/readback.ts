// Reading a freshly written mark back, alone and against the input: how the library finds out
// whether what happened to the output after marking (positions rounded to integers, a lossy
// re-compression) erased bits of it.

import type { ExtractReport, QuantizationCheck } from './reports.js';

/** The mark as read back from a written output. */
export type ReadBack = Omit<QuantizationCheck, 'bits'>;

/**
 * Reads the mark back twice through `read`: blind (`informed` false), then against the input.
 * A reading that counts no bit errors counts all 64 as wrong.
 *
 * @example
 * ```ts
 * const back = await readBack((informed) =>
 *   extractFile(out, name, informed ? { key, message, original } : { key, message }),
 * );
 * ```
 */
export async function readBack(
  read: (informed: boolean) => Promise<ExtractReport>,
): Promise<ReadBack> {
  const blind = await read(false);
  const informed = await read(true);
  return {
    blindBitErrors: blind.bitErrors ?? 64,
    informedBitErrors: informed.bitErrors ?? 64,
    informedDetected: informed.detected,
  };
}
