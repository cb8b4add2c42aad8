// The real-asset test set (tests/fixtures/assets/assets.json): each asset marked at the default
// strength and read back untouched, blind and informed, with 0 bit errors. A known failure of
// today's build is declared in the manifest and runs as `it.fails`, so a fix makes it fail loudly
// until the manifest says so too.

import { readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { embedFile, extractFile, type ExtractReport } from '../../dist/lib/index.js';
import { root } from '../helpers/paths.js';

interface Asset {
  name: string;
  file: string;
  expect?: { blind?: 'fails'; error?: string };
}

const manifest = JSON.parse(
  readFileSync(join(root, 'tests', 'fixtures', 'assets', 'assets.json'), 'utf8'),
) as { assets: Asset[] };
const key = 'asset set passphrase';
const message = 'asset-21';

describe.each(manifest.assets)('$name', (asset) => {
  const bytes = new Uint8Array(readFileSync(join(root, asset.file)));
  const name = basename(asset.file);

  if (asset.expect?.error) {
    const code = asset.expect.error;
    it(`is refused with ${code}`, async () => {
      await expect(embedFile(bytes, name, { key, message })).rejects.toMatchObject({ code });
    });
    return;
  }

  // One embed shared by the reads below; vitest runs a file's tests in order.
  let marked: Uint8Array | undefined;
  const markedBytes = async () =>
    (marked ??= (await embedFile(bytes, name, { key, message })).bytes);
  const expectExact = (found: ExtractReport) =>
    expect(found).toMatchObject({ detected: true, bitErrors: 0, message });

  it('reads back informed with 0 bit errors', async () => {
    const original = { bytes, name };
    expectExact(await extractFile(await markedBytes(), name, { key, message, original }));
  });

  const blind = asset.expect?.blind === 'fails' ? it.fails : it;
  const known = asset.expect?.blind === 'fails' ? ' (known failure, issue 21)' : '';
  blind(`reads back blind with 0 bit errors${known}`, async () => {
    expectExact(await extractFile(await markedBytes(), name, { key, message }));
  });
});
