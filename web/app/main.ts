// The page's entry: wires the four sections (Mark, Compare, Verify, Robustness), opens with the
// sample model so marking works at once, and registers the offline cache. No byte leaves the page.

import { setupCompare } from './compare.js';
import { byId } from './dom.js';
import { guardPageDrops } from './drop.js';
import { setupMark, type Marked } from './mark.js';
import { registerOffline } from './offline.js';
import { setupRobustness } from './robustness.js';
import { setupVerify } from './verify.js';

const showCompare = setupCompare();
const showRobustness = setupRobustness();
const verify = setupVerify();
let lastMarked: Marked | undefined;
const mark = setupMark((marked) => {
  lastMarked = marked;
  void showCompare(marked);
  showRobustness(marked);
});
// "Verify this copy": the marked file as the suspect and the model it came from as the original.
byId('mark-to-verify', HTMLButtonElement).addEventListener('click', () => {
  if (lastMarked === undefined) return;
  const suspect = new File([lastMarked.bytes as Uint8Array<ArrayBuffer>], lastMarked.name);
  const resources = new Map(lastMarked.original.resources);
  for (const file of lastMarked.extras) {
    resources.set(file.name, new File([file.bytes as Uint8Array<ArrayBuffer>], file.name));
  }
  verify.use({ main: suspect, resources }, lastMarked.original);
  byId('verify', HTMLElement).scrollIntoView({ behavior: 'smooth' });
});
guardPageDrops();
void mark.loadSample();
registerOffline();
