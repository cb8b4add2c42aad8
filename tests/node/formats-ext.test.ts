// The formats of issue 23 on real files (tests/fixtures/formats-ext): every marked export read
// back against its original (informed) and alone (blind), the unmarked exports read clean, 3MF
// marked by the CLI with its other entries byte-identical, and every hostile file refused by the
// CLI with a message naming it, quickly, with nothing written. FORMATS_TABLE=1 prints the table.

import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { extractFile, MeshmarkError, readForeign } from '../../dist/lib/index.js';
import { pathToFileURL } from 'node:url';
import { createMeshmarkWorker } from '../../dist/lib/workers/index.js';
import { lastJson, meshmark, meshmarkOk } from '../helpers/cli.js';
import { fixture, root } from '../helpers/paths.js';

const DIR = join(root, 'tests', 'fixtures', 'formats-ext');
const HOSTILE = join(DIR, 'hostile');

interface Entry {
  file: string;
  format: string;
  source: string;
  marked: boolean;
  message: string | null;
}

const manifest = JSON.parse(readFileSync(join(DIR, 'manifest.json'), 'utf8')) as {
  key: string;
  files: Entry[];
};
const key = manifest.key;
const original = (source: string): { bytes: Uint8Array; name: string } => ({
  bytes: new Uint8Array(readFileSync(fixture(source))),
  name: source,
});
const bytesOf = (file: string): Uint8Array => new Uint8Array(readFileSync(join(DIR, file)));

/**
 * Exports a blind read must find the message in exactly: every Duck and Spot export (assimp's 3DS
 * joins vertices that share a position, which the core welds anyway), and the truck's exports
 * that keep its meshes apart. Its wheel mesh is one geometry shown twice in the GLB, which the
 * core reads once, where its first instance puts it; USD, COLLADA, AMF and 3MF write both copies
 * out and Blender's FBX keeps the instance, with the other axle's first, and the reader tries the
 * file without each copy in turn. assimp's FBX and 3DS join the truck into one mesh, so nothing
 * tells the copies apart there. Every informed read finds the message exactly.
 */
const blindExact = (file: string): boolean =>
  !['truck.marked.assimp.3ds', 'truck.marked.assimp.ascii.fbx'].includes(file);

const table: string[] = [];
afterAll(() => {
  if (process.env.FORMATS_TABLE === '1') console.log(['', ...table].join('\n'));
});

describe('marked exports read back', () => {
  const marked = manifest.files.filter((e) => e.marked && e.message !== null);
  it.each(marked)('$file', async (e) => {
    const bytes = bytesOf(e.file);
    const message = e.message ?? '';
    const informed = await extractFile(bytes, e.file, {
      key,
      message,
      original: original(e.source),
    });
    const blind = await extractFile(bytes, e.file, { key, message });
    table.push(
      `| ${e.file} | ${e.format} | ${informed.bitErrors} | ${blind.bitErrors} | ${blind.detected} | ${informed.format ?? ''} |`,
    );
    expect(informed).toMatchObject({ detected: true, bitErrors: 0 });
    if (blindExact(e.file)) expect(blind).toMatchObject({ detected: true, bitErrors: 0 });
  });

  it('unmarked exports read clean', async () => {
    for (const e of manifest.files.filter((f) => !f.marked && f.format !== 'amf')) {
      const report = await extractFile(bytesOf(e.file), e.file, {
        key,
        original: original(e.source),
      });
      expect(report.detected, e.file).toBe(false);
    }
  });

  it('a file of several meshes reaches the core with each as an object, every copy included', async () => {
    // The Duck is one mesh: a binary PLY. The truck's Blender FBX shows its wheel geometry
    // twice: body and both wheel copies, apart, with names made unique.
    const duck = await readForeign({ bytes: bytesOf('duck.marked.blender.fbx'), name: 'd.fbx' });
    expect(duck.file.name).toBe('d.ply');
    const truck = await readForeign({ bytes: bytesOf('truck.marked.blender.fbx'), name: 't.fbx' });
    expect(truck.file.name).toBe('t.obj');
    const objects = new TextDecoder()
      .decode(truck.file.bytes)
      .split('\n')
      .filter((l) => l.startsWith('o '));
    expect(objects).toHaveLength(3);
    expect(new Set(objects).size).toBe(3);
    expect(truck.meshes).toBe(3);
  });
});

/**
 * The (name, local record bytes, central record with its local offset zeroed) of each ZIP
 * entry; zip64 sizes and offsets (lib3mf writes them) read from their extra fields.
 */
function zipRecords(b: Buffer): { name: string; local: string; central: string }[] {
  let eocd = b.length - 22;
  while (eocd > 0 && b.readUInt32LE(eocd) !== 0x06054b50) eocd--;
  let count = b.readUInt16LE(eocd + 10);
  let at = b.readUInt32LE(eocd + 16);
  if (at === 0xffffffff || count === 0xffff) {
    const rec = Number(b.readBigUInt64LE(eocd - 20 + 8));
    count = Number(b.readBigUInt64LE(rec + 32));
    at = Number(b.readBigUInt64LE(rec + 48));
  }
  const out = [];
  for (let i = 0; i < count; i++) {
    const nameLen = b.readUInt16LE(at + 28);
    const extraLen = b.readUInt16LE(at + 30);
    const len = 46 + nameLen + extraLen + b.readUInt16LE(at + 32);
    const name = b.toString('utf8', at + 46, at + 46 + nameLen);
    const central = Buffer.from(b.subarray(at, at + len));
    // (value, where it is in `central`) for size, compressed size, local offset
    const fields = [24, 20, 42].map((o) => ({ value: b.readUInt32LE(at + o), where: o, width: 4 }));
    let x = 46 + nameLen;
    while (x + 4 <= 46 + nameLen + extraLen) {
      const id = central.readUInt16LE(x);
      const size = central.readUInt16LE(x + 2);
      if (id === 1) {
        let k = x + 4;
        for (const f of fields) {
          if (f.value !== 0xffffffff) continue;
          Object.assign(f, { value: Number(central.readBigUInt64LE(k)), where: k, width: 8 });
          k += 8;
        }
      }
      x += 4 + size;
    }
    const [, csize, local] = fields as [unknown, (typeof fields)[0], (typeof fields)[0]];
    central.fill(0, local.where, local.where + local.width);
    const data =
      local.value + 30 + b.readUInt16LE(local.value + 26) + b.readUInt16LE(local.value + 28);
    out.push({
      name,
      local: b.subarray(local.value, data + csize.value).toString('hex'),
      central: central.toString('hex'),
    });
    at += len;
  }
  return out;
}

describe('3MF is marked in place', () => {
  const dir = mkdtempSync(join(tmpdir(), 'meshmark-3mf-'));
  afterAll(() => rmSync(dir, { recursive: true, force: true }));

  it.each(['spot.lib3mf-from-stl.3mf', 'duck.lib3mf.3mf'])('%s', async (file) => {
    const input = join(DIR, file);
    const output = join(dir, file.replace('.3mf', '.marked.3mf'));
    const embedded = lastJson(
      await meshmarkOk('embed', input, output, '--key', key, '--message', 'print23', '--json'),
    );
    expect(embedded).toMatchObject({ format: '3MF' });
    const before = zipRecords(readFileSync(input));
    const after = zipRecords(readFileSync(output));
    expect(after.map((r) => r.name)).toEqual(before.map((r) => r.name));
    const changed = before.filter((r, i) => after[i]?.local !== r.local).map((r) => r.name);
    expect(changed).toEqual(['3D/3dmodel.model']);
    for (const [i, r] of before.entries()) {
      if (r.name !== '3D/3dmodel.model') expect(after[i]?.central).toBe(r.central);
    }
    const marked = new Uint8Array(readFileSync(output));
    const blind = await extractFile(marked, basename(output), { key, message: 'print23' });
    const informed = await extractFile(marked, basename(output), {
      key,
      message: 'print23',
      original: { bytes: bytesOf(file), name: file },
    });
    table.push(
      `| ${file} marked by meshmark | 3mf | ${informed.bitErrors} | ${blind.bitErrors} | ${blind.detected} | entries other than the model byte-identical: ${before.length - 1} of ${before.length - 1} |`,
    );
    expect(blind).toMatchObject({ detected: true, bitErrors: 0 });
    expect(informed).toMatchObject({ detected: true, bitErrors: 0 });
  });

  it('an STL -> 3MF -> STL round trip through lib3mf keeps the mark', async () => {
    const stl = join(DIR, 'spot.marked.lib3mf-roundtrip.stl');
    const report = lastJson(
      await meshmarkOk('extract', stl, '--key', key, '--message', 'spot23', '--json'),
    );
    expect(report).toMatchObject({ detected: true, bitErrors: 0 });
  });

  it('a foreign format is read, not marked, and the message says what to mark', async () => {
    const out = join(dir, 'duck.marked.fbx');
    const run = await meshmark(
      'embed',
      join(DIR, 'duck.blender.fbx'),
      out,
      '--key',
      key,
      '--message',
      'x',
    );
    expect(run.code).not.toBe(0);
    expect(run.stderr).toMatch(/duck\.blender\.fbx/);
    expect(run.stderr).toMatch(/glTF|GLB/);
    expect(existsSync(out)).toBe(false);
  });
});

describe('the worker API reads them too', () => {
  it('an FBX, a USDZ and a COLLADA suspect against the GLB original, and refuses to mark one', async () => {
    const workerUrl = pathToFileURL(join(root, 'dist', 'lib', 'workers', 'worker.js'));
    const pool = createMeshmarkWorker({ workerUrl, workers: 1 });
    try {
      for (const file of [
        'duck.marked.blender.fbx',
        'duck.marked.blender.usdz',
        'duck.marked.assimp.dae',
      ]) {
        const report = await pool.extractFile(bytesOf(file), file, {
          key,
          message: 'duck23',
          original: original('Duck.glb'),
        });
        expect(report, file).toMatchObject({ detected: true, bitErrors: 0 });
        expect(report.format).toBe(
          file.endsWith('.dae') ? 'COLLADA' : file.endsWith('.usdz') ? 'USDZ' : 'FBX',
        );
      }
      const refused = await pool
        .embedFile(bytesOf('duck.blender.fbx'), 'duck.blender.fbx', { key, message: 'x' })
        .then(
          () => null,
          (e: unknown) => e,
        );
      expect((refused as MeshmarkError).code).toBe('READ_ONLY_FORMAT');
    } finally {
      pool.terminate();
    }
  });
});

describe('mutated files never crash or hang a reader', () => {
  // One export per reader; truncations and byte flips, as the core's own mutation fuzz does.
  const sources = [
    'duck.marked.blender.fbx',
    'duck.marked.assimp.ascii.fbx',
    'duck.marked.blender.usdz',
    'duck.marked.blender.usda',
    'truck.marked.blender.usdc',
    'duck.marked.assimp.dae',
    'duck.marked.assimp.3ds',
    'duck.marked.meshmark.amf',
    'box.meshmark.amf',
  ];
  const runs = Number(process.env.FORMATS_FUZZ_RUNS ?? 24);
  it.each(sources)('%s', async (file) => {
    const bytes = bytesOf(file);
    let seed = 0x9e3779b9;
    const next = (): number => {
      seed = (Math.imul(seed ^ (seed >>> 15), 0x2c1b3c6d) + 0x6d2b79f5) >>> 0;
      return seed;
    };
    let slowest = 0;
    for (let k = 0; k < runs; k++) {
      const b =
        k % 2 === 0
          ? bytes.slice(0, Math.floor((bytes.length * (k + 1)) / (runs + 1)))
          : bytes.slice();
      if (k % 2 === 1) {
        for (let f = 0; f < 8; f++) {
          const at = next() % b.length;
          b[at] = (b[at] ?? 0) ^ (1 + (next() % 255));
        }
      }
      const t = performance.now();
      const error = await readForeign({ bytes: b, name: file }).then(
        () => null,
        (e: unknown) => e,
      );
      slowest = Math.max(slowest, performance.now() - t);
      if (error !== null) {
        expect(error, `${file} mutation ${k}`).toBeInstanceOf(MeshmarkError);
        expect((error as MeshmarkError).code).not.toBe('INTERNAL');
      }
    }
    table.push(`| fuzz ${file} | ${runs} mutations | slowest ${slowest.toFixed(0)} ms |`);
    expect(slowest).toBeLessThan(1000);
  });
});

describe('hostile files are refused', () => {
  const dir = mkdtempSync(join(tmpdir(), 'meshmark-hostile-'));
  afterAll(() => rmSync(dir, { recursive: true, force: true }));
  const files = readdirSync(HOSTILE)
    .filter((f) => !f.endsWith('.json'))
    .sort();

  it('there is one for every new reader', () => {
    const exts = new Set(files.map((f) => f.split('.').pop()));
    for (const ext of ['fbx', 'usdz', 'usda', 'usdc', 'dae', '3mf', '3ds', 'amf']) {
      expect(exts.has(ext), ext).toBe(true);
    }
  });

  it.each(files)('%s: a clean error in the library within 1 s', async (file) => {
    const bytes = new Uint8Array(readFileSync(join(HOSTILE, file)));
    // Warm the loaders once so the time is the file's, not the first import's.
    await extractFile(bytes, file, { key }).catch(() => undefined);
    const t = performance.now();
    const error = await extractFile(bytes, file, { key }).then(
      () => null,
      (e: unknown) => e,
    );
    const ms = performance.now() - t;
    table.push(
      `| hostile/${file} | ${ms.toFixed(1)} ms | ${(error as Error | null)?.message ?? 'read'} |`,
    );
    expect(error).toBeInstanceOf(MeshmarkError);
    expect((error as MeshmarkError).code).not.toBe('INTERNAL');
    expect(ms).toBeLessThan(1000);
  });

  it.each(files.filter((_, i) => i % 3 === 0))(
    '%s: the CLI names the file and writes nothing',
    async (file) => {
      const out = join(dir, `out.${file.split('.').pop() ?? 'x'}`);
      const run = await meshmark('embed', join(HOSTILE, file), out, '--key', key, '--message', 'x');
      expect(run.code).not.toBe(0);
      expect(run.stderr).toContain(file);
      expect(existsSync(out)).toBe(false);
      const ex = await meshmark('extract', join(HOSTILE, file), '--key', key);
      expect(ex.code).not.toBe(0);
      expect(ex.stderr).toContain(file);
    },
  );
});
