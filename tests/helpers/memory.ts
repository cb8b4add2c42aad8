// Chromium's memory as the machine sees it: the proportional set size (PSS, so pages shared
// between its processes count once) summed over every Chromium process, sampled while a
// benchmark runs; its peak is what a scan costs the user's machine, workers included.

import { readdirSync, readFileSync } from 'node:fs';
import { CHROMIUM } from './browser.js';

function chromiumPssBytes(): number {
  let total = 0;
  for (const pid of readdirSync('/proc')) {
    if (!/^\d+$/.test(pid)) continue;
    try {
      const cmd = readFileSync(`/proc/${pid}/cmdline`, 'utf8');
      if (!cmd.startsWith(CHROMIUM) && !cmd.includes('/chromium/chromium')) continue;
      const rollup = readFileSync(`/proc/${pid}/smaps_rollup`, 'utf8');
      const kb = /^Pss:\s+(\d+) kB/m.exec(rollup);
      if (kb) total += Number(kb[1]) * 1024;
    } catch {
      // The process ended while it was read.
    }
  }
  return total;
}

/**
 * Samples Chromium's summed PSS every `ms` until `stop()`, which returns the peak in bytes.
 *
 * @example
 * ```ts
 * const peak = sampleChromiumMemory();
 * await page.evaluate(work);
 * console.log(`peak ${(peak.stop() / 2 ** 20).toFixed(0)} MiB`);
 * ```
 */
export function sampleChromiumMemory(ms = 200): { stop(): number } {
  let peak = chromiumPssBytes();
  const timer = setInterval(() => {
    peak = Math.max(peak, chromiumPssBytes());
  }, ms);
  return {
    stop() {
      clearInterval(timer);
      return Math.max(peak, chromiumPssBytes());
    },
  };
}
