// The page's entry: wires the four sections (Mark, Compare, Verify, Robustness), opens with the
// sample model so marking works at once, and registers the offline cache. No byte leaves the page.

import { setupCompare } from './compare.js';
import { setupMark } from './mark.js';
import { registerOffline } from './offline.js';
import { setupRobustness } from './robustness.js';
import { setupVerify } from './verify.js';

const showCompare = setupCompare();
const showRobustness = setupRobustness();
const mark = setupMark((marked) => {
  void showCompare(marked);
  showRobustness(marked);
});
setupVerify();
void mark.loadSample();
registerOffline();
