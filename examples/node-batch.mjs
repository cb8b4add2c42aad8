// examples/node-batch.mjs: marks one model for several buyers with meshmark's prepared mesh (one
// copy per buyer, each carrying the payload derived from the passphrase and the buyer's id), checks
// that every copy names its buyer before it is sent, and writes the list as OUTDIR/buyers.csv for
// `meshmark extract --recipients` to trace a leaked copy with later.
//
//   node examples/node-batch.mjs MODEL OUTDIR --key SECRET BUYER...

import { mkdir, readFile, writeFile } from 'node:fs/promises';
import { basename, extname, join } from 'node:path';
import { parseArgs } from 'node:util';
import { prepareFile, traceFile } from 'meshmark';

const { values, positionals } = parseArgs({
  options: { key: { type: 'string' } },
  allowPositionals: true,
});
const [model, outDir, ...buyers] = positionals;
if (model === undefined || outDir === undefined || buyers.length === 0 || !values.key) {
  console.error('usage: node node-batch.mjs MODEL OUTDIR --key SECRET BUYER...');
  process.exit(2);
}

const key = values.key;
const input = await readFile(model);
const name = basename(model);
const ext = extname(name);
const recipients = buyers.map((id, i) => ({ id, line: i + 2 }));
await mkdir(outDir, { recursive: true });

let failed = 0;
const prepared = await prepareFile(input, name); // the spectral work, once for every copy
try {
  for (const buyer of buyers) {
    const { bytes, report } = prepared.embedFile({ key, recipient: buyer });
    // Tracing the copy alone (blind) against the whole list is the quick check that it names
    // this buyer and nobody else; a copy that does not (a mesh too small or too quantized to
    // hold the mark) is reported instead of sent.
    const { trace } = await traceFile(bytes, name, { key, recipients });
    const out = join(outDir, `${basename(name, ext)}.${buyer}${ext}`);
    if (trace.named.length === 1 && trace.named[0] === buyer) {
      await writeFile(out, bytes);
      console.log(`${buyer}: ${out} (RMS ${report.mrmsPercent.toFixed(4)} % of the diagonal)`);
    } else {
      failed++;
      console.error(
        `${buyer}: the copy does not name its buyer (named: ${trace.named}); not written`,
      );
    }
  }
} finally {
  prepared.dispose();
}
await writeFile(join(outDir, 'buyers.csv'), `id\n${buyers.join('\n')}\n`);
process.exitCode = failed === 0 ? 0 : 1;
