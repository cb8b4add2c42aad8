// The typed-array level: embedPositions / extractPositions on the fixture meshes as flat arrays,
// indexed and as a triangle soup, in both float types, and their argument errors.

import { describe, expect, it } from 'vitest';
import { embedPositions, extractPositions, MeshmarkError } from '../../dist/lib/index.js';
import { fixture } from '../helpers/paths.js';
import { objArrays } from '../helpers/three.js';

const key = 'arrays passphrase';
const spot = objArrays(fixture('spot.obj'));

/** The triangle soup of an indexed mesh: each corner its own vertex. */
function soup(positions: Float64Array, indices: Uint32Array): Float64Array {
  const out = new Float64Array(indices.length * 3);
  indices.forEach((v, i) => out.set(positions.subarray(v * 3, v * 3 + 3), i * 3));
  return out;
}

async function code(run: () => Promise<unknown>): Promise<string> {
  const e: unknown = await run().then(
    () => undefined,
    (thrown: unknown) => thrown,
  );
  expect(e).toBeInstanceOf(MeshmarkError);
  return (e as MeshmarkError).code;
}

describe('embedPositions', () => {
  it('marks Float64 arrays in the same vertex order, leaves the input alone, reads back blind and informed', async () => {
    const before = spot.positions.slice();
    const { positions, report } = await embedPositions(spot.positions, spot.indices, {
      key,
      message: 'arrays',
    });
    expect(spot.positions).toEqual(before);
    expect(positions).toBeInstanceOf(Float64Array);
    expect(positions.length).toBe(spot.positions.length);
    expect(report).toMatchObject({
      scheme: 'robust',
      format: '',
      vertices: spot.positions.length / 3,
    });
    expect(positions).not.toEqual(spot.positions);
    // Each vertex moves by what the report says: the largest displacement, in % of the diagonal.
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    let most = 0;
    for (let v = 0; v < positions.length; v += 3) {
      let d2 = 0;
      for (let k = 0; k < 3; k++) {
        const p = spot.positions[v + k]!;
        lo[k] = Math.min(lo[k]!, p);
        hi[k] = Math.max(hi[k]!, p);
        d2 += (positions[v + k]! - p) ** 2;
      }
      most = Math.max(most, Math.sqrt(d2));
    }
    const diagonal = Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!);
    expect((100 * most) / diagonal).toBeCloseTo(report.maxDisplacementPercent, 6);

    const blind = await extractPositions(positions, spot.indices, { key, message: 'arrays' });
    expect(blind).toMatchObject({
      message: 'arrays',
      detected: true,
      evidence: 'blind',
      bitErrors: 0,
    });
    const informed = await extractPositions(positions, spot.indices, {
      key,
      message: 'arrays',
      original: spot,
    });
    expect(informed).toMatchObject({
      message: 'arrays',
      detected: true,
      evidence: 'informed',
      bitErrors: 0,
    });
    const clean = await extractPositions(spot.positions, spot.indices, { key });
    expect(clean.detected).toBe(false);
  });

  it('keeps Float32 input as Float32 and Uint16 indices work', async () => {
    const f32 = Float32Array.from(spot.positions);
    const u16 = Uint16Array.from(spot.indices);
    const { positions } = await embedPositions(f32, u16, { key, message: 'f32' });
    expect(positions).toBeInstanceOf(Float32Array);
    expect(positions.length).toBe(f32.length);
    const found = await extractPositions(positions, u16, { key, message: 'f32' });
    expect(found).toMatchObject({ message: 'f32', detected: true, bitErrors: 0 });
  });

  it('marks a non-indexed triangle soup as the surface it shows: every corner moves as its vertex', async () => {
    const flat = soup(spot.positions, spot.indices);
    const indexed = await embedPositions(spot.positions, spot.indices, { key, message: 'soup' });
    const loose = await embedPositions(flat, null, { key, message: 'soup' });
    expect(loose.report.weldedVertices).toBe(indexed.report.weldedVertices);
    expect(loose.report.payload).toBe(indexed.report.payload);
    expect(loose.positions).toEqual(soup(indexed.positions, spot.indices));
    const found = await extractPositions(loose.positions, null, { key, message: 'soup' });
    expect(found).toMatchObject({ message: 'soup', detected: true, bitErrors: 0 });
  });

  it('refuses malformed arrays with a code', async () => {
    const opts = { key, message: 'x' };
    expect(await code(() => embedPositions(new Float64Array(10), null, opts))).toBe(
      'INVALID_ARGUMENT',
    );
    expect(await code(() => embedPositions(new Float64Array(12), null, opts))).toBe(
      'INVALID_ARGUMENT',
    );
    expect(await code(() => embedPositions([0, 0, 0] as unknown as Float64Array, null, opts))).toBe(
      'INVALID_ARGUMENT',
    );
    expect(
      await code(() =>
        embedPositions(
          spot.positions,
          Int32Array.from(spot.indices) as unknown as Uint32Array,
          opts,
        ),
      ),
    ).toBe('INVALID_ARGUMENT');
    expect(
      await code(() => embedPositions(spot.positions, spot.indices.subarray(0, 7), opts)),
    ).toBe('INVALID_ARGUMENT');
    const nan = spot.positions.slice();
    nan[4] = Number.NaN;
    expect(await code(() => embedPositions(nan, spot.indices, opts))).toBe('NON_FINITE');
    const far = spot.indices.slice();
    far[5] = 1e6;
    expect(await code(() => embedPositions(spot.positions, far, opts))).toBe('INDEX_OUT_OF_RANGE');
    expect(
      await code(() =>
        embedPositions(spot.positions, spot.indices, { key, message: 'x', onProgress: 3 as never }),
      ),
    ).toBe('INVALID_ARGUMENT');
    expect(
      await code(() =>
        extractPositions(spot.positions, spot.indices, {
          key,
          original: { positions: new Float64Array(5), indices: null },
        }),
      ),
    ).toBe('INVALID_ARGUMENT');
  });
});
