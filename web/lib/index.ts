// meshmark's npm API: mark a mesh and find the mark again, entirely in this process (the wasm
// core runs locally; no mesh is sent anywhere), at three levels: files, typed arrays and three.js
// geometry, plus a prepared mesh for many copies, and tracing which recipients of a list a copy
// names. Re-exports the typed wrappers.

export type {
  EmbedReport,
  CopyReport,
  ExtractReport,
  QuantizationCheck,
  RegistrationTransform,
  SoftEvidence,
} from './reports.js';
export type { MeshFile } from './mesh-file.js';
export { embedFile } from './embed.js';
export type { EmbedOptions, EmbedResult } from './embed.js';
export { extractFile } from './extract.js';
export type { ExtractOptions } from './extract.js';
export { attackFile, attackSuite } from './attack.js';
export type { AttackOptions, AttackReport, AttackResult, AttackSpec } from './attack.js';
export { compressionOf, decompressGltf } from './decompress.js';
export {
  ALL_EXTENSIONS,
  FOREIGN_EXTENSIONS,
  foreignFormat,
  formatName,
  readForeign,
} from './formats/index.js';
export type { ForeignFormat, ForeignMesh } from './formats/index.js';
export type { Decompressed } from './decompress.js';
export { compressGltf } from './recompress.js';
export type { Recompression } from './recompress.js';
export { MeshmarkError, toMeshmarkError } from './errors.js';
export type { CoreErrorCode, ErrorCode } from './errors.js';
export { ready, wasmMemoryBytes } from './loader.js';
export type { WasmSource } from './loader.js';
export { coreVersion } from './version.js';
export { embedPositions, extractPositions } from './arrays.js';
export type {
  EmbedPositionsOptions,
  EmbedPositionsResult,
  ExtractPositionsOptions,
  IndexArray,
  PositionArray,
} from './arrays.js';
export { embedGeometry, extractGeometry, verifyScene } from './three.js';
export type {
  EmbedGeometryOptions,
  EmbedGeometryResult,
  EmbedSceneResult,
  ExtractGeometryOptions,
  GeometrySource,
  NormalsMode,
} from './three.js';
export { PreparedMesh, prepareFile, prepareMesh } from './prepared.js';
export type {
  PrepareOptions,
  PreparedEmbedOptions,
  PreparedExtractOptions,
  PreparedMarkOptions,
} from './prepared.js';
export type { OnProgress, Progress } from './progress.js';
export { copyFileName, safeFileId } from './batch.js';
export { messagePayload, parseManifest, parseRecipients, recipientMessage } from './recipients.js';
export type { PayloadKind, Recipient } from './recipients.js';
export { FALSE_ACCUSATION, traceFile, traceReport } from './trace.js';
export type {
  RecipientTrace,
  TracedReport,
  TraceFileOptions,
  TraceOptions,
  TraceReport,
} from './trace.js';
export { createMeshmarkWorker } from './workers/index.js';
export type {
  MeshArrays,
  MeshmarkWorker,
  MeshmarkWorkerOptions,
  PositionsEmbedOptions,
  PositionsEmbedResult,
  PositionsExtractOptions,
  WorkerCallOptions,
} from './workers/index.js';
