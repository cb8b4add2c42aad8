// The library at the wasm boundary, on the real wasm build: every failure arrives as a
// MeshmarkError with a core code (never a RuntimeError trap, never INTERNAL), bad JS arguments are
// refused before the wasm, and the module keeps working after errors.

import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  MeshmarkError,
  coreVersion,
  embedFile,
  extractFile,
  toMeshmarkError,
  wasmMemoryBytes,
  type EmbedOptions,
} from '../../web/lib/index.js';
import { malformedFiles } from '../helpers/malformed.js';
import { fixture } from '../helpers/paths.js';

const spot = new Uint8Array(readFileSync(fixture('spot.obj')));
const options: EmbedOptions = { key: 'boundary', message: 'hi' };

/** Awaits `work` and returns the MeshmarkError it must fail with. */
async function failure(work: Promise<unknown>): Promise<MeshmarkError> {
  const error: unknown = await work.then(
    () => undefined,
    (e: unknown) => e,
  );
  expect(error).toBeInstanceOf(MeshmarkError);
  expect(error).not.toBeInstanceOf(WebAssembly.RuntimeError);
  return error as MeshmarkError;
}

describe('malformed files', () => {
  it.each(malformedFiles())(
    '$what ($name) fails with $code from embed and extract',
    async (bad) => {
      const calls = [
        () => embedFile(bad.bytes, bad.name, options),
        () => extractFile(bad.bytes, bad.name, { key: 'k' }),
      ];
      for (const call of calls) {
        const error = await failure(call());
        expect(error.code).toBe(bad.code);
        expect(error.message).toMatch(bad.mentions);
        expect(error.message).not.toMatch(/^\[/); // the [CODE] prefix is parsed off
      }
    },
  );

  it('random bytes under every extension fail with a core code, not a trap', async () => {
    let seed = 12345;
    const next = (): number => (seed = (seed * 1103515245 + 12345) % 2 ** 31);
    for (const ext of ['obj', 'ply', 'off', 'stl']) {
      for (let i = 0; i < 8; i++) {
        const bytes = Uint8Array.from({ length: 16 + (next() % 600) }, () => next() % 256);
        if (ext === 'ply' && i % 2 === 0) bytes.set(new TextEncoder().encode('ply\n'));
        const error = await failure(extractFile(bytes, `noise-${i}.${ext}`, { key: 'k' }));
        expect(error.code, `${ext} #${i}: ${error.message}`).not.toBe('INTERNAL');
      }
    }
  });

  it('a malformed original fails informed extraction with its code', async () => {
    const [badIndex] = malformedFiles();
    const error = await failure(
      extractFile(spot, 'spot.obj', {
        key: 'k',
        original: { bytes: badIndex!.bytes, name: badIndex!.name },
      }),
    );
    expect(error.code).toBe('INDEX_OUT_OF_RANGE');
  });
});

describe('arguments', () => {
  it('a message that is neither 8 bytes of text nor hex:16 digits is INVALID_ARGUMENT', async () => {
    expect(
      (await failure(embedFile(spot, 'spot.obj', { key: 'k', message: 'hex:xyz' }))).code,
    ).toBe('INVALID_ARGUMENT');
    expect(
      (await failure(embedFile(spot, 'spot.obj', { key: 'k', message: 'much too long' }))).code,
    ).toBe('INVALID_ARGUMENT');
  });

  it('wrong JS types are refused before reaching the wasm', async () => {
    const asAny = (v: unknown) => v as never;
    expect((await failure(embedFile(asAny([1, 2, 3]), 'a.obj', options))).code).toBe(
      'INVALID_ARGUMENT',
    );
    expect((await failure(embedFile(spot, 'a.obj', { ...options, key: asAny(42) }))).code).toBe(
      'INVALID_ARGUMENT',
    );
    expect(
      (await failure(embedFile(spot, 'a.obj', { ...options, strength: Number.NaN }))).code,
    ).toBe('INVALID_ARGUMENT');
    expect(
      (
        await failure(
          extractFile(spot, 'a.obj', { key: 'k', original: asAny({ bytes: 'x', name: 'o.obj' }) }),
        )
      ).code,
    ).toBe('INVALID_ARGUMENT');
  });
});

describe('the module after errors', () => {
  it('still marks and reads a valid file, and frees what it allocated', async () => {
    for (const bad of malformedFiles()) await failure(embedFile(bad.bytes, bad.name, options));
    const { bytes, report } = await embedFile(spot, 'spot.obj', options);
    expect(report.format).toBe('OBJ');
    expect(bytes.length).toBeGreaterThan(0);
    const found = await extractFile(bytes, 'spot.obj', {
      key: options.key,
      message: options.message,
    });
    expect(found).toMatchObject({ detected: true, message: 'hi', bitErrors: 0, evidence: 'blind' });

    // Repeated embeds must not grow wasm memory without bound: FileOutput is freed each time.
    const after = wasmMemoryBytes();
    for (let i = 0; i < 3; i++) await embedFile(spot, 'spot.obj', options);
    expect(wasmMemoryBytes()).toBeLessThanOrEqual(after * 1.5);
  });

  it('reports its version', async () => {
    expect(await coreVersion()).toMatch(/^\d+\.\d+\.\d+/);
  });
});

describe('toMeshmarkError', () => {
  it('parses the core code and keeps the human message', () => {
    const e = toMeshmarkError(new Error('[NO_FACES] the mesh has no usable triangles'));
    expect(e).toMatchObject({ code: 'NO_FACES', message: 'the mesh has no usable triangles' });
  });

  it('calls a trap or an unknown code INTERNAL, a bug to report', () => {
    expect(toMeshmarkError(new WebAssembly.RuntimeError('unreachable')).code).toBe('INTERNAL');
    expect(toMeshmarkError(new Error('[SOMETHING] x')).code).toBe('INTERNAL');
    expect(toMeshmarkError('odd').message).toMatch(/bug in meshmark/);
  });
});
