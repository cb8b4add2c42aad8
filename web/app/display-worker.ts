// The display worker: reads plain mesh files (OBJ, OFF, PLY, STL) into flat arrays off the main
// thread, so huge models keep the page responsive.

import { parseMesh, type MeshArrays } from './mesh-parse.js';

/** A request: a file to read. */
export type DisplayRequest = { id: number; op: 'parse'; name: string; bytes: Uint8Array };

/** The reply: the arrays, or why it failed. */
export type DisplayReply =
  { id: number; ok: true; mesh: MeshArrays } | { id: number; ok: false; message: string };

self.addEventListener('message', (event: MessageEvent<DisplayRequest>) => {
  const request = event.data;
  const { id } = request;
  try {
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
