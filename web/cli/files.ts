// The command line's file I/O: reading inputs with messages that name the file, and writing the
// outputs through temp files in the same folder plus renames, so a failure leaves no output.

import { randomBytes } from 'node:crypto';
import { mkdir, readFile, rename, rm, rmdir, writeFile } from 'node:fs/promises';
import { basename, dirname, join, resolve } from 'node:path';
import { parseRecipients, type MeshFile, type Recipient } from '../lib/index.js';
import { blame, CliError } from './failure.js';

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
 * Reads and checks a recipients list, a CSV or a batch's manifest (`key` tells an old manifest's
 * derived payloads from own messages); its problems are CliErrors naming `path` and the line.
 */
export async function readRecipients(
  path: string,
  key?: string,
): Promise<{ recipients: Recipient[]; bytes: Uint8Array }> {
  const bytes = await readInput(path);
  let text: string;
  try {
    text = new TextDecoder('utf-8', { fatal: true }).decode(bytes);
  } catch {
    throw new CliError(`${path}: is not UTF-8 text (save the CSV as UTF-8)`);
  }
  return { recipients: await blame(path, parseRecipients(text, { key })), bytes };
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
 * Files written all or nothing, as they come: `add` writes each into a temp file beside its
 * path, `commit` renames them all into place, `abort` (or a failed step) removes the temp files
 * and whatever was already renamed, and the folders `add` created. Errors are CliErrors naming
 * the file.
 */
export class StagedFiles {
  private readonly staged: { temp: string; path: string }[] = [];
  private readonly renamed: string[] = [];
  private readonly createdDirs: string[] = [];

  /** Writes `bytes` to a temp file beside `path`, creating its folder (and parents) if asked. */
  async add(path: string, bytes: Uint8Array, options: { mkdir?: boolean } = {}): Promise<void> {
    const temp = join(dirname(path), `.${basename(path)}.${randomBytes(4).toString('hex')}.tmp`);
    try {
      if (options.mkdir === true) {
        // mkdir -p reports the topmost folder it made; remember each one, deepest first.
        const first = await mkdir(dirname(path), { recursive: true });
        if (first !== undefined) {
          for (let dir = resolve(dirname(path)); ; dir = dirname(dir)) {
            this.createdDirs.push(dir);
            if (dir === resolve(first) || dir === dirname(dir)) break;
          }
        }
      }
      this.staged.push({ temp, path });
      await writeFile(temp, bytes, { flag: 'wx' });
    } catch (e) {
      await this.abort();
      throw new CliError(`${path}: cannot write: ${reason(e)}`);
    }
  }

  /** Renames every staged file into place. */
  async commit(): Promise<void> {
    let current = '';
    try {
      for (const { temp, path } of this.staged) {
        current = path;
        await rename(temp, path);
        this.renamed.push(path);
      }
    } catch (e) {
      await this.abort();
      throw new CliError(`${current}: cannot write: ${reason(e)}`);
    }
    this.staged.length = 0;
    this.renamed.length = 0;
  }

  /** Removes what was staged or renamed so far, then the folders created for it (if empty). */
  async abort(): Promise<void> {
    await Promise.all(
      [...this.staged.map((s) => s.temp), ...this.renamed].map((t) => rm(t, { force: true })),
    );
    this.staged.length = 0;
    this.renamed.length = 0;
    for (const dir of this.createdDirs) await rmdir(dir).catch(() => undefined); // if empty
    this.createdDirs.length = 0;
  }
}

/**
 * Writes several files all or nothing: each into a temp file beside it, then all renamed. If
 * any step fails, the temp files and the outputs already renamed are removed.
 */
export async function writeOutputs(files: { path: string; bytes: Uint8Array }[]): Promise<void> {
  const staged = new StagedFiles();
  for (const f of files) await staged.add(f.path, f.bytes);
  await staged.commit();
}

/** Whether two paths name the same file (by absolute path). */
export function samePath(a: string, b: string): boolean {
  return resolve(a) === resolve(b);
}
