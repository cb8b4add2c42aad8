// Compressed glTF (KHR_draco_mesh_compression, EXT_meshopt_compression) decoded into plain glTF
// with glTF-Transform before the core sees it: the core reads raw accessors only. Loaded on
// demand, so callers that never meet a compressed file never load the decoders.

import type { MeshFile } from './extract.js';

/** The compression extensions this module decodes. */
export const COMPRESSION_EXTENSIONS = ['KHR_draco_mesh_compression', 'EXT_meshopt_compression'];

/** A decoded file: uncompressed, in the same container (GLB stays GLB, .gltf embeds its buffers). */
export interface Decompressed {
  bytes: Uint8Array;
  /** The extensions that were decoded (and are gone from the output). */
  extensions: string[];
}

/**
 * The compression extensions a glTF or GLB file uses (empty for any other file, or one whose
 * JSON does not parse: the core then reports the problem).
 *
 * @example
 * ```ts
 * if (compressionOf(bytes, 'scene.glb').length > 0) console.log('compressed');
 * ```
 */
export function compressionOf(bytes: Uint8Array, name: string): string[] {
  const lower = name.toLowerCase();
  if (!lower.endsWith('.glb') && !lower.endsWith('.gltf')) return [];
  try {
    let text: Uint8Array = bytes;
    if (bytes.length >= 20 && new TextDecoder().decode(bytes.subarray(0, 4)) === 'glTF') {
      const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
      text = bytes.subarray(20, 20 + view.getUint32(12, true));
    }
    const json = JSON.parse(new TextDecoder().decode(text)) as {
      extensionsUsed?: unknown;
      extensionsRequired?: unknown;
    };
    const used = [json.extensionsUsed, json.extensionsRequired].flatMap((l) =>
      Array.isArray(l) ? (l as unknown[]) : [],
    );
    return COMPRESSION_EXTENSIONS.filter((e) => used.includes(e));
  } catch {
    return [];
  }
}

function toBase64(bytes: Uint8Array): string {
  let text = '';
  for (let i = 0; i < bytes.length; i += 0x8000) {
    text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  }
  return btoa(text);
}

/**
 * Decodes a Draco- or meshopt-compressed `.glb` or `.gltf` (with its sibling files) into an
 * uncompressed file of the same kind; a `.gltf` comes back with its buffers as data URIs.
 *
 * @example
 * ```ts
 * const { bytes, extensions } = await decompressGltf(glb, 'scene.glb', []);
 * ```
 */
export async function decompressGltf(
  bytes: Uint8Array,
  name: string,
  siblings: readonly MeshFile[],
): Promise<Decompressed> {
  const io = await gltfIO(false);
  const binary = isBinary(bytes, name);
  const doc = binary
    ? await io.readBinary(bytes)
    : await io.readJSON({
        json: JSON.parse(new TextDecoder().decode(bytes)) as never,
        resources: Object.fromEntries(siblings.map((s) => [s.name, new Uint8Array(s.bytes)])),
      });
  const extensions: string[] = [];
  for (const ext of doc.getRoot().listExtensionsUsed()) {
    if (COMPRESSION_EXTENSIONS.includes(ext.extensionName)) {
      extensions.push(ext.extensionName);
      ext.dispose(); // without it the writer would compress again
    }
  }
  return { bytes: await writeSameKind(io, doc, binary), extensions };
}

/** Whether the file is a GLB (by name or magic) rather than a `.gltf` text. */
export function isBinary(bytes: Uint8Array, name: string): boolean {
  return (
    name.toLowerCase().endsWith('.glb') || new TextDecoder().decode(bytes.subarray(0, 4)) === 'glTF'
  );
}

/** glTF-Transform's reader/writer with every extension and the decoders (and, when asked, encoders). */
export async function gltfIO(encoders: boolean): Promise<import('@gltf-transform/core').WebIO> {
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

/** Writes `doc` as a GLB, or as a `.gltf` with its buffers embedded as data URIs. */
export async function writeSameKind(
  io: import('@gltf-transform/core').WebIO,
  doc: import('@gltf-transform/core').Document,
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
