// The overlay's approximate registration: a rotated, scaled, moved copy of a real mesh is put
// back onto the original, and a copy left in place stays where it is.

import { describe, expect, it } from 'vitest';
import { align, applySimilarity, fitSimilarity, type Similarity } from '../../web/app/align.js';
import { parseObjArrays } from '../../web/app/mesh-parse.js';
import { fixture } from '../helpers/paths.js';
import { readFileSync } from 'node:fs';

const cow = parseObjArrays(readFileSync(fixture('cow.obj'), 'utf8')).position;

function rotation(ax: number, ay: number): number[] {
  const [c1, s1, c2, s2] = [Math.cos(ax), Math.sin(ax), Math.cos(ay), Math.sin(ay)];
  // R = Ry * Rx, row-major
  return [c2, s2 * s1, s2 * c1, 0, c1, -s1, -s2, c2 * s1, c2 * c1];
}

function rmsBetween(a: Float32Array, b: Float32Array): number {
  let sum = 0;
  for (let i = 0; i < a.length; i++) sum += (a[i]! - b[i]!) ** 2;
  return Math.sqrt(sum / (a.length / 3));
}

describe('align', () => {
  it('fits the exact similarity between paired points', () => {
    const pose: Similarity = { s: 1.7, r: rotation(0.4, -1.1), t: [3, -2, 0.5] };
    const fit = fitSimilarity(cow, applySimilarity(cow, pose));
    expect(fit.s).toBeCloseTo(1.7, 4);
    expect(rmsBetween(applySimilarity(cow, fit), applySimilarity(cow, pose))).toBeLessThan(1e-3);
  });

  it('puts a re-posed copy back onto the original, without knowing the pairs', () => {
    const pose: Similarity = { s: 0.5, r: rotation(2.1, 0.9), t: [10, 4, -3] };
    const moved = applySimilarity(cow, pose);
    const { transform, rms } = align(moved, cow);
    const back = applySimilarity(moved, transform);
    // The cow is about 13 units across; the samples of the two copies are different points.
    expect(rmsBetween(back, cow)).toBeLessThan(0.05);
    expect(rms).toBeLessThan(0.05);
  });

  it('undoes several poses', () => {
    for (const [ax, ay, s] of [
      [0.3, 2.8, 2],
      [-1.4, -0.2, 1],
      [3.0, 1.5, 0.8],
    ] as const) {
      const moved = applySimilarity(cow, { s, r: rotation(ax, ay), t: [-5, 1, 7] });
      const back = applySimilarity(moved, align(moved, cow).transform);
      expect(rmsBetween(back, cow), `pose ${ax} ${ay} ${s}`).toBeLessThan(0.1);
    }
  });

  it('keeps a cropped copy where it lies', () => {
    const kept: number[] = [];
    for (let i = 0; i < cow.length; i += 3) {
      if (cow[i]! < 2) kept.push(cow[i]!, cow[i + 1]!, cow[i + 2]!);
    }
    const cropped = new Float32Array(kept);
    const back = applySimilarity(cropped, align(cropped, cow).transform);
    expect(rmsBetween(back, cropped)).toBeLessThan(0.1);
  });

  it('leaves a copy in place where it is', () => {
    const { transform, rms } = align(cow, cow);
    expect(rmsBetween(applySimilarity(cow, transform), cow)).toBeLessThan(1e-6);
    expect(rms).toBeLessThan(1e-6);
  });
});
