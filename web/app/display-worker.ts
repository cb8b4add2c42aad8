// The display worker: reads plain mesh files (OBJ, OFF, PLY, STL) into flat arrays, and fits the
// overlay's approximate registration, off the main thread, so huge models keep the page responsive.

import { align, type Alignment } from './align.js';
import { parseMesh, type MeshArrays } from './mesh-parse.js';

/** A request: a file to read, or two point samples to register. */
export type DisplayRequest =
  | { id: number; op: 'parse'; name: string; bytes: Uint8Array }
  | { id: number; op: 'align'; suspect: Float32Array; original: Float32Array };

/** The reply: the arrays or the fit, or why it failed. */
export type DisplayReply =
  | { id: number; ok: true; mesh: MeshArrays }
  | { id: number; ok: true; alignment: Alignment }
  | { id: number; ok: false; message: string };

self.addEventListener('message', (event: MessageEvent<DisplayRequest>) => {
  const request = event.data;
  const { id } = request;
  try {
    if (request.op === 'align') {
      const alignment = align(request.suspect, request.original);
      self.postMessage({ id, ok: true, alignment } satisfies DisplayReply);
      return;
    }
    const mesh = parseMesh(request.name, request.bytes);
    const transfer = [mesh.position, mesh.index, mesh.normal, mesh.color]
      .filter((array) => array !== undefined && array !== null)
      .map((array) => array.buffer as ArrayBuffer);
    self.postMessage({ id, ok: true, mesh } satisfies DisplayReply, { transfer });
  } catch (error) {
    const message = error instanceof Error ? error.message : String(error);
    self.postMessage({ id, ok: false, message } satisfies DisplayReply);
  }
});
