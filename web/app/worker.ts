// The Web Worker that runs the wasm core, so a long embed never freezes the page. It loads the
// core once and answers requests in order; result buffers are transferred, not copied.
// The page cancels by terminating the worker: the wasm cannot be interrupted from inside.

import {
  attackFile,
  attackSuite,
  coreVersion,
  embedFile,
  extractFile,
  ready,
  toMeshmarkError,
} from '../lib/index.js';
import type { Results, WorkerReply, WorkerRequest } from './protocol.js';

const loading = ready();

async function run(request: WorkerRequest): Promise<Results[keyof Results]> {
  await loading;
  const started = performance.now();
  const took = (): number => (performance.now() - started) / 1000;
  switch (request.op) {
    case 'embed': {
      // request.siblings (a .gltf's external .bin buffers) travel this far; the library's
      // embedFile reads one file, so they reach the core when it takes a file set (the core's
      // embed_files on the formats branch). A .glb or a .gltf with embedded buffers needs none.
      const { bytes, report } = await embedFile(request.bytes, request.name, request.options);
      return { bytes, report, seconds: took() };
    }
    case 'extract': {
      const report = await extractFile(request.bytes, request.name, request.options);
      return { report, seconds: took() };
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
    const transfer = reply.ok && 'bytes' in reply.result ? [reply.result.bytes.buffer] : [];
    self.postMessage(reply, { transfer });
  });
});
