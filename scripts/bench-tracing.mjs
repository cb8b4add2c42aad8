// `npm run bench:tracing`: 1 to 5 buyers of a list of 1,000 combine their marked copies (mean,
// median, region, vertex), attack them (none, noise 0.1 %, simplification 50 %) and leak; each
// leak is read informed and blind and the whole list traced. Prints colluders named, innocents
// accused, the smallest colluder bound and the trace's seconds. `-- --calibrate` runs innocent
// lists, wrong keys and unmarked meshes instead; `-- --trials N` sets the trials a row.

import { runNativeBench } from './native-bench.mjs';

runNativeBench('tracing', ['fandisk.obj', 'spot.obj', 'stanford-bunny.obj', 'CesiumMilkTruck.glb']);
