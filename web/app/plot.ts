// Inline SVG plots of bit errors against attack strength, one per attack, drawn as a string
// (pure, no chart library): levels evenly spaced left (mild) to right (strong), 0 to 64 bit errors
// up the side, a filled marker where the mark was still detected and a hollow one where it was not.

/** One point: the level's label and what the read gave (undefined: not run yet or failed). */
export interface PlotPoint {
  level: string;
  bitErrors?: number;
  detected?: boolean;
}

/** One line of the plot, e.g. the informed reads. */
export interface PlotSeries {
  label: string;
  /** CSS class giving its colour (see style.css: informed, blind). */
  className: string;
  points: PlotPoint[];
}

const W = 320;
const H = 200;
const M = { left: 38, right: 12, top: 12, bottom: 40 };
const BITS = 64;

function escape(text: string): string {
  return text.replace(
    /[&<>"']/g,
    (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c] ?? c,
  );
}

/** The plot's sentence for screen readers, e.g. "informed: 0 bit errors at 0.05, 3 at 0.3". */
export function describePlot(series: PlotSeries[], unit: string): string {
  return series
    .map((s) => {
      const done = s.points.filter((p) => p.bitErrors !== undefined);
      if (done.length === 0) return `${s.label}: no results yet`;
      const parts = done.map(
        (p) =>
          `${p.bitErrors} at ${p.level}${unit ? ` ${unit}` : ''}${p.detected === false ? ' (not detected)' : ''}`,
      );
      return `${s.label}: bit errors ${parts.join(', ')}`;
    })
    .join('; ');
}

/**
 * What a series says about survival, in words: "found up to 10, lost at 30" (levels in the
 * order run, mild to strong), or "" before any result.
 *
 * @example
 * ```ts
 * survival({ label: 'blind', className: 'blind', points: [{ level: '5', detected: true }] }); // "found up to 5"
 * ```
 */
export function survival(series: PlotSeries): string {
  const done = series.points.filter((p) => p.detected !== undefined);
  if (done.length === 0) return '';
  const lost = done.find((p) => p.detected === false);
  const found = done.filter((p) => p.detected === true).at(-1);
  if (lost === undefined) return `found at every level run (up to ${found?.level})`;
  if (found === undefined) return `lost already at ${lost.level}`;
  return `found up to ${found.level}, lost at ${lost.level}`;
}

/**
 * An SVG document (as text) plotting bit errors (0 to 64) against the levels.
 *
 * @example
 * ```ts
 * plotSvg([{ label: 'informed', className: 'informed', points: [{ level: '5', bitErrors: 0, detected: true }] }], 'iterations');
 * ```
 */
export function plotSvg(series: PlotSeries[], unit: string): string {
  const levels = series[0]?.points.map((p) => p.level) ?? [];
  const plotW = W - M.left - M.right;
  const plotH = H - M.top - M.bottom;
  const x = (i: number): number =>
    M.left + (levels.length <= 1 ? plotW / 2 : (i * plotW) / (levels.length - 1));
  const y = (bits: number): number => M.top + plotH * (1 - bits / BITS);
  const out: string[] = [];
  out.push(
    `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${W} ${H}" role="img" aria-label="${escape(describePlot(series, unit))}">`,
  );
  for (const bits of [0, 16, 32, 48, 64]) {
    out.push(
      `<line class="grid" x1="${M.left}" x2="${W - M.right}" y1="${y(bits)}" y2="${y(bits)}"/>`,
      `<text x="${M.left - 6}" y="${y(bits) + 4}" text-anchor="end">${bits}</text>`,
    );
  }
  // 32 of 64 bits wrong is what a random guess scores.
  out.push(
    `<text x="${W - M.right}" y="${y(32) - 4}" text-anchor="end" opacity="0.6">chance level</text>`,
    `<line class="axis" x1="${M.left}" x2="${M.left}" y1="${M.top}" y2="${y(0)}"/>`,
    `<line class="axis" x1="${M.left}" x2="${W - M.right}" y1="${y(0)}" y2="${y(0)}"/>`,
  );
  levels.forEach((level, i) => {
    out.push(`<text x="${x(i)}" y="${y(0) + 15}" text-anchor="middle">${escape(level)}</text>`);
  });
  out.push(
    `<text x="${M.left + plotW / 2}" y="${H - 6}" text-anchor="middle" opacity="0.8">${escape(unit || 'level')}</text>`,
    `<text transform="translate(11 ${M.top + plotH / 2}) rotate(-90)" text-anchor="middle" opacity="0.8">bit errors</text>`,
  );
  for (const s of series) {
    const done = s.points.map((p, i) => ({ p, i })).filter(({ p }) => p.bitErrors !== undefined);
    if (done.length > 1) {
      const path = done.map(({ p, i }) => `${x(i)},${y(p.bitErrors ?? 0)}`).join(' ');
      out.push(`<polyline class="${s.className}" fill="none" stroke-width="2" points="${path}"/>`);
    }
    for (const { p, i } of done) {
      const fill = p.detected === false ? ' fill-opacity="0" stroke-width="2"' : '';
      out.push(
        `<circle class="${s.className}" cx="${x(i)}" cy="${y(p.bitErrors ?? 0)}" r="4"${fill}>` +
          `<title>${escape(`${s.label}, ${p.level} ${unit}: ${p.bitErrors} bit errors${p.detected === false ? ', not detected' : ', detected'}`)}</title></circle>`,
      );
    }
  }
  out.push('</svg>');
  return out.join('');
}
