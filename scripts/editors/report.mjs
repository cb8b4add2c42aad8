// The bench:editors table: one row per tool case, one column per asset, each cell the blind and
// informed bit errors of that output, with the failing cells marked.

/** A read is exact when the mark is detected and every bit of the message comes back. */
export const exact = (read) => read !== undefined && read.detected && read.bitErrors === 0;

/** One half of a cell: the bit errors, `*` when the mark was not detected, `err` on a throw. */
function half(read) {
  if (!read) return '-';
  if (read.error) return 'err';
  return `${read.bitErrors}${read.detected ? '' : '*'}`;
}

/** A cell: `blind / informed  seconds`, led by ✗ when either read is not exact. */
export function cell(row) {
  if (!row) return '';
  if (row.skipped) return `skip (${row.skipped})`;
  if (!row.ok) return '✗ tool failed';
  const failed = !exact(row.blind) || !exact(row.informed);
  return `${failed ? '✗ ' : ''}${half(row.blind)} / ${half(row.informed)}  ${row.seconds.toFixed(1)}s`;
}

/** The table as text lines, for `rows` of `{ asset, case, ... }` in run order. */
export function table(rows) {
  const assets = [...new Set(rows.map((r) => r.asset))];
  const cases = [...new Set(rows.map((r) => r.case))];
  const at = new Map(rows.map((r) => [`${r.asset}\n${r.case}`, r]));
  const grid = [['case', ...assets]];
  for (const c of cases) grid.push([c, ...assets.map((a) => cell(at.get(`${a}\n${c}`)))]);
  const widths = grid[0].map((_, k) => Math.max(...grid.map((line) => line[k].length)));
  const lines = grid.map((line) =>
    line
      .map((s, k) => s.padEnd(widths[k]))
      .join(' | ')
      .trimEnd(),
  );
  lines.splice(1, 0, widths.map((w) => '-'.repeat(w)).join('-|-'));
  return lines;
}

export const legend = [
  'Each cell: blind / informed bit errors of the 64-bit message (* = mark not detected,',
  "err = the read threw), then the tool's seconds. ✗ marks a cell where either read is not",
  'exact (detected with 0 bit errors). "untouched" is the marked file itself.',
];

/** Failures worth a line of their own under the table: tool errors and read errors. */
export function problems(rows) {
  const out = [];
  for (const r of rows) {
    if (r.ok === false) out.push(`${r.asset}, ${r.case}: the tool failed: ${r.error}`);
    for (const side of ['blind', 'informed'])
      if (r[side]?.error) out.push(`${r.asset}, ${r.case}: ${side} read threw: ${r[side].error}`);
  }
  return out;
}

/** A bit error count as the robustness summary prints a BER: `0`, else two decimals. */
const ber = (bitErrors) => (bitErrors === 0 ? '0' : (bitErrors / 64).toFixed(2));

const SUPERSCRIPT = '⁰¹²³⁴⁵⁶⁷⁸⁹';
const mark = (n) => [...String(n)].map((d) => SUPERSCRIPT[Number(d)]).join('');

/**
 * The rows as a Markdown table in the style of the robustness bench's summary (bench-robustness
 * prints it under that one): a row per tool case, a column per asset, each cell the informed BER
 * with the blind BER in brackets, `\*` where bits read wrong but the mark was detected, and `—`
 * where the case did not run or a read threw, its reason in a numbered note under the table.
 */
export function markdown(rows) {
  const assets = [...new Set(rows.map((r) => r.asset))];
  const cases = [...new Set(rows.map((r) => r.case))];
  const at = new Map(rows.map((r) => [`${r.asset}\n${r.case}`, r]));
  const notes = [];
  const note = (reason) => {
    reason = reason.replace(/\s+/g, ' ').trim();
    if (!notes.includes(reason)) notes.push(reason);
    return `—${mark(notes.indexOf(reason) + 1)}`;
  };
  const half = (read, side) => {
    if (read.error) return note(`the ${side} read threw: ${read.error}`);
    const errors = read.bitErrors ?? 64;
    return `${ber(errors)}${errors > 0 && read.detected ? '\\*' : ''}`;
  };
  const cellOf = (row) => {
    if (!row) return '—';
    if (row.skipped) return note(`skipped: ${row.skipped}`);
    if (!row.ok) return note(`the tool failed: ${row.error}`);
    return `${half(row.informed, 'informed')} (${half(row.blind, 'blind')})`;
  };
  const label = (c) => (c === 'untouched' ? 'untouched (the marked file)' : c);
  const escape = (s) => s.replaceAll('|', '\\|');
  const lines = [
    `| editor case | ${assets.join(' | ')} |`,
    `| --- |${' ---: |'.repeat(assets.length)}`,
  ];
  for (const c of cases) {
    const cells = assets.map((a) => escape(cellOf(at.get(`${a}\n${c}`))));
    lines.push(`| ${escape(label(c))} | ${cells.join(' | ')} |`);
  }
  if (notes.length) lines.push('', ...notes.map((n, k) => `- ${mark(k + 1)} ${n}`));
  return lines;
}
