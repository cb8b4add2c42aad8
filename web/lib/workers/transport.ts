// Starting one worker and talking to it the same way in both environments: a module Web Worker in
// browsers (written as `new Worker(new URL('./worker.js', import.meta.url), ...)` so bundlers
// such as Vite find and bundle it) and a worker_threads Worker in Node.

import { nodeBuiltin } from '../node.js';
import { postOrCopy } from './post.js';
import type { Reply, Request } from './protocol.js';

/** One started worker, whichever kind. */
export interface WorkerHandle {
  post(request: Request, transfer: Transferable[]): void;
  /** Node only: whether the worker should keep the process alive (it should while busy). */
  keepAlive(busy: boolean): void;
  terminate(): void;
}

/** Where to send what the worker says, and news of its failure (a crash, a load error). */
export interface WorkerEvents {
  message(reply: Reply): void;
  failure(message: string): void;
}

/** What this module uses of a worker_threads Worker (typed here: no @types/node in browsers). */
interface NodeWorker {
  on(event: 'message', listener: (reply: Reply) => void): void;
  on(event: 'error' | 'messageerror', listener: (error: Error) => void): void;
  on(event: 'exit', listener: (code: number) => void): void;
  postMessage(message: unknown, transfer: readonly unknown[]): void;
  ref(): void;
  unref(): void;
  terminate(): Promise<number>;
}

const NODE_SCRIPT = './worker.js';

/**
 * Starts a worker running worker.js (or the script at `url`).
 *
 * @example
 * ```ts
 * const handle = spawnWorker(undefined, { message: console.log, failure: console.error });
 * handle.post({ op: 'init', id: 1 }, []);
 * ```
 */
export function spawnWorker(url: URL | undefined, events: WorkerEvents): WorkerHandle {
  const threads = nodeBuiltin<{ Worker: new (url: URL) => NodeWorker }>('node:worker_threads');
  if (threads !== undefined) {
    // Not a literal `new URL('./worker.js', ...)`: bundlers would copy the script as a raw
    // asset for this branch, which browsers never take.
    const worker = new threads.Worker(url ?? new URL(NODE_SCRIPT, import.meta.url));
    let ended = false;
    worker.on('message', (reply: Reply) => events.message(reply));
    worker.on('error', (error: Error) => events.failure(error.message));
    worker.on('messageerror', (error: Error) => events.failure(error.message));
    worker.on('exit', (code: number) => {
      if (!ended) events.failure(`the worker exited with code ${code}`);
    });
    return {
      post: (request, transfer) =>
        postOrCopy((t) => worker.postMessage(request, t as never), transfer),
      keepAlive: (busy) => (busy ? worker.ref() : worker.unref()),
      terminate: () => {
        ended = true;
        void worker.terminate();
      },
    };
  }
  const worker =
    url !== undefined
      ? new Worker(url, { type: 'module' })
      : new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.addEventListener('message', (event: MessageEvent<Reply>) => events.message(event.data));
  worker.addEventListener('error', (event) => {
    event.preventDefault();
    events.failure(event.message || 'the worker failed to start');
  });
  worker.addEventListener('messageerror', () => events.failure('a message could not be read'));
  return {
    post: (request, transfer) => postOrCopy((t) => worker.postMessage(request, t), transfer),
    keepAlive: () => undefined,
    terminate: () => worker.terminate(),
  };
}
