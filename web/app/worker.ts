// The Web Worker that runs the wasm core, so a long embed never freezes the page. It loads the
// core once and answers requests in order; result buffers are transferred, not copied.
// The page cancels by terminating the worker: the wasm cannot be interrupted from inside.

import {
  attackFile,
  attackSuite,
  coreVersion,
  embedFile,
  extractFile,
  parseRecipients,
  ready,
  toMeshmarkError,
  traceReport,
} from '../lib/index.js';
import type { Results, WorkerReply, WorkerRequest } from './protocol.js';

const loading = ready();

async function run(request: WorkerRequest): Promise<Results[keyof Results]> {
  await loading;
  const started = performance.now();
  const took = (): number => (performance.now() - started) / 1000;
  switch (request.op) {
    case 'embed': {
      // A .gltf's external buffers go in as siblings; every file written comes back in `files`,
      // the main one first, then the rewritten buffers under the names the main file now uses.
      const { bytes, name, options, siblings } = request;
      const result = await embedFile(bytes, name, {
        ...options,
        ...(siblings.length > 0 ? { siblings } : {}),
      });
      return {
        bytes: result.bytes,
        extra: result.files.slice(1),
        report: result.report,
        seconds: took(),
      };
    }
    case 'extract': {
      const { siblings, originalSiblings } = request;
      const original = request.options.original;
      const report = await extractFile(request.bytes, request.name, {
        ...request.options,
        ...(siblings.length > 0 ? { siblings } : {}),
        ...(original !== undefined && originalSiblings.length > 0
          ? { original: { ...original, siblings: originalSiblings } }
          : {}),
      });
      if (request.recipients === undefined) return { report, seconds: took() };
      // The list is read here, with the key: an older manifest's derived payloads need it.
      const key = request.options.key;
      const recipients = await parseRecipients(request.recipients, { key });
      const trace = await traceReport(report, recipients, { key });
      return { report, trace, seconds: took() };
    }
    case 'version':
      return { version: await coreVersion() };
    case 'suite':
      return { suite: await attackSuite() };
    case 'attackRead': {
      const { bytes, name, attack, level, seed, key, message, original } = request;
      const attacked = await attackFile(bytes, name, { attack, level, seed });
      // Same name: the attacked file keeps the input's format (a new file where the attack
      // changes the connectivity).
      const informed = await extractFile(attacked.bytes, name, { key, message, original });
      const blind = request.blind
        ? await extractFile(attacked.bytes, name, { key, message })
        : undefined;
      return { attack: attacked.report, informed, blind, seconds: took() };
    }
  }
}

async function answer(request: WorkerRequest): Promise<WorkerReply> {
  try {
    return { id: request.id, ok: true, result: await run(request) };
  } catch (e) {
    const error = toMeshmarkError(e);
    return { id: request.id, ok: false, code: error.code, message: error.message };
  }
}

self.addEventListener('message', (event: MessageEvent<WorkerRequest>) => {
  void answer(event.data).then((reply) => {
    const transfer: Transferable[] = [];
    if (reply.ok && 'bytes' in reply.result) {
      transfer.push(reply.result.bytes.buffer as ArrayBuffer);
      for (const file of reply.result.extra) transfer.push(file.bytes.buffer as ArrayBuffer);
    }
    self.postMessage(reply, { transfer });
  });
});
