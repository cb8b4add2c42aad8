// A 16-million-vertex mesh through the real wasm build: more than the robust scheme can hold in
// WebAssembly's 4 GB even through its proxy (15 M file vertices), so the core must refuse it with
// TOO_LARGE (naming the count and the limit) after reading it, within memory, instead of running
// out of memory halfway. Scans under the limit are marked: crate/tests/big_scan.rs, and
// `npm run bench` for 5 M and 10 M vertices in Node and Chromium.

import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { scanMesh } from '../../scripts/subdivide.mjs';
import { embedFile, extractFile, MeshmarkError, wasmMemoryBytes } from '../../web/lib/index.js';
import { fixture } from '../helpers/paths.js';

/** A binary PLY ribbon: two rows of `n / 2` vertices joined by triangles, a valid surface. */
function ribbon(n: number): Uint8Array {
  const half = n / 2;
  const faces = 2 * (half - 1);
  const header = new TextEncoder().encode(
    `ply\nformat binary_little_endian 1.0\nelement vertex ${n}\nproperty float x\nproperty float y\n` +
      `property float z\nelement face ${faces}\nproperty list uchar int vertex_indices\nend_header\n`,
  );
  const bytes = new Uint8Array(header.length + n * 12 + faces * 13);
  bytes.set(header);
  const view = new DataView(bytes.buffer);
  let at = header.length;
  for (let row = 0; row < 2; row++) {
    for (let i = 0; i < half; i++) {
      view.setFloat32(at, i, true);
      view.setFloat32(at + 4, row, true);
      view.setFloat32(at + 8, Math.sin(i * 0.37) * 0.1, true);
      at += 12;
    }
  }
  for (let i = 0; i < half - 1; i++) {
    for (const tri of [
      [i, i + 1, half + i],
      [i + 1, half + i + 1, half + i],
    ]) {
      bytes[at] = 3;
      view.setInt32(at + 1, tri[0] ?? 0, true);
      view.setInt32(at + 5, tri[1] ?? 0, true);
      view.setInt32(at + 9, tri[2] ?? 0, true);
      at += 13;
    }
  }
  return bytes;
}

describe('a 16-million-vertex mesh', () => {
  it('is refused as too large for the wasm build, within memory', async () => {
    const file = ribbon(16_000_000);
    const error = await embedFile(file, 'scan.ply', { key: 'k', message: 'big' }).catch(
      (e: unknown) => e,
    );
    expect(error).toBeInstanceOf(MeshmarkError);
    expect((error as MeshmarkError).code).toBe('TOO_LARGE');
    expect((error as MeshmarkError).message).toMatch(/16000000 vertices.*\(15000000\)/);
    // The file (608 MB) handed in, the reader's copy of it and the parsed mesh, and no more.
    expect(wasmMemoryBytes()).toBeLessThan(2.5 * 2 ** 30);
  }, 120_000);
});

describe('a 2.2-million-vertex scan', () => {
  it('is marked through its proxy and read back against its original, not blind', async () => {
    // The bunny split 64 ways with noise (crate/src/bin/scan.rs), cached in the temp folder.
    const path = scanMesh(fixture('stanford-bunny.obj'), 8);
    const bytes = new Uint8Array(readFileSync(path));
    const options = { key: 'scan key', message: 'buyer007' };
    const { bytes: marked, report } = await embedFile(bytes, 'scan.ply', options);
    expect(report.vertices).toBeGreaterThan(1_500_000);
    expect(report.weldedVertices).toBeLessThan(600_000);
    expect(report.mrmsPercent).toBeLessThanOrEqual(0.0086);
    expect(report.hausdorffPercent).toBeLessThanOrEqual(0.1);
    expect(report.warnings.join(' ')).toMatch(/proxy/);
    const informed = await extractFile(marked, 'scan.ply', {
      ...options,
      original: { bytes, name: 'scan.ply' },
    });
    expect(informed).toMatchObject({ detected: true, bitErrors: 0, messageFound: true });
    const unmarked = await extractFile(bytes, 'scan.ply', {
      ...options,
      original: { bytes, name: 'scan.ply' },
    });
    expect(unmarked.detected).toBe(false);
    const blind = await extractFile(marked, 'scan.ply', options);
    expect(blind.detected).toBe(false);
  }, 300_000);
});
