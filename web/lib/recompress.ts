// Re-compressing a marked glTF (EXT_meshopt_compression or KHR_draco_mesh_compression) with
// glTF-Transform, on request: meshopt's codec is lossless on float positions, Draco quantizes
// them, so the caller reads the mark back from the compressed file and warns when it weakened.

import { gltfIO, isBinary, writeSameKind } from './decompress.js';
import { MeshmarkError } from './errors.js';

/** How a marked glTF may be re-compressed. */
export type Recompression = 'meshopt' | 'draco';

/** Bits per position coordinate Draco keeps: the finest it offers, so the mark loses least. */
const DRACO_POSITION_BITS = 16;

/**
 * A self-contained `.glb` or `.gltf` compressed with `method`, in the same container.
 *
 * @example
 * ```ts
 * const small = await compressGltf(marked, 'duck.marked.glb', 'meshopt');
 * ```
 */
export async function compressGltf(
  bytes: Uint8Array,
  name: string,
  method: Recompression,
): Promise<Uint8Array> {
  if (method !== 'meshopt' && method !== 'draco') {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `recompress must be 'meshopt' or 'draco', got '${String(method)}'`,
    );
  }
  const io = await gltfIO(true);
  const binary = isBinary(bytes, name);
  const doc = binary
    ? await io.readBinary(bytes)
    : await io.readJSON({
        json: JSON.parse(new TextDecoder().decode(bytes)) as never,
        resources: {},
      });
  const { EXTMeshoptCompression, KHRDracoMeshCompression, KHRMeshQuantization } =
    await import('@gltf-transform/extensions');
  if (method === 'meshopt') {
    // FILTER leaves float positions as they are (the lossless vertex codec only); it stores
    // normals as octahedral bytes, which only KHR_mesh_quantization makes valid glTF.
    doc.createExtension(KHRMeshQuantization).setRequired(true);
    doc
      .createExtension(EXTMeshoptCompression)
      .setRequired(true)
      .setEncoderOptions({ method: EXTMeshoptCompression.EncoderMethod.FILTER });
  } else {
    doc
      .createExtension(KHRDracoMeshCompression)
      .setRequired(true)
      .setEncoderOptions({
        method: KHRDracoMeshCompression.EncoderMethod.SEQUENTIAL,
        quantizationBits: { POSITION: DRACO_POSITION_BITS },
      });
  }
  return writeSameKind(io, doc, binary);
}
