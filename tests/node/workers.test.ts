// The worker pool on the real wasm build in Node's worker_threads: marked files, extract reports
// and marked positions are bit-identical to the single-threaded library at 1 to 4 workers (the
// patch bases solved across the pool); progress, abort (workers replaced), core errors, transfer
// and terminate behave as documented. Also prints embed/informed timings for the bunny.

import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { isMainThread } from 'node:worker_threads';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  embedFile,
  extractFile,
  MeshmarkError,
  type EmbedResult,
  type MeshFile,
} from '../../web/lib/index.js';
import { loadCore } from '../../web/lib/loader.js';
import { benchWorkers } from '../../web/lib/workers/bench.js';
import {
  createMeshmarkWorker,
  type MeshmarkWorker,
  type MeshmarkWorkerOptions,
} from '../../web/lib/workers/index.js';
import { readObj } from '../helpers/convert.js';
import { glbToGltf } from '../helpers/gltf.js';
import { malformedFiles } from '../helpers/malformed.js';
import { fixture, root } from '../helpers/paths.js';

// The workers run the built worker script (a worker cannot run TypeScript source); the calling
// side is the source, as in the other library tests.
const builtWorker = join(root, 'dist', 'lib', 'workers', 'worker.js');
const workerUrl = pathToFileURL(builtWorker);
const KEY = 'worker key';
const MESSAGE = 'buyer42';

/** A fresh copy of a fixture, in an ArrayBuffer of its own (so it can be transferred). */
const read = (name: string): Uint8Array => new Uint8Array(readFileSync(fixture(name)));

const pools: MeshmarkWorker[] = [];
function pool(options: MeshmarkWorkerOptions = {}): MeshmarkWorker {
  const p = createMeshmarkWorker({ workerUrl, ...options });
  pools.push(p);
  return p;
}

/** Awaits `work` and returns the MeshmarkError it must fail with. */
async function failure(work: Promise<unknown>): Promise<MeshmarkError> {
  const error: unknown = await work.then(
    () => undefined,
    (e: unknown) => e,
  );
  expect(error).toBeInstanceOf(MeshmarkError);
  return error as MeshmarkError;
}

beforeAll(() => {
  if (!existsSync(builtWorker))
    throw new Error(`${builtWorker} is missing: run npm run build first`);
});

afterAll(() => {
  for (const p of pools) p.terminate();
});

/** The single-threaded library's answers for one fixture: the reference every pool must match. */
interface Reference {
  marked: EmbedResult;
  informed: unknown;
  blind: unknown;
}

async function reference(name: string, withBlind: boolean): Promise<Reference> {
  const marked = await embedFile(read(name), name, { key: KEY, message: MESSAGE });
  const original = { bytes: read(name), name };
  const informed = await extractFile(marked.bytes, name, { key: KEY, message: MESSAGE, original });
  const blind = withBlind
    ? await extractFile(marked.bytes, name, { key: KEY, message: MESSAGE })
    : undefined;
  return { marked, informed, blind };
}

describe.each([
  { name: 'cow.obj', sizes: [1, 2, 4], withBlind: true },
  { name: 'stanford-bunny.obj', sizes: [1, 3], withBlind: false },
])('$name through the pool is bit-identical to one thread', ({ name, sizes, withBlind }) => {
  let ref: Reference;
  beforeAll(async () => {
    ref = await reference(name, withBlind);
  });

  it.each(sizes)(
    'at %i workers: marked bytes, embed report, informed and blind reports',
    async (n) => {
      const p = pool({ workers: n });
      const marked = await p.embedFile(read(name), name, { key: KEY, message: MESSAGE });
      expect(marked.report).toEqual(ref.marked.report);
      expect(marked.files.map((f) => f.name)).toEqual(ref.marked.files.map((f) => f.name));
      expect(Buffer.from(marked.bytes).equals(Buffer.from(ref.marked.bytes))).toBe(true);
      const informed = await p.extractFile(marked.bytes.slice(), name, {
        key: KEY,
        message: MESSAGE,
        original: { bytes: read(name), name },
      });
      expect(informed).toEqual(ref.informed);
      expect(informed.detected).toBe(true);
      if (withBlind) {
        const blind = await p.extractFile(marked.bytes, name, { key: KEY, message: MESSAGE });
        expect(blind).toEqual(ref.blind);
      }
      p.terminate();
    },
  );
});

describe('positions given as arrays', () => {
  const cow = readObj(fixture('cow.obj'));
  const positions = (): Float64Array => new Float64Array(cow.positions.flat());
  const indices = (): Uint32Array => new Uint32Array(cow.triangles.flat());

  it('embedPositions and extractPositions (informed, blind) match the core at 2 workers', async () => {
    const core = await loadCore();
    const out = core.embedMesh(positions(), indices(), KEY, MESSAGE);
    const expected = out.takePositions();
    const expectedReport: unknown = JSON.parse(out.report);
    out.free();
    const p = pool({ workers: 2 });
    const marked = await p.embedPositions(positions(), indices(), { key: KEY, message: MESSAGE });
    expect(marked.report).toEqual(expectedReport);
    expect(Buffer.from(marked.positions.buffer).equals(Buffer.from(expected.buffer))).toBe(true);
    const informed = await p.extractPositions(marked.positions.slice(), indices(), {
      key: KEY,
      message: MESSAGE,
      original: { positions: positions(), indices: indices() },
    });
    const json = core.extractMesh(expected, indices(), KEY, positions(), indices(), MESSAGE);
    expect(informed).toEqual(JSON.parse(json));
    const blind = await p.extractPositions(marked.positions, indices(), {
      key: KEY,
      message: MESSAGE,
    });
    expect(blind).toEqual(
      JSON.parse(core.extractMesh(expected, indices(), KEY, null, null, MESSAGE)),
    );
    expect(blind.detected).toBe(true);
  });

  it('refuses arrays of the wrong type before any worker runs', async () => {
    const p = pool();
    const bad = p.embedPositions(new Float32Array(9) as unknown as Float64Array, indices(), {
      key: KEY,
      message: MESSAGE,
    });
    expect((await failure(bad)).code).toBe('INVALID_ARGUMENT');
  });
});

describe('glTF compression through the pool', () => {
  it('re-compresses the output and decodes a compressed input as the library does', async () => {
    const p = pool({ workers: 2 });
    const options = { key: KEY, message: MESSAGE, recompress: 'meshopt' as const };
    const ref = await embedFile(read('Duck.glb'), 'Duck.glb', options);
    const got = await p.embedFile(read('Duck.glb'), 'Duck.glb', options);
    expect(got.report).toEqual(ref.report);
    expect(Buffer.from(got.bytes).equals(Buffer.from(ref.bytes))).toBe(true);
    // The re-compressed copy is now a compressed input: decoded first, with the same warning.
    const plain = { key: KEY, message: 'again' };
    const refAgain = await embedFile(ref.bytes.slice(), 'Duck.glb', plain);
    const again = await p.embedFile(ref.bytes.slice(), 'Duck.glb', plain);
    expect(again.report.warnings[0]).toMatch(/EXT_meshopt_compression/);
    expect(again.report).toEqual(refAgain.report);
    expect(Buffer.from(again.bytes).equals(Buffer.from(refAgain.bytes))).toBe(true);
  });
});

describe('a .gltf with an external buffer through the pool', () => {
  /** Duck.glb as a .gltf and its Duck0.bin, fresh each time (the pool may detach them). */
  const duck = (): { bytes: Uint8Array; name: string; siblings: MeshFile[] } => {
    const { gltf, bin } = glbToGltf(read('Duck.glb'), 'Duck0.bin');
    return { bytes: gltf, name: 'Duck.gltf', siblings: [{ name: 'Duck0.bin', bytes: bin }] };
  };

  it('embeds with its sibling and reads informed against an original with siblings', async () => {
    const options = { key: KEY, message: MESSAGE };
    const a = duck();
    const ref = await embedFile(a.bytes, a.name, { ...options, siblings: a.siblings });
    const p = pool({ workers: 2 });
    const b = duck();
    const got = await p.embedFile(b.bytes, b.name, { ...options, siblings: b.siblings });
    expect(got.files.map((f) => f.name)).toEqual(ref.files.map((f) => f.name));
    expect(got.files).toHaveLength(2);
    got.files.forEach((f, i) =>
      expect(Buffer.from(f.bytes).equals(Buffer.from(ref.files[i]!.bytes))).toBe(true),
    );
    const [main, ...buffers] = ref.files;
    const suspect = { ...options, siblings: buffers, transfer: false };
    const expected = await extractFile(main!.bytes, main!.name, { ...suspect, original: duck() });
    const report = await p.extractFile(main!.bytes, main!.name, { ...suspect, original: duck() });
    expect(report).toEqual(expected);
    expect(report).toMatchObject({ detected: true, bitErrors: 0, evidence: 'informed' });
  });
});

describe('progress, abort, errors, transfer', () => {
  it('reports spectra per patch, then mark and write, on the calling thread', async () => {
    const p = pool({ workers: 2 });
    const seen: { phase: string; done: number; total: number; main: boolean }[] = [];
    const { report } = await p.embedFile(read('cow.obj'), 'cow.obj', {
      key: KEY,
      message: MESSAGE,
      onProgress: ({ phase, done, total }) => seen.push({ phase, done, total, main: isMainThread }),
    });
    expect(seen.every((s) => s.main)).toBe(true);
    const phases = [...new Set(seen.map((s) => s.phase))];
    expect(phases).toEqual(['spectra', 'mark', 'write']);
    const spectra = seen.filter((s) => s.phase === 'spectra');
    expect(spectra.at(-1)).toMatchObject({ done: report.patches, total: report.patches });
    expect(spectra.every((s, i) => i === 0 || s.done >= spectra[i - 1]!.done)).toBe(true);
  });

  it.each([1, 2])(
    'abort mid-embed at %i workers rejects with ABORTED; the pool then works again',
    async (n) => {
      const p = pool({ workers: n });
      const abort = new AbortController();
      const started = p.embedFile(read('stanford-bunny.obj'), 'stanford-bunny.obj', {
        key: KEY,
        message: MESSAGE,
        signal: abort.signal,
        onProgress: ({ phase, done }) => {
          if (phase === 'spectra' && done >= 2) abort.abort();
        },
      });
      const error = await failure(started);
      expect(error.code).toBe('ABORTED');
      const ref = await embedFile(read('cow.obj'), 'cow.obj', { key: KEY, message: MESSAGE });
      const again = await p.embedFile(read('cow.obj'), 'cow.obj', { key: KEY, message: MESSAGE });
      expect(Buffer.from(again.bytes).equals(Buffer.from(ref.bytes))).toBe(true);
    },
  );

  it('an already aborted signal rejects without running; a queued call aborts in the queue', async () => {
    const p = pool({ workers: 2 });
    const signal = AbortSignal.abort();
    const early = p.extractFile(read('cow.obj'), 'cow.obj', { key: KEY, signal });
    expect((await failure(early)).code).toBe('ABORTED');
    const abort = new AbortController();
    const first = p.extractFile(read('cow.obj'), 'cow.obj', { key: KEY });
    const queued = p.extractFile(read('cow.obj'), 'cow.obj', { key: KEY, signal: abort.signal });
    abort.abort();
    expect((await failure(queued)).code).toBe('ABORTED');
    expect((await first).evidence).toBe('blind');
  });

  it('a progress callback that throws fails its call, not the pool', async () => {
    const p = pool({ workers: 2 });
    const boom = p.extractFile(read('cow.obj'), 'cow.obj', {
      key: KEY,
      onProgress: () => {
        throw new MeshmarkError('INVALID_ARGUMENT', 'stop here');
      },
    });
    expect((await failure(boom)).message).toBe('stop here');
    expect((await p.extractFile(read('cow.obj'), 'cow.obj', { key: KEY })).detected).toBe(false);
  });

  it.each(malformedFiles().slice(0, 3))(
    '$what arrives as a MeshmarkError $code from the workers',
    async (bad) => {
      const p = pool({ workers: 2 });
      const options = { key: KEY, message: MESSAGE, transfer: false };
      expect((await failure(p.embedFile(bad.bytes, bad.name, options))).code).toBe(bad.code);
      expect((await failure(p.extractFile(bad.bytes, bad.name, options))).code).toBe(bad.code);
    },
  );

  it('bad options are refused as INVALID_ARGUMENT', async () => {
    const p = pool();
    const options = { key: KEY, message: MESSAGE, strength: Number.NaN };
    expect((await failure(p.embedFile(read('cow.obj'), 'cow.obj', options))).code).toBe(
      'INVALID_ARGUMENT',
    );
    expect(() => createMeshmarkWorker({ workers: 0 })).toThrow(MeshmarkError);
  });

  it('transfers input buffers by default (detached after) and copies with transfer: false', async () => {
    const p = pool();
    const moved = read('cow.obj');
    await p.extractFile(moved, 'cow.obj', { key: KEY });
    expect(moved.byteLength).toBe(0);
    const kept = read('cow.obj');
    const length = kept.byteLength;
    await p.extractFile(kept, 'cow.obj', { key: KEY, transfer: false });
    expect(kept.byteLength).toBe(length);
    // A view into a larger buffer is copied, never detaching the rest of that buffer.
    const whole = read('cow.obj');
    const view = whole.subarray(0, whole.length);
    const wider = new Uint8Array(whole.length + 8);
    wider.set(view);
    const part = wider.subarray(0, whole.length);
    await p.extractFile(part, 'cow.obj', { key: KEY });
    expect(wider.byteLength).toBe(whole.length + 8);
  });

  it('runs concurrent calls one after another, each right', async () => {
    const p = pool({ workers: 2 });
    const [a, b] = await Promise.all([
      p.embedFile(read('cow.obj'), 'cow.obj', { key: KEY, message: 'first' }),
      p.embedFile(read('cow.obj'), 'cow.obj', { key: KEY, message: 'second' }),
    ]);
    expect(a.report.payload).not.toBe(b.report.payload);
    const read1 = await extractFile(a.bytes, 'cow.obj', { key: KEY, message: 'first' });
    const read2 = await extractFile(b.bytes, 'cow.obj', { key: KEY, message: 'second' });
    expect([read1.bitErrors, read2.bitErrors]).toEqual([0, 0]);
  });

  it('loads the wasm given as bytes (compiled once, shared); a bad one fails as INTERNAL', async () => {
    const wasm = readFileSync(join(root, 'dist', 'wasm', 'meshmark_bg.wasm'));
    const p = pool({ workers: 2, wasm });
    await p.ready();
    expect((await p.extractFile(read('cow.obj'), 'cow.obj', { key: KEY })).evidence).toBe('blind');
    const broken = pool({ workers: 2, wasm: new Uint8Array([0, 97, 115, 109, 9, 9]) });
    const error = await failure(broken.extractFile(read('cow.obj'), 'cow.obj', { key: KEY }));
    expect(error.code).toBe('INTERNAL');
    expect(error.message).toMatch(/could not load the meshmark wasm module/);
  });

  it('after terminate, calls reject with ABORTED', async () => {
    const p = pool({ workers: 2 });
    await p.ready();
    p.terminate();
    expect((await failure(p.extractFile(read('cow.obj'), 'cow.obj', { key: KEY }))).code).toBe(
      'ABORTED',
    );
  });

  it('the built package finds its own worker script (no workerUrl)', async () => {
    const built = (await import(
      pathToFileURL(join(root, 'dist', 'lib', 'workers', 'index.js')).href
    )) as typeof import('../../web/lib/workers/index.js');
    const p = built.createMeshmarkWorker({ workers: 2 });
    pools.push(p);
    const marked = await embedFile(read('cow.obj'), 'cow.obj', { key: KEY, message: MESSAGE });
    const report = await p.extractFile(marked.bytes, 'cow.obj', { key: KEY, message: MESSAGE });
    expect(report.bitErrors).toBe(0);
  });
});

describe('timings (printed, not asserted)', () => {
  it('bunny embed and informed extract at 1, 2 and 4 workers', async () => {
    const rows = await benchWorkers(read('stanford-bunny.obj'), 'stanford-bunny.obj', {
      workerUrl,
      workers: [1, 2, 4],
      repeat: 1,
    });
    console.table(rows);
    expect(rows.every((r) => r.identical)).toBe(true);
  });
});
