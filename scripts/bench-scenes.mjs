// `npm run bench:scenes`: a marked model (fandisk) inside bigger OBJ scenes built from the
// other meshes (crate/src/bin/scenes.rs): found / bit errors / seconds, blind and informed,
// untouched and under similarity, noise 0.1 % and simplification 50 % of the whole scene, then
// false finds over the same scenes without the mark. Extra arguments pass through
// (--trials N, --false-keys K, or mesh paths: the first is marked).

import { runNativeBench } from './native-bench.mjs';

runNativeBench('scenes', ['fandisk.obj', 'cow.obj', 'spot.obj', 'teapot.obj']);
