// The three.js level on real loads: the Duck GLB through GLTFLoader and Spot through OBJLoader,
// marked with embedGeometry (only positions change), read with extractGeometry, and checked
// against the file level both ways (same positions, same payload, same bit errors), also on the
// many-mesh CesiumMilkTruck.

import { readFileSync } from 'node:fs';
import {
  BufferGeometry,
  Group,
  InterleavedBuffer,
  InterleavedBufferAttribute,
  Mesh,
  type BufferAttribute,
} from 'three';
import { OBJExporter } from 'three/examples/jsm/exporters/OBJExporter.js';
import { describe, expect, it } from 'vitest';
import {
  embedFile,
  embedGeometry,
  extractFile,
  extractGeometry,
  MeshmarkError,
  verifyScene,
} from '../../dist/lib/index.js';
import { fixture } from '../helpers/paths.js';
import { firstGeometry, loadGlb, loadObj, meshesOf } from '../helpers/three.js';

const key = 'three passphrase';
const duckBytes = new Uint8Array(readFileSync(fixture('Duck.glb')));
const duck = { bytes: duckBytes, name: 'Duck.glb' };

/** The fields a cross-level comparison must agree on. */
function verdict(r: { payload: string; detected: boolean; bitErrors?: number; evidence: string }) {
  return { payload: r.payload, detected: r.detected, bitErrors: r.bitErrors, evidence: r.evidence };
}

/** World-space positions of every mesh of an object, as one flat list. */
function worldPositions(root: Group): number[] {
  root.updateWorldMatrix(true, true);
  const out: number[] = [];
  for (const mesh of meshesOf(root)) {
    const p = mesh.geometry.getAttribute('position');
    const e = mesh.matrixWorld.elements;
    for (let i = 0; i < p.count; i++) {
      const [x, y, z] = [p.getX(i), p.getY(i), p.getZ(i)];
      for (let r = 0; r < 3; r++) out.push(e[r]! * x + e[4 + r]! * y + e[8 + r]! * z + e[12 + r]!);
    }
  }
  return out;
}

describe('the Duck through GLTFLoader', async () => {
  const loaded = await loadGlb(duckBytes);
  const marked = await embedGeometry(loaded, { key, message: 'duck3js' });
  const markedFile = await embedFile(duckBytes, 'Duck.glb', { key, message: 'duck3js' });

  it('gets new geometry with only positions changed, the input untouched', async () => {
    const input = firstGeometry(loaded);
    const output = firstGeometry(marked.object as Group);
    expect(output).not.toBe(input);
    expect(marked.geometries.get(input)).toBe(output);
    expect(marked.report).toMatchObject({ payload: markedFile.report.payload, warnings: [] });
    expect(Object.keys(output.attributes).sort()).toEqual(Object.keys(input.attributes).sort());
    for (const name of Object.keys(input.attributes)) {
      const a = (input.getAttribute(name) as BufferAttribute).array;
      const b = (output.getAttribute(name) as BufferAttribute).array;
      expect(b.constructor).toBe(a.constructor);
      if (name === 'position') expect(b).not.toEqual(a);
      else expect(b).toEqual(a);
    }
    expect(output.index?.array).toEqual(input.index?.array);
    expect(output.groups).toEqual(input.groups);
    // The input still holds the unmarked file's positions.
    const fresh = firstGeometry(await loadGlb(duckBytes));
    expect(input.getAttribute('position').array).toEqual(fresh.getAttribute('position').array);
    // The clone keeps the hierarchy and materials.
    expect(meshesOf(marked.object as Group)[0]!.material).toBe(meshesOf(loaded)[0]!.material);
  });

  it('moves the vertices where embedFile moves them in the GLB, to the same float32 bits', async () => {
    const fromFile = firstGeometry(await loadGlb(markedFile.bytes)).getAttribute('position');
    const fromThree = firstGeometry(marked.object as Group).getAttribute('position');
    expect(fromThree.array).toEqual(fromFile.array);
    expect(worldPositions(marked.object as Group)).toEqual(
      worldPositions(await loadGlb(markedFile.bytes)),
    );
  });

  it('reads back blind and against the loaded original, as extractFile reads the file', async () => {
    const blind = await extractGeometry(marked.object, { key, message: 'duck3js' });
    expect(blind).toMatchObject({
      message: 'duck3js',
      detected: true,
      bitErrors: 0,
      evidence: 'blind',
    });
    const informed = await verifyScene(marked.object, {
      key,
      message: 'duck3js',
      original: loaded,
    });
    expect(informed).toMatchObject({
      message: 'duck3js',
      detected: true,
      bitErrors: 0,
      evidence: 'informed',
    });
    expect((await extractGeometry(loaded, { key })).detected).toBe(false);

    // The other way: the GLB marked by embedFile, loaded into three.js, reads like the file.
    const scene = await loadGlb(markedFile.bytes);
    for (const original of [undefined, loaded]) {
      const viaThree = await extractGeometry(scene, { key, message: 'duck3js', original });
      const viaFile = await extractFile(markedFile.bytes, 'Duck.glb', {
        key,
        message: 'duck3js',
        original: original === undefined ? undefined : duck,
      });
      expect(verdict(viaThree)).toEqual(verdict(viaFile));
      expect(viaThree.pValue).toBeCloseTo(viaFile.pValue, 12);
    }
  });

  it('exported through three’s OBJExporter, reads back through extractFile as it did in three.js', async () => {
    const obj = new TextEncoder().encode(new OBJExporter().parse(marked.object));
    for (const original of [undefined, duck]) {
      const viaFile = await extractFile(obj, 'duck-export.obj', {
        key,
        message: 'duck3js',
        original,
      });
      const viaThree = await extractGeometry(marked.object, {
        key,
        message: 'duck3js',
        original: original === undefined ? undefined : loaded,
      });
      expect(viaFile).toMatchObject({ message: 'duck3js', detected: true, bitErrors: 0 });
      expect(verdict(viaFile)).toEqual(verdict(viaThree));
    }
  });
});

it('reads the CesiumMilkTruck (several meshes, a wheel geometry shown twice) as the GLB reader does', async () => {
  const bytes = new Uint8Array(readFileSync(fixture('CesiumMilkTruck.glb')));
  const loaded = await loadGlb(bytes);
  const viaThree = await embedGeometry(loaded, { key, message: 'truck' });
  const viaFile = await embedFile(bytes, 'truck.glb', { key, message: 'truck' });
  expect(meshesOf(loaded).length).toBeGreaterThan(viaThree.geometries.size);
  expect({ ...viaThree.report, format: 'GLB' }).toEqual(viaFile.report);
  expect(worldPositions(viaThree.object as Group)).toEqual(
    worldPositions(await loadGlb(viaFile.bytes)),
  );
});

describe('Spot through OBJLoader (non-indexed, normals and UVs per corner)', async () => {
  const loaded = loadObj(fixture('spot.obj'));
  const geometry = firstGeometry(loaded);

  it('marks a bare BufferGeometry, keeps its normals, and reads back like the OBJ file', async () => {
    expect(geometry.index).toBeNull();
    const { geometry: out, report } = await embedGeometry(geometry, { key, message: 'spot' });
    expect(out.getAttribute('normal').array).toEqual(geometry.getAttribute('normal').array);
    expect(out.getAttribute('uv').array).toEqual(geometry.getAttribute('uv').array);
    expect(out.boundingBox).toBeNull(); // the input had none computed, so the clone has none
    const file = await embedFile(new Uint8Array(readFileSync(fixture('spot.obj'))), 'spot.obj', {
      key,
      message: 'spot',
    });
    expect(report.payload).toBe(file.report.payload);
    expect(report.weldedVertices).toBe(file.report.weldedVertices);
    const found = await extractGeometry(out, { key, message: 'spot', original: geometry });
    expect(found).toMatchObject({ message: 'spot', detected: true, bitErrors: 0 });
  });

  it("recomputes normals on request ('recompute')", async () => {
    geometry.computeBoundingBox();
    const { geometry: out } = await embedGeometry(geometry, {
      key,
      message: 'spot',
      normals: 'recompute',
    });
    expect(out.getAttribute('normal').array).not.toEqual(geometry.getAttribute('normal').array);
    expect(out.boundingBox).not.toBeNull();
    expect(out.boundingBox!.equals(geometry.boundingBox!)).toBe(false);
  });
});

describe('storage and placement', async () => {
  const duckGeometry = firstGeometry(await loadGlb(duckBytes));
  const source = duckGeometry.getAttribute('position') as BufferAttribute;

  it('writes interleaved, normalized Int16 positions in their own storage, and reads the rounding back', async () => {
    // Position and a second attribute in one interleaved buffer, positions as normalized shorts.
    const n = source.count;
    const box = { lo: [Infinity, Infinity, Infinity], hi: [-Infinity, -Infinity, -Infinity] };
    for (let i = 0; i < n; i++) {
      [source.getX(i), source.getY(i), source.getZ(i)].forEach((v, k) => {
        box.lo[k] = Math.min(box.lo[k]!, v);
        box.hi[k] = Math.max(box.hi[k]!, v);
      });
    }
    const scale = Math.max(...box.hi.map(Math.abs), ...box.lo.map(Math.abs));
    const stride = 6;
    const data = new Int16Array(n * stride);
    for (let i = 0; i < n; i++) {
      data[i * stride] = Math.round((source.getX(i) / scale) * 32767);
      data[i * stride + 1] = Math.round((source.getY(i) / scale) * 32767);
      data[i * stride + 2] = Math.round((source.getZ(i) / scale) * 32767);
      data[i * stride + 3] = i; // a "tag" attribute sharing the buffer
      data[i * stride + 4] = -i;
      data[i * stride + 5] = 7;
    }
    const buffer = new InterleavedBuffer(data, stride);
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new InterleavedBufferAttribute(buffer, 3, 0, true));
    geometry.setAttribute('tag', new InterleavedBufferAttribute(buffer, 3, 3, false));
    geometry.setIndex(duckGeometry.index);
    const mesh = new Mesh(geometry);
    mesh.scale.setScalar(scale);
    const root = new Group().add(mesh);

    const { object, report } = await embedGeometry(root, { key, message: 'int16' });
    const out = meshesOf(object as Group)[0]!.geometry;
    const position = out.getAttribute('position') as InterleavedBufferAttribute;
    expect(position.isInterleavedBufferAttribute).toBe(true);
    expect(position.data).not.toBe(buffer);
    const written = position.data.array as Int16Array;
    expect(written).toBeInstanceOf(Int16Array);
    let moved = 0;
    for (let i = 0; i < n; i++) {
      for (let k = 3; k < 6; k++) expect(written[i * stride + k]).toBe(data[i * stride + k]);
      for (let k = 0; k < 3; k++) if (written[i * stride + k] !== data[i * stride + k]) moved++;
    }
    expect(moved).toBeGreaterThan(n);
    expect(data[3 * stride + 3]).toBe(3); // the input buffer is untouched
    expect(report.quantization).toMatchObject({
      bits: 16,
      blindBitErrors: 0,
      informedBitErrors: 0,
    });
    const found = await extractGeometry(object, { key, message: 'int16' });
    expect(found).toMatchObject({ message: 'int16', detected: true, bitErrors: 0 });
  });

  it('marks a geometry shown by two meshes once, where the first places it', async () => {
    const a = new Mesh(duckGeometry);
    const b = new Mesh(duckGeometry);
    b.position.set(500, 0, 0);
    b.rotation.set(0.3, 0.2, 0.1);
    const root = new Group().add(a, b);
    const { object, geometries, report } = await embedGeometry(root, { key, message: 'twice' });
    expect(geometries.size).toBe(1);
    expect(report.vertices).toBe(source.count);
    const [ma, mb] = meshesOf(object as Group);
    expect(ma!.geometry).toBe(geometries.get(duckGeometry));
    expect(mb!.geometry).toBe(ma!.geometry);
    expect(mb!.position.x).toBe(500);
  });

  it('refuses what is not geometry, and a scene without meshes', async () => {
    const err = (p: Promise<unknown>) =>
      p.then(
        () => 'resolved',
        (e: unknown) => (e instanceof MeshmarkError ? e.code : 'other'),
      );
    expect(await err(embedGeometry({} as BufferGeometry, { key, message: 'x' }))).toBe(
      'INVALID_ARGUMENT',
    );
    expect(await err(embedGeometry(new Group(), { key, message: 'x' }))).toBe('NO_FACES');
    expect(
      await err(embedGeometry(duckGeometry, { key, message: 'x', normals: 'flat' as never })),
    ).toBe('INVALID_ARGUMENT');
    expect(await err(extractGeometry(duckGeometry, { key, original: 'duck' as never }))).toBe(
      'INVALID_ARGUMENT',
    );
  });
});
