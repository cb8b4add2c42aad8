// The page's side of a core worker: starts it on first use, sends requests with their input
// buffers transferred, resolves each request from its reply (errors as MeshmarkError), and
// cancels by terminating the worker (the wasm cannot be interrupted); the next request starts a new one.

import {
  MeshmarkError,
  type EmbedOptions,
  type ExtractOptions,
  type MeshFile,
} from '../lib/index.js';
import type { Results, WorkerReply, WorkerRequest } from './protocol.js';

type Pending = { resolve: (value: never) => void; reject: (error: Error) => void };

/** The error a request rejects with when it was cancelled. */
export class Cancelled extends Error {
  constructor() {
    super('cancelled');
    this.name = 'Cancelled';
  }
}

/** Runs meshmark operations in a Web Worker of its own. */
export class CoreClient {
  private worker: Worker | undefined;
  private readonly pending = new Map<number, Pending>();
  private nextId = 1;

  private start(): Worker {
    const worker = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' });
    worker.addEventListener('message', (event: MessageEvent<WorkerReply>) => {
      const reply = event.data;
      const waiting = this.pending.get(reply.id);
      if (waiting === undefined) return;
      this.pending.delete(reply.id);
      if (reply.ok) waiting.resolve(reply.result as never);
      else waiting.reject(new MeshmarkError(reply.code, reply.message));
    });
    worker.addEventListener('error', (event) => {
      // A worker that failed to start (or died, e.g. out of memory) fails what is still waiting.
      const error = new MeshmarkError('INTERNAL', `the meshmark worker failed: ${event.message}`);
      this.failAll(error);
      worker.terminate();
      if (this.worker === worker) this.worker = undefined;
    });
    return worker;
  }

  private failAll(error: Error): void {
    for (const waiting of this.pending.values()) waiting.reject(error);
    this.pending.clear();
  }

  /** Whether a request is in flight. */
  get busy(): boolean {
    return this.pending.size > 0;
  }

  /** Stops whatever runs: terminates the worker and rejects every waiting request with {@link Cancelled}. */
  cancel(): void {
    this.worker?.terminate();
    this.worker = undefined;
    this.failAll(new Cancelled());
  }

  /** Sends one request; `transfer` lists the buffers handed over to the worker. */
  send<K extends keyof Results>(
    request: Extract<WorkerRequest, { op: K }> extends infer R ? Omit<R, 'id'> : never,
    transfer: ArrayBuffer[] = [],
  ): Promise<Results[K]> {
    this.worker ??= this.start();
    const worker = this.worker;
    const id = this.nextId++;
    return new Promise<Results[K]>((resolve, reject) => {
      this.pending.set(id, { resolve: resolve as (value: never) => void, reject });
      worker.postMessage({ ...request, id }, transfer);
    });
  }

  /**
   * Marks a file; `bytes` is transferred to the worker (unusable here afterwards). `siblings` are
   * the files it refers to (a .gltf's buffers), copied.
   */
  embed(
    bytes: Uint8Array,
    name: string,
    options: EmbedOptions,
    siblings: MeshFile[] = [],
  ): Promise<Results['embed']> {
    return this.send<'embed'>({ op: 'embed', bytes, name, options, siblings }, [
      bytes.buffer as ArrayBuffer,
    ]);
  }

  /**
   * Looks for a mark; `bytes` and the original's bytes are transferred to the worker. `siblings`
   * are the files the suspect and the original refer to (a .gltf's buffers), copied.
   * `recipients`, a recipients list's text (CSV or batch manifest), is traced against the read.
   */
  extract(
    bytes: Uint8Array,
    name: string,
    options: ExtractOptions,
    siblings: { suspect: MeshFile[]; original: MeshFile[] } = { suspect: [], original: [] },
    recipients?: string,
  ): Promise<Results['extract']> {
    const transfer = [bytes.buffer as ArrayBuffer];
    if (options.original !== undefined) transfer.push(options.original.bytes.buffer as ArrayBuffer);
    return this.send<'extract'>(
      {
        op: 'extract',
        bytes,
        name,
        options,
        siblings: siblings.suspect,
        originalSiblings: siblings.original,
        recipients,
      },
      transfer,
    );
  }
}
