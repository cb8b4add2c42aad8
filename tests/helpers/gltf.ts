// glTF helpers for the tests: the Khronos validator's errors and warnings for a file, a GLB
// split into .gltf + .bin, a GLB baked into one OBJ (world transforms applied, meshes merged),
// and Draco- or meshopt-compressed copies of a GLB, all built here from the fixtures.

import { readFile } from 'node:fs/promises';
import { dirname, join } from 'node:path';
import { WebIO, type Node as GltfNode } from '@gltf-transform/core';
import {
  ALL_EXTENSIONS,
  EXTMeshoptCompression,
  KHRDracoMeshCompression,
  KHRMeshQuantization,
} from '@gltf-transform/extensions';
import draco3d from 'draco3dgltf';
import validator from 'gltf-validator';
import { MeshoptDecoder, MeshoptEncoder } from 'meshoptimizer';

/** Errors and warnings (severity 0 and 1) as "CODE at pointer" lines, sorted. */
export async function validationIssues(bytes: Uint8Array, path: string): Promise<string[]> {
  const report = await validator.validateBytes(new Uint8Array(bytes), {
    uri: path,
    maxIssues: 1000,
    externalResourceFunction: async (uri) =>
      new Uint8Array(await readFile(join(dirname(path), decodeURIComponent(uri)))),
  });
  return report.issues.messages
    .filter((m) => m.severity <= 1)
    .map((m) => `${m.code} at ${m.pointer ?? '?'}`)
    .sort();
}

/** The JSON and BIN chunks of a GLB. */
export function glbChunks(glb: Uint8Array): { json: Record<string, unknown>; bin: Uint8Array } {
  const view = new DataView(glb.buffer, glb.byteOffset, glb.byteLength);
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(glb.subarray(20, 20 + jsonLength))) as Record<
    string,
    unknown
  >;
  const binAt = 20 + jsonLength;
  const bin = glb.subarray(binAt + 8, binAt + 8 + view.getUint32(binAt, true));
  return { json, bin };
}

/** A GLB as a .gltf (pretty JSON) whose one buffer is the external file `binName`. */
export function glbToGltf(glb: Uint8Array, binName: string): { gltf: Uint8Array; bin: Uint8Array } {
  const { json, bin } = glbChunks(glb);
  const buffers = json.buffers as { uri?: string }[];
  buffers[0]!.uri = encodeURI(binName);
  return {
    gltf: new TextEncoder().encode(JSON.stringify(json, null, 2)),
    bin: new Uint8Array(bin),
  };
}

async function io(): Promise<WebIO> {
  await Promise.all([MeshoptEncoder.ready, MeshoptDecoder.ready]);
  return new WebIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
    'draco3d.decoder': await draco3d.createDecoderModule(),
    'draco3d.encoder': await draco3d.createEncoderModule(),
    'meshopt.encoder': MeshoptEncoder,
    'meshopt.decoder': MeshoptDecoder,
  });
}

/** Every triangle of the default scene in world space, as one OBJ (meshes merged). */
export async function glbToObj(glb: Uint8Array): Promise<string> {
  const doc = await (await io()).readBinary(glb);
  const lines: string[] = [];
  let base = 1;
  const visit = (node: GltfNode): void => {
    const mesh = node.getMesh();
    const m = node.getWorldMatrix();
    for (const prim of mesh?.listPrimitives() ?? []) {
      if (prim.getMode() !== 4) continue;
      const pos = prim.getAttribute('POSITION');
      if (pos === null) continue;
      const p = [0, 0, 0];
      for (let i = 0; i < pos.getCount(); i++) {
        pos.getElement(i, p);
        const [x, y, z] = p as [number, number, number];
        lines.push(
          `v ${m[0] * x + m[4] * y + m[8] * z + m[12]} ${m[1] * x + m[5] * y + m[9] * z + m[13]} ${
            m[2] * x + m[6] * y + m[10] * z + m[14]
          }`,
        );
      }
      const idx = prim.getIndices();
      const n = idx?.getCount() ?? pos.getCount();
      for (let k = 0; k + 2 < n; k += 3) {
        const at = (j: number) => (idx === null ? j : idx.getScalar(j)) + base;
        lines.push(`f ${at(k)} ${at(k + 1)} ${at(k + 2)}`);
      }
      base += pos.getCount();
    }
    node.listChildren().forEach(visit);
  };
  const scene = doc.getRoot().getDefaultScene() ?? doc.getRoot().listScenes()[0];
  scene?.listChildren().forEach(visit);
  return `${lines.join('\n')}\n`;
}

/** A copy of a GLB compressed with Draco or meshopt. */
export async function compressed(glb: Uint8Array, how: 'draco' | 'meshopt'): Promise<Uint8Array> {
  const rw = await io();
  const doc = await rw.readBinary(glb);
  if (how === 'draco') doc.createExtension(KHRDracoMeshCompression).setRequired(true);
  else {
    doc
      .createExtension(EXTMeshoptCompression)
      .setRequired(true)
      .setEncoderOptions({ method: EXTMeshoptCompression.EncoderMethod.FILTER });
  }
  return rw.writeBinary(doc);
}

/**
 * A copy of a GLB whose POSITION accessors are stored as `variant` says: `quantized` (SHORT,
 * normalized, KHR_mesh_quantization, the scale moved into each mesh node) or `sparse` (a zero
 * base with every vertex in the sparse values). glTF-Transform writes interleaved vertex data.
 */
export async function restored(
  glb: Uint8Array,
  variant: 'quantized' | 'sparse',
): Promise<Uint8Array> {
  const rw = await io();
  const doc = await rw.readBinary(glb);
  if (variant === 'quantized') doc.createExtension(KHRMeshQuantization).setRequired(true);
  for (const node of doc.getRoot().listNodes()) {
    const prims = node.getMesh()?.listPrimitives() ?? [];
    for (const prim of prims) {
      const pos = prim.getAttribute('POSITION');
      if (pos === null) continue;
      if (variant === 'sparse') {
        pos.setSparse(true);
        continue;
      }
      const src = pos.getArray()!;
      let extent = 0;
      for (const c of src) extent = Math.max(extent, Math.abs(c));
      const q = new Int16Array(src.length);
      for (let i = 0; i < src.length; i++) q[i] = Math.round((src[i]! / extent) * 32767);
      pos.setArray(q).setNormalized(true);
      // The node undoes the normalization, as a quantizing exporter does.
      const s = node.getScale();
      node.setScale([s[0] * extent, s[1] * extent, s[2] * extent]);
    }
  }
  return rw.writeBinary(doc);
}
