// The command line's file I/O: reading inputs with messages that name the file, and writing the
// output through a temp file in the same folder plus rename, so a failure leaves no output.

import { randomBytes } from 'node:crypto';
import { readFile, rename, rm, writeFile } from 'node:fs/promises';
import { basename, dirname, join, resolve } from 'node:path';
import type { MeshFile } from '../lib/index.js';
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
 * The files a `.gltf` at `path` refers to for its buffers (relative URIs, read from its
 * folder), named as the URIs say. A missing one is left out: the core then names it.
 */
export async function readSiblings(path: string, bytes: Uint8Array): Promise<MeshFile[]> {
  if (!path.toLowerCase().endsWith('.gltf')) return [];
  let uris: string[];
  try {
    const json = JSON.parse(new TextDecoder().decode(bytes)) as { buffers?: { uri?: unknown }[] };
    uris = (json.buffers ?? [])
      .map((b) => b.uri)
      .filter((u): u is string => typeof u === 'string' && !/^[a-z][a-z0-9+.-]*:/i.test(u));
  } catch {
    return []; // not JSON: the core says what is wrong with it
  }
  const files: MeshFile[] = [];
  for (const uri of new Set(uris)) {
    let name: string;
    try {
      name = decodeURIComponent(uri);
    } catch {
      name = uri;
    }
    const file = join(dirname(path), name);
    try {
      files.push({ name, bytes: new Uint8Array(await readFile(file)) });
    } catch (e) {
      if ((e as NodeJS.ErrnoException).code === 'ENOENT') continue;
      throw new CliError(`${file}: cannot read: ${reason(e)}`);
    }
  }
  return files;
}

/**
 * Writes several files all or nothing: each into a temp file beside it, then all renamed. If
 * any step fails, the temp files and the outputs already renamed are removed.
 */
export async function writeOutputs(files: { path: string; bytes: Uint8Array }[]): Promise<void> {
  const temps = files.map((f) =>
    join(dirname(f.path), `.${basename(f.path)}.${randomBytes(4).toString('hex')}.tmp`),
  );
  const renamed: string[] = [];
  let current = files[0]?.path ?? '';
  try {
    for (const [i, f] of files.entries()) {
      current = f.path;
      await writeFile(temps[i]!, f.bytes, { flag: 'wx' });
    }
    for (const [i, f] of files.entries()) {
      current = f.path;
      await rename(temps[i]!, f.path);
      renamed.push(f.path);
    }
  } catch (e) {
    await Promise.all([...temps, ...renamed].map((t) => rm(t, { force: true })));
    throw new CliError(`${current}: cannot write: ${reason(e)}`);
  }
}

/** Whether two paths name the same file (by absolute path). */
export function samePath(a: string, b: string): boolean {
  return resolve(a) === resolve(b);
}
