// `npm run bench:robustness`: every attack of the suite at every level, blind and informed, for
// the robust scheme with the classic scheme's table beside it, on the shared meshes and the
// real-asset set's bench assets (multi-part glTF models: DamagedHelmet, GlassVaseFlowers, the
// Duck, CesiumMilkTruck), then the robust scheme over all of them as one Markdown table (the
// README's). Extra arguments pass through (e.g. --trials 1, --schemes robust, --attack crop).

import { join } from 'node:path';
import { runNativeBench } from './native-bench.mjs';
import { root } from './tools.mjs';

const asset = (name) => join(root, 'tests', 'fixtures', 'assets', name);

runNativeBench('robustness', [
  'stanford-bunny.obj',
  'spot.obj',
  'fandisk.obj',
  'cow.obj',
  'Duck.glb',
  'CesiumMilkTruck.glb',
  asset('DamagedHelmet.glb'),
  asset('GlassVaseFlowers.glb'),
]);
