// The display worker: reads plain mesh files (OBJ, OFF, PLY, STL) into flat arrays off the main
// thread and hands them back transferred, so showing a huge model keeps the page responsive.

import { parseMesh, type MeshArrays } from './mesh-parse.js';

/** A request: the file to read. */
export interface DisplayRequest {
  id: number;
  name: string;
  bytes: Uint8Array;
}

/** The reply: the arrays, or why the file could not be read. */
export type DisplayReply =
  { id: number; ok: true; mesh: MeshArrays } | { id: number; ok: false; message: string };

self.addEventListener('message', (event: MessageEvent<DisplayRequest>) => {
  const { id, name, bytes } = event.data;
  try {
    const mesh = parseMesh(name, bytes);
    const transfer = [mesh.position, mesh.index, mesh.normal, mesh.color]
      .filter((array) => array !== undefined && array !== null)
      .map((array) => array.buffer as ArrayBuffer);
    self.postMessage({ id, ok: true, mesh } satisfies DisplayReply, { transfer });
  } catch (error) {
    const message = error instanceof Error ? error.message : String(error);
    self.postMessage({ id, ok: false, message } satisfies DisplayReply);
  }
});
