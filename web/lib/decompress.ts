// Compressed glTF (KHR_draco_mesh_compression, EXT_meshopt_compression) decoded into plain glTF
// with glTF-Transform before the core sees it: the core reads raw accessors only, so every input
// (embed, extract, prepare; suspect and original alike) passes through plainInput first.

import { gltfIO, isBinary, readDocument, writeSameKind } from './gltf-io.js';
import { foreignFormat, readForeign, type ForeignFormat } from './formats/index.js';
import type { MeshFile } from './mesh-file.js';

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
  const doc = await readDocument(io, bytes, name, siblings);
  const extensions: string[] = [];
  for (const ext of doc.getRoot().listExtensionsUsed()) {
    if (COMPRESSION_EXTENSIONS.includes(ext.extensionName)) {
      extensions.push(ext.extensionName);
      ext.dispose(); // without it the writer would compress again
    }
  }
  return { bytes: await writeSameKind(io, doc, isBinary(bytes, name)), extensions };
}

/**
 * `file` as the core reads it: a Draco- or meshopt-compressed glTF decoded (its buffers are then
 * inside, so it has no siblings), a file in a format the core does not read (FBX, USD, COLLADA,
 * 3DS, AMF) read by three.js into a PLY, with `foreign` naming its format (such a file can be
 * read, not marked), other files as they are; `warnings` holds what an embed of it must say
 * about the decoding.
 *
 * @example
 * ```ts
 * const { file, warnings } = await plainInput({ bytes, name: 'duck.glb' });
 * ```
 */
export async function plainInput(
  input: MeshFile,
): Promise<{ file: MeshFile; warnings: string[]; foreign?: ForeignFormat }> {
  const foreign = foreignFormat(input.name, input.bytes);
  if (foreign !== null) return { file: (await readForeign(input)).file, warnings: [], foreign };
  const compressed = compressionOf(input.bytes, input.name);
  if (compressed.length === 0) return { file: input, warnings: [] };
  const bytes = (await decompressGltf(input.bytes, input.name, input.siblings ?? [])).bytes;
  const warning =
    `the input was compressed (${compressed.join(', ')}); it was decoded and the marked file ` +
    'is written uncompressed (re-compressing would move the positions again and weaken the mark)';
  return { file: { bytes, name: input.name }, warnings: [warning] };
}
