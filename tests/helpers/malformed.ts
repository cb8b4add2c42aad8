// Broken mesh files a user might drop, written fresh into a temp folder: each names the problem
// it has and the error code the core must answer with.

import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { CoreErrorCode } from '../../web/lib/index.js';
import { fixture } from './paths.js';

export interface Malformed {
  what: string;
  name: string;
  bytes: Uint8Array;
  code: CoreErrorCode;
  /** Something the error message must mention. */
  mentions: RegExp;
}

/** spot.obj cut off in the middle of a vertex line, as by an interrupted download. */
function truncatedSpot(): Uint8Array {
  const text = readFileSync(fixture('spot.obj'), 'utf8');
  const at = text.indexOf('\nv ', text.length / 3);
  const cut = text.slice(0, at + 1) + 'v 0.125 ';
  return new TextEncoder().encode(cut);
}

const text = (s: string): Uint8Array => new TextEncoder().encode(s);

export function malformedFiles(): Malformed[] {
  return [
    {
      what: 'a face index past the last vertex',
      name: 'bad-index.obj',
      bytes: text('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n'),
      code: 'INDEX_OUT_OF_RANGE',
      mentions: /vertex 99/,
    },
    {
      what: 'a truncated file',
      name: 'truncated.obj',
      bytes: truncatedSpot(),
      code: 'PARSE',
      mentions: /line \d+/,
    },
    {
      what: 'an empty file',
      name: 'empty.obj',
      bytes: new Uint8Array(0),
      code: 'PARSE',
      mentions: /empty/,
    },
    {
      what: 'vertices but no faces',
      name: 'points.obj',
      bytes: text('v 0 0 0\nv 1 0 0\nv 0 1 0\n'),
      code: 'NO_FACES',
      mentions: /triangle/,
    },
    {
      what: 'an unknown extension',
      name: 'model.xyz',
      bytes: text('0 0 0\n1 0 0\n0 1 0\n'),
      code: 'UNKNOWN_FORMAT',
      mentions: /\.xyz/,
    },
    {
      what: 'a NaN coordinate',
      name: 'nan.obj',
      bytes: text('v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n'),
      code: 'NON_FINITE',
      mentions: /vertex 2/,
    },
  ];
}

/** Writes every malformed file into a new temp folder; returns the folder. */
export function writeMalformed(files: Malformed[]): string {
  const dir = mkdtempSync(join(tmpdir(), 'meshmark-bad-'));
  for (const f of files) writeFileSync(join(dir, f.name), f.bytes);
  return dir;
}
