// `npm run bench:robustness`: every attack of the suite at every level on the shared meshes,
// blind and informed, for the robust scheme with the classic scheme's table beside it. Extra
// arguments pass through (e.g. --trials 1, --schemes robust, --attack crop).

import { runNativeBench } from './native-bench.mjs';

runNativeBench('robustness', ['stanford-bunny.obj', 'spot.obj', 'fandisk.obj', 'cow.obj']);
