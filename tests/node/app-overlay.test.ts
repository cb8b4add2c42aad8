// The Verify overlay's placement, in Node: the transform an informed read reports, as the
// overlay turns it into a three.js matrix, puts a rotated, scaled, moved copy back onto the
// original, and agrees with the report's scale, rotation and translation.

import { readFileSync } from 'node:fs';
import { Matrix4, Vector3 } from 'three';
import { describe, expect, it } from 'vitest';
import { parseObjArrays } from '../../web/app/mesh-parse.js';
import { transformOf } from '../../web/app/overlay.js';
import { attackFile, embedFile, extractFile } from '../../web/lib/index.js';
import { fixture } from '../helpers/paths.js';

const options = { key: 'overlay key', message: 'buyer42' };
const decoder = new TextDecoder();

/** RMS distance between two equally long xyz arrays, after moving `a`'s points by `m`. */
function rmsMoved(a: Float32Array, b: Float32Array, m: Matrix4): number {
  const v = new Vector3();
  let sum = 0;
  for (let i = 0; i < a.length; i += 3) {
    v.set(a[i]!, a[i + 1]!, a[i + 2]!).applyMatrix4(m);
    sum += (v.x - b[i]!) ** 2 + (v.y - b[i + 1]!) ** 2 + (v.z - b[i + 2]!) ** 2;
  }
  return Math.sqrt(sum / (a.length / 3));
}

describe('transformOf', () => {
  it('moves a re-posed copy back onto the original, as the report says', async () => {
    const original = new Uint8Array(readFileSync(fixture('spot.obj')));
    const marked = await embedFile(original, 'spot.obj', options);
    const posed = await attackFile(marked.bytes, 'spot.obj', {
      attack: 'similarity',
      level: 0,
      seed: 3,
    });
    const report = await extractFile(posed.bytes, 'spot.obj', {
      ...options,
      original: { bytes: original, name: 'spot.obj' },
    });
    expect(report).toMatchObject({ detected: true, bitErrors: 0 });
    const m = transformOf(report);
    expect(m).toBeDefined();

    const suspect = parseObjArrays(decoder.decode(posed.bytes)).position;
    const markedXyz = parseObjArrays(decoder.decode(marked.bytes)).position;
    expect(suspect.length).toBe(markedXyz.length);
    const identity = new Matrix4();
    // Spot is about 1.9 units across: the moved copy is far off, the placed one on the mark.
    expect(rmsMoved(suspect, markedXyz, identity)).toBeGreaterThan(0.1);
    expect(rmsMoved(suspect, markedXyz, m!)).toBeLessThan(1e-3);

    // The matrix is scale * rotation, then translation, as the report's parts say.
    const { scale, rotation, translation } = report.transform!;
    const e = m!.elements; // column-major
    for (let row = 0; row < 3; row++) {
      for (let col = 0; col < 3; col++) {
        expect(e[col * 4 + row]).toBeCloseTo(scale * rotation[row * 3 + col]!, 9);
      }
      expect(e[12 + row]).toBeCloseTo(translation[row]!, 9);
    }
  });

  it('gives nothing for a blind read', async () => {
    const marked = await embedFile(
      new Uint8Array(readFileSync(fixture('spot.obj'))),
      'spot.obj',
      options,
    );
    expect(transformOf(await extractFile(marked.bytes, 'spot.obj', options))).toBeUndefined();
  });
});
