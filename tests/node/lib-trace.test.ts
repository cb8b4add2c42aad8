// Tracing through the library on the real wasm build: prepared copies marked for recipients
// (embedFile({ recipient })) carry the core's derived payload; traceFile names the leaker of a
// copy read against the original, as the worker pool's traceFile does (same trace); a list of
// own messages and bad options behave as documented.

import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  attackFile,
  extractFile,
  MeshmarkError,
  parseRecipients,
  prepareFile,
  recipientMessage,
  traceFile,
  traceReport,
  type PreparedMesh,
  type Recipient,
} from '../../web/lib/index.js';
import { createMeshmarkWorker } from '../../web/lib/workers/index.js';
import { fixture, root } from '../helpers/paths.js';

const key = 'library shop';
const cow = new Uint8Array(readFileSync(fixture('cow.obj')));
const original = { bytes: cow, name: 'cow.obj' };
const ids = Array.from({ length: 12 }, (_, i) => `client-${i}`);
const list: Recipient[] = ids.map((id, i) => ({ id, line: i + 2 }));
const builtWorker = join(root, 'dist', 'lib', 'workers', 'worker.js');
let prepared: PreparedMesh;
const copies = new Map<string, Uint8Array>();

beforeAll(async () => {
  prepared = await prepareFile(cow, 'cow.obj');
  for (const id of ['client-3', 'client-8']) {
    const { bytes, report } = prepared.embedFile({ key, recipient: id });
    expect(`hex:${report.payload}`).toBe(await recipientMessage(key, id));
    copies.set(id, bytes);
  }
});
afterAll(() => prepared?.dispose());

describe('traceFile', () => {
  it('names the recipient of a leaked copy under noise, informed, and nobody else', async () => {
    const leak = await attackFile(copies.get('client-3')!, 'cow.obj', {
      attack: 'noise',
      level: 0.1,
    });
    const found = await traceFile(leak.bytes, 'cow.obj', { key, original, recipients: list });
    expect(found.evidence).toBe('informed');
    expect(found.soft?.layer).toBe('informed');
    expect(found.trace).toMatchObject({ named: ['client-3'], recipients: 12 });
    expect(found.trace.results.filter((r) => r.named)).toHaveLength(1);
    // The same as tracing the report afterwards.
    const again = await traceReport(found, list, { key });
    expect(again).toEqual(found.trace);
  });

  it('the worker pool traces as the library does', async () => {
    expect(existsSync(builtWorker)).toBe(true);
    const pool = createMeshmarkWorker({ workerUrl: pathToFileURL(builtWorker) });
    try {
      const suspect = copies.get('client-8')!;
      const opts = { key, recipients: list, transfer: false };
      const inPool = await pool.traceFile(suspect, 'cow.obj', { ...opts, original });
      const here = await traceFile(suspect, 'cow.obj', { ...opts, original });
      expect(inPool.trace).toEqual(here.trace);
      expect(inPool.trace.named).toEqual(['client-8']);
      const blind = await pool.traceFile(suspect, 'cow.obj', opts);
      expect(blind.trace).toMatchObject({ evidence: 'blind', named: ['client-8'] });
      const bad = await pool
        .traceFile(suspect, 'cow.obj', { key, recipients: 'x' as unknown as Recipient[] })
        .catch((e: unknown) => e);
      expect(bad).toMatchObject({ code: 'INVALID_ARGUMENT' });
    } finally {
      pool.terminate();
    }
  });

  it('own messages are named when read exactly, with the warning about them', async () => {
    const own = await parseRecipients('id,message\nann,ann\nben,hex:00000000000000b0\n');
    const { bytes } = prepared.embedFile({ key, recipient: own[1]! });
    const found = await traceFile(bytes, 'cow.obj', { key, recipients: own });
    expect(found.payload).toBe('00000000000000b0');
    expect(found.trace.named).toEqual(['ben']);
    expect(found.trace.warnings[0]).toMatch(/message of their own/);
  });

  it('refuses message and recipient together, and a bad level', async () => {
    expect(() =>
      prepared.embedFile({ key, recipient: 'x', message: 'y' } as unknown as Parameters<
        PreparedMesh['embedFile']
      >[0]),
    ).toThrow(MeshmarkError);
    const report = await extractFile(copies.get('client-3')!, 'cow.obj', { key });
    await expect(traceReport(report, list, { key, level: 0 })).rejects.toMatchObject({
      code: 'INVALID_ARGUMENT',
    });
  });
});
