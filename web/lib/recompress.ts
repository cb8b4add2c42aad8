// Re-compressing a marked glTF (EXT_meshopt_compression or KHR_draco_mesh_compression) with
// glTF-Transform, on request: meshopt's codec is lossless on float positions, Draco quantizes
// them, so the compressed file is read back and the embed's warnings say how the mark fared.

import { extractFile } from './extract.js';
import { MeshmarkError } from './errors.js';
import { gltfIO, isBinary, readDocument, writeSameKind } from './gltf-io.js';
import type { MeshFile } from './mesh-file.js';
import { readBack } from './readback.js';
import type { EmbedReport } from './reports.js';

/** How a marked glTF may be re-compressed. */
export type Recompression = 'meshopt' | 'draco';

/** Bits per position coordinate Draco keeps: the finest it offers, so the mark loses least. */
const DRACO_POSITION_BITS = 16;

/**
 * A self-contained `.glb` or `.gltf` compressed with `method`, in the same container.
 *
 * @example
 * ```ts
 * import { compressGltf } from 'meshmark';
 *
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
  const doc = await readDocument(io, bytes, name, []);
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
  return writeSameKind(io, doc, isBinary(bytes, name));
}

/** What the read-back needs: the mark's passphrase, message and scheme, and the unmarked input. */
export interface MarkMade {
  key: string;
  message: string;
  scheme?: string;
  original: MeshFile;
}

/**
 * Re-compresses an embed's output in place (it must be one glTF file: a `.glb`, or a `.gltf`
 * with its buffers inside), reads the mark back from it, and adds a warning to `report` saying
 * how many bits came back wrong.
 *
 * @example
 * ```ts
 * await recompressOutput(files, report, 'meshopt', { key, message, original: input });
 * ```
 */
export async function recompressOutput(
  files: MeshFile[],
  report: EmbedReport,
  method: Recompression,
  mark: MarkMade,
): Promise<void> {
  const main = files[0];
  if (main === undefined || files.length !== 1 || !/\.(glb|gltf)$/i.test(main.name)) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      're-compression needs a glTF output held in one file (a .glb, or a .gltf with its buffers inside)',
    );
  }
  main.bytes = await compressGltf(main.bytes, main.name, method);
  const { original, ...read } = mark;
  const back = await readBack((informed) =>
    extractFile(main.bytes, main.name, informed ? { ...read, original } : read),
  );
  const how = method === 'draco' ? 'Draco (16-bit positions)' : 'meshopt';
  const errors = `${back.blindBitErrors} bit errors read alone, ${back.informedBitErrors} against the original`;
  report.warnings.push(
    back.blindBitErrors === 0 && back.informedBitErrors === 0
      ? `re-compressed with ${how}; the mark reads back exactly (${errors})`
      : `re-compressed with ${how}, which weakened the mark: ${errors}${back.informedDetected ? '' : ', not detected'}; keep the uncompressed file for the strongest mark`,
  );
}
