// The worker entry (a Web Worker module or a Node worker_threads worker, told apart at start):
// loads its own wasm instance, then answers the pool's requests. Requests are handled as they
// arrive, so a run waiting for its shared bases still solves jobs sent to it meanwhile.

import { toMeshmarkError } from '../errors.js';
import { ready } from '../loader.js';
import { nodeBuiltin } from '../node.js';
import type { CoreProgress } from '../progress.js';
import { run, solve } from './operations.js';
import { postOrCopy } from './post.js';
import type { Reply, Request } from './protocol.js';

interface Port {
  post(reply: Reply, transfer?: Transferable[]): void;
  listen(handler: (request: Request) => void): void;
}

/** What this module uses of worker_threads' parentPort (typed here: no @types/node in browsers). */
interface NodePort {
  postMessage(message: unknown, transfer: readonly unknown[]): void;
  on(event: 'message', listener: (request: Request) => void): void;
}

interface WorkerScopeLike {
  postMessage(message: unknown, transfer: Transferable[]): void;
  addEventListener(type: 'message', listener: (event: MessageEvent<Request>) => void): void;
}

/** worker_threads' parentPort in Node, else the Web Worker's own scope. */
function port(): Port {
  const parent = nodeBuiltin<{ parentPort: NodePort | null }>('node:worker_threads')?.parentPort;
  const send: (reply: Reply, transfer: Transferable[]) => void = parent
    ? (reply, transfer) => parent.postMessage(reply, transfer as never)
    : (reply, transfer) => (globalThis as unknown as WorkerScopeLike).postMessage(reply, transfer);
  return {
    post: (reply, transfer = []) => postOrCopy((t) => send(reply, t), transfer),
    listen: parent
      ? (handler) => parent.on('message', handler)
      : (handler) =>
          (globalThis as unknown as WorkerScopeLike).addEventListener('message', (event) =>
            handler(event.data),
          ),
  };
}

const parent = port();
const waitingBases = new Map<number, (bases: { patch: number; basis: Float64Array }[]) => void>();

/** Forwards core progress, at most one message per percent of each phase. */
function progressFor(id: number): CoreProgress {
  let last = '';
  return (phase, done, total) => {
    const step = `${phase}:${total > 0 ? Math.floor((done * 100) / total) : done}`;
    if (step === last) return;
    last = step;
    parent.post({ type: 'progress', id, phase, done, total });
  };
}

/** Buffers of the values a reply carries, to transfer rather than copy. */
function buffersOf(value: unknown, into: Transferable[] = []): Transferable[] {
  if (ArrayBuffer.isView(value)) {
    if (value.buffer instanceof ArrayBuffer && !into.includes(value.buffer))
      into.push(value.buffer);
  } else if (Array.isArray(value)) {
    for (const v of value) buffersOf(v, into);
  } else if (typeof value === 'object' && value !== null) {
    for (const v of Object.values(value)) buffersOf(v, into);
  }
  return into;
}

async function handle(request: Request): Promise<unknown> {
  switch (request.op) {
    case 'init':
      return ready(request.wasm);
    case 'run':
      return run(
        request.source,
        request.scheme,
        request.action,
        progressFor(request.id),
        request.share
          ? (jobs) =>
              new Promise((resolve) => {
                waitingBases.set(request.id, resolve);
                parent.post({ type: 'jobs', id: request.id, jobs }, buffersOf(jobs));
              })
          : undefined,
      );
    case 'solve':
      return solve(request.job);
    case 'embedWhole': {
      const { embedFile } = await import('../embed.js');
      return embedFile(request.bytes, request.name, request.options as never);
    }
    case 'bases':
      waitingBases.get(request.id)?.(request.bases);
      waitingBases.delete(request.id);
      return undefined;
  }
}

parent.listen((request) => {
  handle(request).then(
    (result) => {
      // `bases` only wakes the run it belongs to, which answers for itself.
      if (request.op === 'bases') return;
      parent.post({ type: 'done', id: request.id, result }, buffersOf(result));
    },
    (thrown: unknown) => {
      const error = toMeshmarkError(thrown);
      parent.post({ type: 'failed', id: request.id, code: error.code, message: error.message });
    },
  );
});
