// The page's side of the display worker: one shared worker, started on first use, that turns a
// plain mesh file into a three.js geometry, so the parsing does not run on the main thread.

import { BufferAttribute, BufferGeometry } from 'three';
import type { DisplayReply, DisplayRequest } from './display-worker.js';
import { modelExtension } from './files.js';

/** Whether the display worker reads this file (the rest load with their materials on the page). */
export function parsesInWorker(name: string): boolean {
  const ext = modelExtension(name);
  return ext === 'obj' || ext === 'off' || ext === 'ply' || ext === 'stl';
}

type Success = Extract<DisplayReply, { ok: true }>;

let worker: Worker | undefined;
let nextId = 1;
const pending = new Map<number, { resolve: (r: Success) => void; reject: (e: Error) => void }>();

function start(): Worker {
  const w = new Worker(new URL('./display-worker.ts', import.meta.url), { type: 'module' });
  w.addEventListener('message', (event: MessageEvent<DisplayReply>) => {
    const reply = event.data;
    const waiting = pending.get(reply.id);
    if (waiting === undefined) return;
    pending.delete(reply.id);
    if (reply.ok) waiting.resolve(reply);
    else waiting.reject(new Error(reply.message));
  });
  w.addEventListener('error', (event) => {
    for (const waiting of pending.values()) waiting.reject(new Error(event.message));
    pending.clear();
    w.terminate();
    worker = undefined;
  });
  return w;
}

function ask(request: Omit<DisplayRequest, 'id'>, transfer: ArrayBuffer[]): Promise<Success> {
  worker ??= start();
  const w = worker;
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject });
    w.postMessage({ ...request, id } as DisplayRequest, transfer);
  });
}

/** Reads an OBJ, OFF, PLY or STL file into a geometry in the display worker (bytes are copied). */
export async function parseInWorker(name: string, bytes: Uint8Array): Promise<BufferGeometry> {
  const copy = bytes.slice();
  const reply = await ask({ op: 'parse', name, bytes: copy }, [copy.buffer]);
  const { position, index, normal, color } = reply.mesh;
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(position, 3));
  if (index !== null) geometry.setIndex(new BufferAttribute(index, 1));
  if (normal !== undefined) geometry.setAttribute('normal', new BufferAttribute(normal, 3));
  if (color !== undefined) geometry.setAttribute('color', new BufferAttribute(color, 3));
  return geometry;
}
