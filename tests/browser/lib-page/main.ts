// The library page's entry: puts the run each test drives on globalThis (meshmarkScale for
// scale.test.ts, meshmarkWorkerCheck for workers.test.ts). It uses the modules' exports rather
// than importing them for their effects, which the package's "sideEffects": false lets Vite drop.

import { meshmarkScale } from './scale.js';
import { meshmarkWorkerCheck } from './workers.js';

Object.assign(globalThis, { meshmarkScale, meshmarkWorkerCheck });
