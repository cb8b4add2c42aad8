// `npm run bench:false-positives`: unmarked meshes (as they are, noisy, simplified, cropped) and
// marked meshes under wrong keys, blind and informed, random keys; prints detections and how the
// reported p-values compare with the observed rates. Extra arguments pass through (--keys N).

import { runNativeBench } from './native-bench.mjs';

runNativeBench('false_positives', [
  'stanford-bunny.obj',
  'spot.obj',
  'fandisk.obj',
  'cow.obj',
  'teapot.obj',
  // Identical parts: a blind read of a doubtful copy also tries the orders a turn could give.
  'CesiumMilkTruck.glb',
]);
