// How the command line fails: one CliError carries the one-line message for stderr and the exit
// code (1: bad input or usage; 2: a bug in meshmark), so main() is the only place that exits.

import { MeshmarkError } from '../lib/index.js';
import { failureText } from '../common/messages.js';

/** A failure to report as `meshmark: MESSAGE` on stderr, ending the process with `exitCode`. */
export class CliError extends Error {
  constructor(
    message: string,
    readonly exitCode: 1 | 2 = 1,
  ) {
    super(message);
    this.name = 'CliError';
  }
}

/**
 * Awaits a library call made for the file(s) named by `label`, turning a MeshmarkError into a
 * CliError worded by failureText; input problems exit 1, INTERNAL (a bug) exits 2.
 */
export async function blame<T>(label: string, work: Promise<T>): Promise<T> {
  try {
    return await work;
  } catch (e) {
    if (e instanceof MeshmarkError) {
      throw new CliError(failureText(label, e), e.code === 'INTERNAL' ? 2 : 1);
    }
    throw e;
  }
}
