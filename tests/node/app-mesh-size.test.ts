// The app's size check before the core: vertex estimates from headers and byte scans (synthetic
// headers of meshes too big to write here, and the real fixtures against their true counts), and
// the decision it leads to: refused past the wasm limit, a proxy notice past the weld limit.

import { readFile } from 'node:fs/promises';
import { describe, expect, it } from 'vitest';
import { Document, NodeIO } from '@gltf-transform/core';
import {
  estimateFile,
  estimateVertices,
  REDUCE_ABOVE,
  roughCount,
  sizeVerdict,
  WASM_RAW_VERTEX_LIMIT,
} from '../../web/app/mesh-size.js';

const text = (s: string) => new TextEncoder().encode(s);
const fixture = (path: string) => new URL(`../fixtures/${path}`, import.meta.url);
const fileOf = async (path: string) =>
  new File([await readFile(fixture(path))], path.slice(path.lastIndexOf('/') + 1));

const plyHeader = (vertices: number, format = 'binary_little_endian') =>
  text(
    `ply\nformat ${format} 1.0\ncomment a scan\nelement vertex ${vertices}\n` +
      'property float x\nproperty float y\nproperty float z\nelement face 1\n' +
      'property list uchar int vertex_indices\nend_header\n',
  );
/** The 84 bytes a binary STL of `facets` facets starts with. */
const stlHeader = (facets: number) => {
  const head = new Uint8Array(84);
  head.set(text('solid but binary'));
  new DataView(head.buffer).setUint32(80, facets, true);
  return head;
};
const objLines = (vertices: number) =>
  text(
    '# made by hand\nmtllib a.mtl\n' +
      Array.from({ length: vertices }, (_, i) => `v ${i} 0 0\nvt 0 0\nvn 0 0 1\n`).join('') +
      'f 1 2 3\n',
  );

describe('estimateVertices', () => {
  it('reads a PLY header without its body, binary or ASCII', () => {
    const twenty = 20_000_000;
    // The size is the file's: the body (12 bytes per vertex) is not needed, only its length.
    const size = plyHeader(twenty).length + 12 * twenty;
    expect(estimateVertices('scan.ply', plyHeader(twenty), size)).toEqual({
      raw: twenty,
      welded: twenty,
    });
    expect(estimateVertices('scan.PLY', plyHeader(42, 'ascii'), 1000)?.raw).toBe(42);
  });

  it('leaves a header that declares more than the file can hold to the core', () => {
    expect(estimateVertices('scan.ply', plyHeader(20_000_000))).toBeUndefined();
    expect(estimateVertices('scan.ply', text('not a ply'), 1e9)).toBeUndefined();
  });

  it('takes a binary STL as three raw vertices per facet, welded about half its facets', () => {
    const facets = 6_000_000;
    expect(estimateVertices('part.stl', stlHeader(facets), 84 + 50 * facets)).toEqual({
      raw: 18_000_000,
      welded: 3_000_000,
    });
    // A size that does not match the count is no binary STL (as the core decides).
    expect(estimateVertices('part.stl', stlHeader(facets), 84 + 50 * facets - 1)).toBeUndefined();
  });

  it('counts OBJ v lines (not vt, vn or comments), across line ends and indentation', () => {
    expect(estimateVertices('a.obj', objLines(5))).toEqual({ raw: 5, welded: 5 });
    expect(
      estimateVertices('a.obj', text('v 1 2 3\r\n  v\t4 5 6\r\nvt 0 0\n#v 1 1 1\nv'))?.raw,
    ).toBe(2);
    // Only the file's start: its v lines cannot be counted.
    expect(estimateVertices('a.obj', objLines(5), 10_000)).toBeUndefined();
  });

  it('reads OFF counts on their own line or on the keyword line', () => {
    expect(estimateVertices('a.off', text('OFF\n# comment\n8 6 12\n0 0 0\n'), 100)?.raw).toBe(8);
    expect(estimateVertices('a.off', text('COFF 30 10 0\n'), 1000)?.raw).toBe(30);
    expect(estimateVertices('a.off', text('OFF BINARY\n8 6 0\n'), 1000)).toBeUndefined();
  });

  it('sums the POSITION accessors of a GLB once each, from its JSON chunk alone', async () => {
    const doc = new Document();
    const buffer = doc.createBuffer();
    const positions = doc
      .createAccessor()
      .setType('VEC3')
      .setArray(new Float32Array(3 * 4))
      .setBuffer(buffer);
    const mesh = doc
      .createMesh()
      .addPrimitive(doc.createPrimitive().setAttribute('POSITION', positions))
      .addPrimitive(doc.createPrimitive().setAttribute('POSITION', positions));
    const lines = doc
      .createPrimitive()
      .setMode(1)
      .setAttribute(
        'POSITION',
        doc.createAccessor().setType('VEC3').setArray(new Float32Array(30)).setBuffer(buffer),
      );
    doc.createMesh().addPrimitive(lines);
    const scene = doc.createScene();
    scene.addChild(doc.createNode().setMesh(mesh)).addChild(doc.createNode().setMesh(mesh));
    const glb = await new NodeIO().writeBinary(doc);
    const jsonEnd = 20 + new DataView(glb.buffer, glb.byteOffset).getUint32(12, true);
    expect(estimateVertices('a.glb', glb.subarray(0, jsonEnd), glb.length)?.raw).toBe(4);
    // Without its whole JSON chunk it cannot tell.
    expect(estimateVertices('a.glb', glb.subarray(0, jsonEnd - 1), glb.length)).toBeUndefined();
  });

  it('does not guess 3MF or the converted formats', () => {
    expect(estimateVertices('a.3mf', text('PK'), 1e9)).toBeUndefined();
    expect(estimateVertices('a.fbx', text('Kaydara'), 1e9)).toBeUndefined();
  });
});

describe('estimateFile on the fixtures', () => {
  const objs = ['stanford-bunny.obj', 'cow.obj', 'fandisk.obj', 'spot.obj', 'teapot.obj'];
  it.each(objs)('%s: within 1 % of its v lines', async (name) => {
    const source = await readFile(fixture(`meshes/${name}`), 'utf8');
    const truth = source.match(/^v\s/gm)?.length ?? 0;
    const estimate = await estimateFile(await fileOf(`meshes/${name}`));
    expect(Math.abs(estimate!.raw - truth) / truth).toBeLessThan(0.01);
    if (name === 'stanford-bunny.obj') expect(estimate!.raw).toBe(35_947);
  });

  it.each(['BoxTextured.glb', 'Duck.glb', 'CesiumMilkTruck.glb'])(
    '%s: the POSITION accessors gltf-transform reads',
    async (name) => {
      const doc = await new NodeIO().read(fixture(`meshes/${name}`).pathname);
      const accessors = new Set(
        doc
          .getRoot()
          .listMeshes()
          .flatMap((mesh) => mesh.listPrimitives())
          .filter((primitive) => primitive.getMode() >= 4)
          .map((primitive) => primitive.getAttribute('POSITION')!),
      );
      const truth = [...accessors].reduce((sum, accessor) => sum + accessor.getCount(), 0);
      expect((await estimateFile(await fileOf(`meshes/${name}`)))?.raw).toBe(truth);
    },
  );

  it.each([
    ['formats/cube_le.ply', 8],
    ['formats/cube_be.ply', 8],
    ['formats/cube_ascii.ply', 8],
    ['formats/cube.off', 8],
    ['formats/cube_colours.off', 8],
    ['formats/cube_features.obj', 8],
    ['formats/cube_crlf.obj', 8],
    ['formats/cube_ascii.stl', 36],
    ['formats/cube_binary_solid_header.stl', 36],
    ['gltf/cube.glb', 8],
    ['gltf/cube_data_uri.gltf', 8],
  ])('%s: %d raw vertices', async (path, raw) => {
    expect((await estimateFile(await fileOf(path)))?.raw).toBe(raw);
  });

  it('counts a big OBJ streamed in chunks as in one piece', async () => {
    const bytes = objLines(50_000);
    const estimate = await estimateFile(new File([bytes], 'big.obj'));
    expect(estimate).toEqual(estimateVertices('big.obj', bytes));
    expect(estimate?.raw).toBe(50_000);
  });
});

describe('sizeVerdict', () => {
  const of = (raw: number, welded = raw) => ({ raw, welded });

  it('mirrors the core: 15,000,000 raw vertices in wasm, 1,500,000 welded before a proxy', () => {
    expect(WASM_RAW_VERTEX_LIMIT).toBe(15_000_000);
    expect(REDUCE_ABOVE).toBe(1_500_000);
  });

  it('refuses past the wasm limit, naming the file and the way out', () => {
    const verdict = sizeVerdict('scan.ply', of(20_000_000), 'mark');
    expect(verdict).toEqual({
      kind: 'refuse',
      message:
        'scan.ply has about 20,000,000 vertices; this page can mark or check meshes up to ' +
        "15,000,000 vertices (WebAssembly's 4 GB memory). Simplify it first, e.g. with " +
        "MeshLab's Quadric Edge Collapse Decimation or Blender's Decimate modifier, to under " +
        '15,000,000 vertices.',
    });
    expect(sizeVerdict('a.ply', of(WASM_RAW_VERTEX_LIMIT + 1), 'check').kind).toBe('refuse');
    // An STL soup of 6 M facets: 18 M corners in the file, which is what the core counts.
    expect(sizeVerdict('part.stl', of(18_000_000, 3_000_000), 'blind').kind).toBe('refuse');
  });

  it('gives notice of a proxy past the weld limit, in words for the use', () => {
    const mark = sizeVerdict('scan.ply', of(2_345_678), 'mark');
    expect(mark.kind).toBe('proxy');
    expect(mark.kind === 'proxy' && mark.message).toBe(
      'scan.ply has about 2,350,000 vertices, more than 1,500,000: it will be marked through a ' +
        'proxy of about 500,000 vertices, which takes longer, and its mark reads back against ' +
        'the original only (keep the unmarked file to verify copies).',
    );
    const blind = sizeVerdict('copy.ply', of(2e6), 'blind');
    expect(blind.kind === 'proxy' && blind.message).toMatch(/Drop the unmarked original too\.$/);
    const check = sizeVerdict('copy.ply', of(2e6), 'check');
    expect(check.kind === 'proxy' && check.message).toMatch(/read through a proxy/);
    expect(sizeVerdict('a.ply', of(WASM_RAW_VERTEX_LIMIT), 'mark').kind).toBe('proxy');
  });

  it('lets everything else through, and what it cannot estimate', () => {
    expect(sizeVerdict('bunny.obj', of(35_947), 'mark')).toEqual({ kind: 'fine' });
    expect(sizeVerdict('a.ply', of(REDUCE_ABOVE), 'mark')).toEqual({ kind: 'fine' });
    // 9 M corners of an STL weld to about 1.5 M: the core decomposes that whole.
    expect(sizeVerdict('part.stl', of(9_000_000, 1_500_000), 'mark')).toEqual({ kind: 'fine' });
    expect(sizeVerdict('a.3mf', undefined, 'mark')).toEqual({ kind: 'fine' });
  });

  it('rounds counts as an estimate reads', () => {
    expect(roughCount(35_947)).toBe('35,900');
    expect(roughCount(20_000_000)).toBe('20,000,000');
    expect(roughCount(812)).toBe('812');
  });
});
