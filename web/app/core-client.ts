// The page's side of the core worker: starts it, sends requests with their input buffers
// transferred, and resolves each request's promise from its reply (errors as MeshmarkError).

import { MeshmarkError, type EmbedOptions, type ExtractOptions } from '../lib/index.js';
import type { Results, WorkerReply, WorkerRequest } from './protocol.js';

type Pending = { resolve: (value: never) => void; reject: (error: Error) => void };

/** Runs meshmark operations in a Web Worker. */
export class CoreClient {
  private readonly worker = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' });
  private readonly pending = new Map<number, Pending>();
  private nextId = 1;

  constructor() {
    this.worker.addEventListener('message', (event: MessageEvent<WorkerReply>) => {
      const reply = event.data;
      const waiting = this.pending.get(reply.id);
      if (waiting === undefined) return;
      this.pending.delete(reply.id);
      if (reply.ok) waiting.resolve(reply.result as never);
      else waiting.reject(new MeshmarkError(reply.code, reply.message));
    });
    this.worker.addEventListener('error', (event) => {
      // A worker that failed to start (or died) fails every request still waiting.
      const error = new MeshmarkError('INTERNAL', `the meshmark worker failed: ${event.message}`);
      for (const waiting of this.pending.values()) waiting.reject(error);
      this.pending.clear();
    });
  }

  private send<R>(request: Omit<WorkerRequest, 'id'>, transfer: ArrayBuffer[]): Promise<R> {
    const id = this.nextId++;
    return new Promise<R>((resolve, reject) => {
      this.pending.set(id, { resolve: resolve as (value: never) => void, reject });
      this.worker.postMessage({ ...request, id }, transfer);
    });
  }

  /** Marks a file; `bytes` is transferred to the worker (unusable here afterwards). */
  embed(bytes: Uint8Array, name: string, options: EmbedOptions): Promise<Results['embed']> {
    return this.send({ op: 'embed', bytes, name, options }, [bytes.buffer as ArrayBuffer]);
  }

  /** Looks for a mark; `bytes` and the original's bytes are transferred to the worker. */
  extract(bytes: Uint8Array, name: string, options: ExtractOptions): Promise<Results['extract']> {
    const transfer = [bytes.buffer as ArrayBuffer];
    if (options.original !== undefined) transfer.push(options.original.bytes.buffer as ArrayBuffer);
    return this.send({ op: 'extract', bytes, name, options }, transfer);
  }
}
