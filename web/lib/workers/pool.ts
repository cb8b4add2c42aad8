// The caller's side of a pool of meshmark workers: starts them on first use, runs one operation
// at a time (a coordinator worker prepares the mesh and the pool shares its patch jobs out over
// every worker), forwards progress, and on abort or crash replaces the workers it had to stop.

import { MeshmarkError, type ErrorCode } from '../errors.js';
import type { CoreProgress } from '../progress.js';
import type { Reply, Request } from './protocol.js';
import { spawnWorker, type WorkerHandle } from './transport.js';

/** The code a call rejects with when its AbortSignal fired (or the pool was terminated). */
export const ABORTED: ErrorCode = 'ABORTED';

type Outgoing = Request extends infer R
  ? R extends { id: number }
    ? Omit<R, 'id'>
    : never
  : never;

interface Pending {
  resolve(result: unknown): void;
  reject(error: Error): void;
  progress?: CoreProgress;
  jobs?(jobs: Uint32Array[], run: number): void;
}

interface Slot {
  handle: WorkerHandle;
  pending: Map<number, Pending>;
  /** Settles once the worker has loaded its core. */
  loaded: Promise<unknown>;
  /** Set once the worker is terminated: why, for anything sent to it after. */
  stoppedWith?: Error;
}

/** How the pool reaches its core: the worker script and the wasm each worker loads. */
export interface PoolSetup {
  size: number;
  workerUrl?: URL;
  /** What each worker loads: undefined for its default, else a URL's text or a compiled module. */
  wasm(): Promise<string | WebAssembly.Module | undefined>;
}

function aborted(why = 'the operation was aborted'): MeshmarkError {
  return new MeshmarkError(ABORTED, why);
}

/** Rejects as soon as `signal` fires, else settles as `work` does. */
function abortable<T>(work: Promise<T>, signal: AbortSignal | undefined): Promise<T> {
  if (signal === undefined) return work;
  return new Promise<T>((resolve, reject) => {
    const onAbort = (): void => reject(aborted());
    if (signal.aborted) onAbort();
    signal.addEventListener('abort', onAbort, { once: true });
    work.then(resolve, reject).finally(() => signal.removeEventListener('abort', onAbort));
  });
}

/** A fixed number of workers, each with its own wasm instance, started on first use. */
export class Pool {
  private readonly slots: (Slot | undefined)[];
  private tail: Promise<unknown> = Promise.resolve();
  private nextId = 1;
  private ended = false;

  constructor(private readonly setup: PoolSetup) {
    this.slots = Array.from({ length: setup.size }, () => undefined);
  }

  /** Starts every worker not running yet and waits until each has loaded its core. */
  async start(): Promise<void> {
    if (this.ended) throw aborted('the worker pool was terminated');
    await Promise.all(this.slots.map((_, i) => this.slot(i).loaded));
  }

  /** Stops every worker; waiting and later calls reject with ABORTED. */
  terminate(): void {
    this.ended = true;
    for (const slot of this.slots) this.stop(slot, aborted('the worker pool was terminated'));
  }

  /**
   * Runs one request on the coordinator worker. A `run` request on a pool of more than one
   * shares its patch jobs over every worker; the spectra progress is then counted here.
   */
  call(
    request: Outgoing & { op: 'run' | 'embedWhole' },
    transfer: Transferable[],
    progress: CoreProgress | undefined,
    signal: AbortSignal | undefined,
  ): Promise<unknown> {
    const turn = this.tail.then(() => {
      if (this.ended) throw aborted('the worker pool was terminated');
      if (signal?.aborted) throw aborted();
      return this.operate(request, transfer, progress, signal);
    });
    this.tail = turn.catch(() => undefined);
    return abortable(turn, signal);
  }

  private async operate(
    request: Outgoing & { op: 'run' | 'embedWhole' },
    transfer: Transferable[],
    progress: CoreProgress | undefined,
    signal: AbortSignal | undefined,
  ): Promise<unknown> {
    const share = request.op === 'run' && this.slots.length > 1;
    // Whatever stops this operation early (abort, a failed job) stops every worker still busy
    // with it: the wasm cannot be interrupted, and a coordinator would wait for bases forever.
    let stopped = false;
    const stopAll = (error: Error): void => {
      stopped = true;
      for (const slot of this.slots)
        if (slot !== undefined && slot.pending.size > 0) this.stop(slot, error);
    };
    const onAbort = (): void => stopAll(aborted());
    signal?.addEventListener('abort', onAbort, { once: true });
    // A callback that throws fails its call (not the pool's message handler).
    const report: CoreProgress = (phase, done, total) => {
      try {
        progress?.(phase, done, total);
      } catch (e) {
        stopAll(e instanceof Error ? e : new Error(String(e)));
      }
    };
    try {
      const outgoing = (request.op === 'run' ? { ...request, share } : request) as Outgoing;
      const coordinator = this.slot(0);
      return await this.send(coordinator, outgoing, transfer, {
        progress: (phase, done, total) => {
          if (!(share && phase === 'spectra')) report(phase, done, total);
        },
        jobs: (jobs, run) => {
          this.solveAll(jobs, report, () => stopped).then(
            (bases) => {
              const buffers = bases.map((b) => b.basis.buffer as ArrayBuffer);
              if (!stopped) coordinator.handle.post({ op: 'bases', id: run, bases }, buffers);
            },
            (error: unknown) => stopAll(error instanceof Error ? error : new Error(String(error))),
          );
        },
      });
    } finally {
      stopped = true;
      signal?.removeEventListener('abort', onAbort);
    }
  }

  /** Solves every non-empty job, two in flight per worker so none waits on a round trip. */
  private async solveAll(
    jobs: Uint32Array[],
    progress: CoreProgress,
    stopped: () => boolean,
  ): Promise<{ patch: number; basis: Float64Array }[]> {
    const todo = jobs.flatMap((job, patch) => (job.length > 0 ? [{ job, patch }] : []));
    const bases: { patch: number; basis: Float64Array }[] = [];
    let next = 0;
    progress('spectra', 0, todo.length);
    const lane = async (worker: number): Promise<void> => {
      for (let item = todo[next++]; item !== undefined && !stopped(); item = todo[next++]) {
        const basis = (await this.send(this.slot(worker), { op: 'solve', job: item.job }, [
          item.job.buffer,
        ])) as Float64Array;
        bases.push({ patch: item.patch, basis });
        progress('spectra', bases.length, todo.length);
      }
    };
    await Promise.all(this.slots.flatMap((_, i) => [lane(i), lane(i)]));
    return bases;
  }

  private slot(i: number): Slot {
    const existing = this.slots[i];
    if (existing !== undefined) return existing;
    const pending = new Map<number, Pending>();
    const handle = spawnWorker(this.setup.workerUrl, {
      message: (reply) => this.receive(slot, reply),
      failure: (message) =>
        this.stop(slot, new MeshmarkError('INTERNAL', `a meshmark worker failed: ${message}`)),
    });
    const slot: Slot = { handle, pending, loaded: Promise.resolve() };
    this.slots[i] = slot;
    // A worker that cannot load its core is dropped, so the next call tries a fresh one.
    slot.loaded = this.setup
      .wasm()
      .then((w) => this.post(slot, { op: 'init', wasm: w }, []))
      .catch((e: unknown) => {
        this.stop(slot, e instanceof Error ? e : new Error(String(e)));
        throw e;
      });
    return slot;
  }

  /** Terminates `slot`'s worker (a fresh one starts on next use) and fails what it had. */
  private stop(slot: Slot | undefined, error: Error): void {
    const i = slot === undefined ? -1 : this.slots.indexOf(slot);
    if (slot === undefined || i < 0) return;
    this.slots[i] = undefined;
    slot.stoppedWith = error;
    slot.handle.terminate();
    for (const waiting of slot.pending.values()) waiting.reject(error);
    slot.pending.clear();
  }

  private async send(
    slot: Slot,
    request: Outgoing,
    transfer: Transferable[],
    hooks: Omit<Pending, 'resolve' | 'reject'> = {},
  ): Promise<unknown> {
    await slot.loaded;
    return this.post(slot, request, transfer, hooks);
  }

  private post(
    slot: Slot,
    request: Outgoing,
    transfer: Transferable[],
    hooks: Omit<Pending, 'resolve' | 'reject'> = {},
  ): Promise<unknown> {
    const id = this.nextId++;
    if (slot.stoppedWith !== undefined) return Promise.reject(slot.stoppedWith);
    return new Promise((resolve, reject) => {
      slot.pending.set(id, { resolve, reject, ...hooks });
      slot.handle.keepAlive(true);
      try {
        slot.handle.post({ ...request, id } as Request, transfer);
      } catch (e) {
        slot.pending.delete(id);
        reject(new MeshmarkError('INVALID_ARGUMENT', `could not send to the worker: ${String(e)}`));
      }
    });
  }

  private receive(slot: Slot, reply: Reply): void {
    const waiting = slot.pending.get(reply.id);
    if (waiting === undefined) return;
    switch (reply.type) {
      case 'progress':
        waiting.progress?.(reply.phase, reply.done, reply.total);
        return;
      case 'jobs':
        waiting.jobs?.(reply.jobs, reply.id);
        return;
      case 'done':
      case 'failed':
        slot.pending.delete(reply.id);
        if (slot.pending.size === 0) slot.handle.keepAlive(false);
        if (reply.type === 'done') waiting.resolve(reply.result);
        else waiting.reject(new MeshmarkError(reply.code as ErrorCode, reply.message));
    }
  }
}
