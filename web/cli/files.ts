// The command line's file I/O: reading inputs with messages that name the file, and writing the
// output through a temp file in the same folder plus rename, so a failure leaves no output.

import { randomBytes } from 'node:crypto';
import { readFile, rename, rm, writeFile } from 'node:fs/promises';
import { basename, dirname, join } from 'node:path';
import { CliError } from './failure.js';

/** Plain words for the errno codes a user can cause by naming the wrong path. */
const REASONS: Record<string, string> = {
  ENOENT: 'no such file or directory',
  EISDIR: 'is a directory',
  EACCES: 'permission denied',
  EPERM: 'permission denied',
  ENOTDIR: 'a part of the path is not a directory',
  ENOSPC: 'no space left on the device',
  EROFS: 'read-only file system',
};

function reason(e: unknown): string {
  const code = (e as NodeJS.ErrnoException).code;
  return (code !== undefined && REASONS[code]) || (e instanceof Error ? e.message : String(e));
}

/** Reads a whole file; a missing or unreadable one is a CliError naming `path`. */
export async function readInput(path: string): Promise<Uint8Array> {
  try {
    return new Uint8Array(await readFile(path));
  } catch (e) {
    throw new CliError(`${path}: cannot read: ${reason(e)}`);
  }
}

/**
 * Writes `bytes` to `path` atomically: into a hidden temp file beside it, then renamed over it.
 * Readers never see half a file, and on failure nothing is left at `path` or beside it.
 */
export async function writeOutput(path: string, bytes: Uint8Array): Promise<void> {
  const temp = join(dirname(path), `.${basename(path)}.${randomBytes(4).toString('hex')}.tmp`);
  try {
    await writeFile(temp, bytes, { flag: 'wx' });
    await rename(temp, path);
  } catch (e) {
    await rm(temp, { force: true });
    throw new CliError(`${path}: cannot write: ${reason(e)}`);
  }
}
