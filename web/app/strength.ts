// What the strength control means, in words: the distortion it allows (RMS displacement in % of
// the bounding-box diagonal, and in model units when the model is known) and how robust it is.
// Pure functions, so the wording is testable without a page.

/** The strengths the slider offers (the robust scheme's RMS displacement, % of the diagonal). */
export const STRENGTHS = [0.002, 0.003, 0.004, 0.006, 0.0085, 0.012, 0.016, 0.024, 0.032, 0.05];

/** The slider position of the core's default strength (0.0085 %). */
export const DEFAULT_STRENGTH_INDEX = 4;

/** The two lines shown under the slider. */
export interface StrengthWords {
  distortion: string;
  robustness: string;
}

function units(x: number): string {
  return x >= 0.01 ? x.toPrecision(2) : x.toExponential(1);
}

/** Below this many vertices a model has noticeably less margin at a given strength. */
const SMALL_MODEL = 20_000;

/**
 * Describes `strength` (in % of the diagonal); `diagonal` (model units) adds the absolute size,
 * `vertices` the caveat for small models (robustness grows with the square root of the count).
 *
 * @example
 * ```ts
 * strengthWords(0.008).distortion; // "Moves vertices by 0.008 % of the bounding-box diagonal (RMS)."
 * ```
 */
export function strengthWords(
  strength: number,
  diagonal?: number,
  vertices?: number,
): StrengthWords {
  const absolute =
    diagonal !== undefined && diagonal > 0
      ? `, about ${units((diagonal * strength) / 100)} model units on this model`
      : '';
  const distortion = `Moves vertices by ${strength} % of the bounding-box diagonal (RMS)${absolute}.`;
  let robustness: string;
  if (strength < 0.004) {
    robustness = 'Gentle: the hardest to see, but strong noise or smoothing may wipe it out.';
  } else if (strength < 0.008) {
    robustness =
      'Light: invisible; survives light noise, smoothing and quantization, less margin than the default.';
  } else if (strength < 0.012) {
    robustness =
      'The default: survives typical noise, smoothing and quantization; with the original at hand, also simplification, cropping and re-posing.';
  } else if (strength < 0.03) {
    robustness = 'Strong: more margin against heavy edits; still invisible on most models.';
  } else {
    robustness =
      'Strongest: the most robust; the displacement may start to show on smooth, shiny surfaces.';
  }
  if (vertices !== undefined && vertices < SMALL_MODEL) {
    robustness +=
      ` This model has only ${vertices.toLocaleString('en')} vertices, so the margin is smaller:` +
      ' read alone the mark survives only light edits; raise the strength for more.';
  }
  return { distortion, robustness: `${robustness} The robustness report (4) measures it.` };
}
