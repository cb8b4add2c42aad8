// examples/node-batch.mjs: marks one model for several buyers with meshmark's embedFile (one
// copy per buyer, each carrying that buyer's name) and reads every copy back before it is sent.
//
//   node examples/node-batch.mjs MODEL OUTDIR --key SECRET BUYER...   (names of up to 8 bytes)

import { mkdir, readFile, writeFile } from 'node:fs/promises';
import { basename, extname, join } from 'node:path';
import { parseArgs } from 'node:util';
import { embedFile, extractFile } from 'meshmark';

const { values, positionals } = parseArgs({
  options: { key: { type: 'string' } },
  allowPositionals: true,
});
const [model, outDir, ...buyers] = positionals;
if (model === undefined || outDir === undefined || buyers.length === 0 || !values.key) {
  console.error('usage: node node-batch.mjs MODEL OUTDIR --key SECRET BUYER...');
  process.exit(2);
}

const input = await readFile(model);
const name = basename(model);
const ext = extname(name);
await mkdir(outDir, { recursive: true });

let failed = 0;
for (const buyer of buyers) {
  const { bytes, report } = await embedFile(input, name, { key: values.key, message: buyer });
  // Blind reading is the quick check that this copy carries this buyer; a copy that does not
  // (a mesh too small or too quantized to hold the mark) is reported instead of sent.
  const found = await extractFile(bytes, name, { key: values.key, message: buyer });
  const out = join(outDir, `${basename(name, ext)}.${buyer}${ext}`);
  if (found.detected && found.bitErrors === 0) {
    await writeFile(out, bytes);
    console.log(`${buyer}: ${out} (RMS ${report.mrmsPercent.toFixed(4)} % of the diagonal)`);
  } else {
    failed++;
    console.error(
      `${buyer}: the mark did not read back (${found.bitErrors} bit errors); not written`,
    );
  }
}
process.exitCode = failed === 0 ? 0 : 1;
