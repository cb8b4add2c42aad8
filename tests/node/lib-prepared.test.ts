// The prepared mesh: many marked copies from one read (the same bytes embedFile writes, each copy
// after the first without the spectral work), suspects read against it, compressed input decoded
// first, disposal; and onProgress on embedFile/extractFile.

import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  embedFile,
  extractFile,
  MeshmarkError,
  prepareFile,
  prepareMesh,
  embedPositions,
  type Progress,
} from '../../dist/lib/index.js';
import { compressed } from '../helpers/gltf.js';
import { fixture } from '../helpers/paths.js';
import { objArrays } from '../helpers/three.js';

const key = 'prepared passphrase';
const spotBytes = new Uint8Array(readFileSync(fixture('spot.obj')));
const duckBytes = new Uint8Array(readFileSync(fixture('Duck.glb')));

describe('prepareFile', () => {
  it('marks copies byte for byte as embedFile does, the later ones faster', async () => {
    const prepared = await prepareFile(spotBytes, 'spot.obj');
    try {
      expect(prepared.scheme).toBe('robust');
      const seconds: number[] = [];
      const copies = [];
      for (const message of ['alice', 'bob', 'carol']) {
        const t = performance.now();
        copies.push(prepared.embedFile({ key, message, outputName: `spot.${message}.obj` }));
        seconds.push((performance.now() - t) / 1000);
      }
      console.log(`spot.obj copies: ${seconds.map((s) => s.toFixed(3)).join(' s, ')} s`);
      expect(Math.max(seconds[1]!, seconds[2]!)).toBeLessThan(seconds[0]! / 2);
      const alone = await embedFile(spotBytes, 'spot.obj', { key, message: 'bob' });
      expect(copies[1]!.bytes).toEqual(alone.bytes);
      expect(copies[1]!.report).toEqual(alone.report);
      expect(copies[1]!.files[0]!.name).toBe('spot.bob.obj');
      expect(prepared.patches).toBe(alone.report.patches);
      expect(prepared.weldedVertices).toBe(alone.report.weldedVertices);

      // Suspects read against the prepared original, as extractFile reads them.
      for (const [i, message] of ['alice', 'bob', 'carol'].entries()) {
        const found = await prepared.extractFile(copies[i]!.bytes, 'suspect.obj', { key, message });
        expect(found).toMatchObject({
          message,
          detected: true,
          bitErrors: 0,
          evidence: 'informed',
        });
      }
      const viaFile = await extractFile(copies[0]!.bytes, 'suspect.obj', {
        key,
        original: { bytes: spotBytes, name: 'spot.obj' },
      });
      expect(await prepared.extractFile(copies[0]!.bytes, 'suspect.obj', { key })).toEqual(viaFile);
    } finally {
      prepared.dispose();
    }
  });

  it('reads a prepared suspect blind, and refuses use after dispose', async () => {
    const marked = await embedFile(spotBytes, 'spot.obj', { key, message: 'blind' });
    const suspect = await prepareFile(marked.bytes, 'suspect.obj');
    expect(suspect.extractBlind({ key, message: 'blind' })).toMatchObject({
      message: 'blind',
      detected: true,
      evidence: 'blind',
      bitErrors: 0,
    });
    suspect.dispose();
    suspect.dispose();
    expect(() => suspect.extractBlind({ key })).toThrow(MeshmarkError);
    expect(() => suspect.patches).toThrow(/disposed/);
  });

  it('decodes a meshopt-compressed GLB first, and reads compressed suspects', async () => {
    const packed = await compressed(duckBytes, 'meshopt');
    const prepared = await prepareFile(packed, 'duck.glb');
    try {
      const { bytes, report } = prepared.embedFile({ key, message: 'packed' });
      expect(report.warnings.join(' ')).toMatch(/compressed \(EXT_meshopt_compression\)/);
      const again = await compressed(bytes, 'meshopt');
      expect(
        await prepared.extractFile(again, 'suspect.glb', { key, message: 'packed' }),
      ).toMatchObject({
        message: 'packed',
        detected: true,
        bitErrors: 0,
      });
    } finally {
      prepared.dispose();
    }
  });

  it('gives file errors their codes', async () => {
    const code = (p: Promise<unknown>) =>
      p.then(
        () => 'resolved',
        (e: unknown) => (e instanceof MeshmarkError ? e.code : 'other'),
      );
    expect(await code(prepareFile(new TextEncoder().encode('v 0 0 0\n'), 'x.obj'))).toBe(
      'NO_FACES',
    );
    expect(await code(prepareFile(new TextEncoder().encode('hello'), 'x.zzz'))).toBe(
      'UNKNOWN_FORMAT',
    );
    expect(await code(prepareFile('spot' as never, 'spot.obj'))).toBe('INVALID_ARGUMENT');
  });
});

it('prepareMesh marks arrays as embedPositions does', async () => {
  const spot = objArrays(fixture('spot.obj'));
  const prepared = await prepareMesh(spot.positions, spot.indices);
  try {
    const copy = prepared.embedPositions({ key, message: 'arrays' });
    const alone = await embedPositions(spot.positions, spot.indices, { key, message: 'arrays' });
    expect(copy.positions).toEqual(alone.positions);
    expect(
      prepared.extractPositions(copy.positions, spot.indices, { key, message: 'arrays' }),
    ).toMatchObject({
      detected: true,
      bitErrors: 0,
      evidence: 'informed',
    });
  } finally {
    prepared.dispose();
  }
});

describe('onProgress', () => {
  /** Checks a run's events and returns the phases in order of first appearance. */
  function phases(events: Progress[]): string[] {
    for (const e of events) {
      expect(e.done).toBeLessThanOrEqual(e.total);
      expect(e.done).toBeGreaterThanOrEqual(0);
    }
    const spectra = events.filter((e) => e.phase === 'spectra');
    expect(spectra.length).toBeGreaterThan(1);
    const last = spectra.at(-1)!;
    expect(last.done).toBe(last.total);
    // done never goes back within a phase's run
    for (let i = 1; i < spectra.length; i++) {
      expect(spectra[i]!.done).toBeGreaterThanOrEqual(spectra[i - 1]!.done);
    }
    return [...new Set(events.map((e) => e.phase))];
  }

  it('embedFile and extractFile report their phases, done ≤ total', async () => {
    const events: Progress[] = [];
    const marked = await embedFile(spotBytes, 'spot.obj', {
      key,
      message: 'progress',
      onProgress: (p) => events.push(p),
    });
    expect(phases(events)).toEqual(expect.arrayContaining(['spectra', 'mark', 'write']));
    expect(events[0]!.phase).toBe('spectra');

    const read: Progress[] = [];
    await extractFile(marked.bytes, 'spot.obj', {
      key,
      original: { bytes: spotBytes, name: 'spot.obj' },
      onProgress: (p) => read.push(p),
    });
    expect(phases(read)).toContain('registration');
    console.log(
      `spot.obj embed: ${events.length} events (${phases(events).join(', ')}); informed extract: ${read.length} (${phases(read).join(', ')})`,
    );
  });

  it('a throwing callback does not break the embed', async () => {
    const marked = await embedFile(spotBytes, 'spot.obj', {
      key,
      message: 'throws',
      onProgress: () => {
        throw new Error('listener failed');
      },
    });
    expect(marked.report.payload).toBe(
      (await embedFile(spotBytes, 'spot.obj', { key, message: 'throws' })).report.payload,
    );
  });
});
