// The Web Worker that runs the wasm core, so a long embed never freezes the page. It loads the
// core once and answers requests in order; the marked file's buffer is transferred, not copied.

import { embedFile, extractFile, ready, toMeshmarkError } from '../lib/index.js';
import type { WorkerReply, WorkerRequest } from './protocol.js';

const loading = ready();

async function answer(request: WorkerRequest): Promise<WorkerReply> {
  try {
    await loading;
    const started = performance.now();
    if (request.op === 'embed') {
      const { bytes, report } = await embedFile(request.bytes, request.name, request.options);
      const seconds = (performance.now() - started) / 1000;
      return { id: request.id, ok: true, result: { bytes, report, seconds } };
    }
    const report = await extractFile(request.bytes, request.name, request.options);
    const seconds = (performance.now() - started) / 1000;
    return { id: request.id, ok: true, result: { report, seconds } };
  } catch (e) {
    const error = toMeshmarkError(e);
    return { id: request.id, ok: false, code: error.code, message: error.message };
  }
}

self.addEventListener('message', (event: MessageEvent<WorkerRequest>) => {
  void answer(event.data).then((reply) => {
    const transfer = reply.ok && 'bytes' in reply.result ? [reply.result.bytes.buffer] : [];
    self.postMessage(reply, { transfer });
  });
});
