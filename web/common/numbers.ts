// Number formatting for the human-facing summaries (CLI and app): few significant digits, since
// the figures are estimates; the JSON output and the library keep full precision.

/** A percentage with 2 significant digits, e.g. "0.0069 %". */
export function percent(x: number): string {
  return `${x.toPrecision(2)} %`;
}

/** A probability: plain above 0.001, in exponent form below, e.g. "3.1e-12". */
export function probability(p: number): string {
  return p >= 1e-3 ? p.toPrecision(2) : p.toExponential(1);
}

/** Seconds with 2 decimals (or 3 significant digits when under 0.1 s). */
export function seconds(s: number): string {
  return s < 0.1 ? `${s.toPrecision(2)} s` : `${s.toFixed(2)} s`;
}
