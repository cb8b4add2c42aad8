// Per-vertex displacement between an original and its marked copy, in % of the original's
// bounding-box diagonal. The marked file is the input with only positions changed, so two loads
// of the two files list their vertices in the same order and can be compared entry by entry.

import type { Object3D } from 'three';
import { localBox, meshesOf } from './geometry.js';

/** How far every vertex moved. */
export interface Displacement {
  /** Per mesh (traversal order), per vertex: distance moved in % of the diagonal. */
  values: Float32Array[];
  /** Largest value. */
  max: number;
  /** 99th percentile: the heat-map's top colour, so a few peaks do not leave the rest dark. */
  p99: number;
  /** Root mean square over all vertices. */
  rms: number;
  /** The original's bounding-box diagonal, in model units. */
  diagonal: number;
}

/**
 * Distances between matching xyz triples of `a` and `b`, divided by `diagonal`, times 100.
 *
 * @example
 * ```ts
 * displacementPercent([0, 0, 0], [0, 0, 0.5], 10); // Float32Array [5]
 * ```
 */
export function displacementPercent(
  a: ArrayLike<number>,
  b: ArrayLike<number>,
  diagonal: number,
): Float32Array {
  if (a.length !== b.length) throw new Error('the two models have different vertex counts');
  const out = new Float32Array(Math.floor(a.length / 3));
  const scale = diagonal > 0 ? 100 / diagonal : 0;
  for (let i = 0; i < out.length; i++) {
    const dx = (b[i * 3] ?? 0) - (a[i * 3] ?? 0);
    const dy = (b[i * 3 + 1] ?? 0) - (a[i * 3 + 1] ?? 0);
    const dz = (b[i * 3 + 2] ?? 0) - (a[i * 3 + 2] ?? 0);
    out[i] = Math.sqrt(dx * dx + dy * dy + dz * dz) * scale;
  }
  return out;
}

function positionsOf(mesh: ReturnType<typeof meshesOf>[number]): Float32Array {
  // Through getX/Y/Z so quantized or interleaved glTF attributes read as plain coordinates.
  const position = mesh.geometry.getAttribute('position');
  const out = new Float32Array(position.count * 3);
  for (let i = 0; i < position.count; i++) {
    out[i * 3] = position.getX(i);
    out[i * 3 + 1] = position.getY(i);
    out[i * 3 + 2] = position.getZ(i);
  }
  return out;
}

/** Compares two loaded models mesh by mesh; throws when they do not have the same structure. */
export function displacement(original: Object3D, marked: Object3D): Displacement {
  const before = meshesOf(original);
  const after = meshesOf(marked);
  if (before.length !== after.length) throw new Error('the two models have different meshes');
  const box = localBox(original);
  const diag = box.max.clone().sub(box.min).length();
  let max = 0;
  let sumSq = 0;
  let count = 0;
  const values = before.map((mesh, i) => {
    const other = after[i];
    if (other === undefined) throw new Error('the two models have different meshes');
    const d = displacementPercent(positionsOf(mesh), positionsOf(other), diag);
    for (const v of d) {
      if (v > max) max = v;
      sumSq += v * v;
    }
    count += d.length;
    return d;
  });
  return {
    values,
    max,
    p99: percentile(values, 0.99),
    rms: count > 0 ? Math.sqrt(sumSq / count) : 0,
    diagonal: diag,
  };
}

/**
 * The `q` quantile of all values pooled (0 for none).
 *
 * @example
 * ```ts
 * percentile([new Float32Array([1, 2, 3, 4])], 0.5); // 3
 * ```
 */
export function percentile(values: Float32Array[], q: number): number {
  const all = new Float32Array(values.reduce((n, v) => n + v.length, 0));
  let at = 0;
  for (const v of values) {
    all.set(v, at);
    at += v.length;
  }
  if (all.length === 0) return 0;
  all.sort();
  return all[Math.min(all.length - 1, Math.floor(q * all.length))] ?? 0;
}
