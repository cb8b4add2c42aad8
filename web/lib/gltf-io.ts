// glTF-Transform set up for meshmark's compressed glTF: a reader and writer with every extension
// and the Draco and meshopt codecs (loaded on demand, so callers that never meet a compressed
// file never load them), reading and writing a file in its own container (GLB, or .gltf).

import type { Document, WebIO } from '@gltf-transform/core';
import type { MeshFile } from './mesh-file.js';

/** Whether the file is a GLB (by name or magic) rather than a `.gltf` text. */
export function isBinary(bytes: Uint8Array, name: string): boolean {
  return (
    name.toLowerCase().endsWith('.glb') || new TextDecoder().decode(bytes.subarray(0, 4)) === 'glTF'
  );
}

/** glTF-Transform's reader/writer with every extension and the decoders (and, when asked, encoders). */
export async function gltfIO(encoders: boolean): Promise<WebIO> {
  const [{ WebIO }, { ALL_EXTENSIONS }, draco, { MeshoptDecoder, MeshoptEncoder }] =
    await Promise.all([
      import('@gltf-transform/core'),
      import('@gltf-transform/extensions'),
      import('draco3dgltf'),
      import('meshoptimizer'),
    ]);
  await MeshoptDecoder.ready;
  const io = new WebIO().registerExtensions(ALL_EXTENSIONS).registerDependencies({
    'draco3d.decoder': await draco.default.createDecoderModule(),
    'meshopt.decoder': MeshoptDecoder,
  });
  if (encoders) {
    await MeshoptEncoder.ready;
    io.registerDependencies({
      'draco3d.encoder': await draco.default.createEncoderModule(),
      'meshopt.encoder': MeshoptEncoder,
    });
  }
  return io;
}

/** Reads a `.glb`, or a `.gltf` whose external buffers are among `siblings`. */
export async function readDocument(
  io: WebIO,
  bytes: Uint8Array,
  name: string,
  siblings: readonly MeshFile[],
): Promise<Document> {
  if (isBinary(bytes, name)) return io.readBinary(bytes);
  return io.readJSON({
    json: JSON.parse(new TextDecoder().decode(bytes)) as never,
    resources: Object.fromEntries(siblings.map((s) => [s.name, new Uint8Array(s.bytes)])),
  });
}

function toBase64(bytes: Uint8Array): string {
  let text = '';
  for (let i = 0; i < bytes.length; i += 0x8000) {
    text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  }
  return btoa(text);
}

/** Writes `doc` as a GLB, or as a `.gltf` with its buffers embedded as data URIs. */
export async function writeSameKind(
  io: WebIO,
  doc: Document,
  binary: boolean,
): Promise<Uint8Array> {
  if (binary) return io.writeBinary(doc);
  const { Format } = await import('@gltf-transform/core');
  const { json, resources } = await io.writeJSON(doc, { format: Format.GLTF });
  for (const buffer of json.buffers ?? []) {
    const data = buffer.uri === undefined ? undefined : resources[buffer.uri];
    if (data !== undefined) {
      buffer.uri = `data:application/octet-stream;base64,${toBase64(data)}`;
    }
  }
  return new TextEncoder().encode(JSON.stringify(json));
}
