// The reports the core returns, as typed objects: what an embed did and what an extraction found
// (field names as in the CLI's JSON). Every level of the library (files, arrays, three.js,
// prepared meshes, workers) returns these same two shapes.

/** For quantized glTF positions: the mark as read back from the written file. */
export interface QuantizationCheck {
  /** Bits per stored coordinate. */
  bits: number;
  /** Payload bits read wrong from the output alone. */
  blindBitErrors: number;
  /** Payload bits read wrong from the output against the input. */
  informedBitErrors: number;
  /** Whether the informed reading still detects the mark. */
  informedDetected: boolean;
}

/** What an embed did (field names as in the CLI's JSON). */
export interface EmbedReport {
  /** Scheme used. */
  scheme: string;
  /** Strength used. */
  strength: number;
  /** Carriers used. */
  capacity: number;
  /** Patches the mesh was split into. */
  patches: number;
  /** Vertices in the file. */
  vertices: number;
  /** Vertices after welding coincident positions: the ones the computation sees. */
  weldedVertices: number;
  /** Triangles after welding. */
  faces: number;
  /** The 64-bit payload embedded, 16 lowercase hex digits. */
  payload: string;
  /** Root mean square vertex displacement, % of the bounding-box diagonal. */
  mrmsPercent: number;
  /** Symmetric Hausdorff distance between input and output, % of the diagonal. */
  hausdorffPercent: number;
  /** Largest vertex displacement, % of the diagonal. */
  maxDisplacementPercent: number;
  /** File format of input and output, e.g. "OBJ". */
  format: string;
  /** What the user should know about the output (decoded compression, weakening quantization). */
  warnings: string[];
  /** Present when glTF positions are stored quantized (`KHR_mesh_quantization`). */
  quantization?: QuantizationCheck;
}

/**
 * The similarity an informed read's registration found, mapping the suspect's coordinates onto
 * the original's: `x -> scale * rotation * x + translation`.
 */
export interface RegistrationTransform {
  /** Uniform scale factor. */
  scale: number;
  /** Rotation, 3x3 row-major. */
  rotation: number[];
  /** Translation, after scaling and rotating. */
  translation: number[];
  /** The whole transform as a 4x4 matrix, column-major (three.js `Matrix4.fromArray` order). */
  matrix: number[];
}

/** What an extraction found (field names as in the CLI's JSON). */
export interface ExtractReport {
  /** The payload read, 16 lowercase hex digits. */
  payload: string;
  /** The payload as text, when it is text. */
  message: string | null;
  /** Whether a mark made with this key is present. */
  detected: boolean;
  /** Chance that an unmarked mesh, or a wrong key, scores at least this high. */
  pValue: number;
  /** Bits that differ from `options.message`, when it was given. */
  bitErrors?: number;
  /**
   * When a message was given: a bound on the chance that a file without this key's mark of that
   * message (unmarked, or marked under another key) scores as high against its codeword. A
   * candidate test on the soft evidence, so it holds where the 64 bits cannot be decoded.
   */
  messagePValue?: number;
  /**
   * When a message was given: whether its mark is present (`messagePValue` at most 1e-6).
   * `detected` is then true as well, even when the payload read differs from the message.
   */
  messageFound?: boolean;
  /** "blind" (suspect alone) or "informed" (against the original). */
  evidence: 'blind' | 'informed';
  /**
   * The format the suspect came in (`OBJ`, `GLB`, `3MF`, `FBX`, `USDZ`, ...), when its name or
   * content tells; set by the library, not the core.
   */
  format?: string;
  /** Scheme used. */
  scheme: string;
  /** Carriers that voted. */
  carriers: number;
  /** Bits with no surviving carrier: payload bits (classic, robust blind) or coded bits of the 210-bit codeword (robust informed). */
  erasedBits: number;
  /**
   * `log10` of `pValue`, which stays meaningful where `pValue` itself underflows to 0. The core
   * always sends it; optional so that reports written by hand (tests, fixtures) still type-check.
   */
  log10PValue?: number;
  /** Informed: RMS distance of the registered suspect to the original, % of the diagonal. */
  registrationRmsPercent?: number;
  /** Informed: share of the suspect that overlaps the original after registration. */
  overlap?: number;
  /** Informed: original vertices with no suspect surface near them. */
  erasedVertices?: number;
  /**
   * Informed: share of the original's vertices the suspect covers (`1 − erasedVertices / n`):
   * how much of the original was found, where `overlap` is how much of the suspect (or of the
   * part or piece read) the original explains.
   */
  originalFound?: number;
  /** Informed: the registration's transform of the suspect onto the original. */
  transform?: RegistrationTransform;
  /** The robust scheme's soft evidence, which tracing tests recipients against. */
  soft?: SoftEvidence;
  /**
   * Where in a bigger suspect the mark was found, when it was not the whole file: a named part
   * (OBJ object or group, glTF mesh) or a connected piece (`connected piece around (x, y, z)`).
   */
  part?: string;
  /**
   * The other places of the suspect that hold this key's mark (the message asked for or another),
   * each apart from `part` and from one another: several copies, or several marked models, in
   * one file.
   */
  copies?: CopyReport[];
}

/** Another place of a suspect the mark was found in (see {@link ExtractReport.copies}). */
export interface CopyReport {
  /** The part or piece, named as {@link ExtractReport.part} names one. */
  part: string;
  /** The payload read there, 16 lowercase hex digits. */
  payload: string;
  /** That payload as text, when it is text. */
  message: string | null;
  /** Its p-value, paid for the readings of its kind as the reported one's is. */
  pValue: number;
  /** `log10` of `pValue`. */
  log10PValue: number;
  /** Bits that differ from `options.message`, when it was given. */
  bitErrors?: number;
  /** When a message was given: whether its mark is there. */
  messageFound?: boolean;
  /** Informed: the transform taking that place onto the original. */
  transform?: RegistrationTransform;
}

/** One soft value per transmitted bit of a robust read, positive where it reads 1. */
export interface SoftEvidence {
  /** "informed": the 210 coded bits; "blind": the 64 payload bits. */
  layer: 'informed' | 'blind';
  values: number[];
  /** Blind: the prior weight of the reading's quantizer level; 1 for informed evidence. */
  weight: number;
  /** Blind: the soft values at the default reading, when the decoder chose another one. */
  alternate?: number[];
  /**
   * How many readings the read chose this one among; tracing pays that factor: 2 where it
   * chose among two structures (marks made before the weld changed are read with the legacy
   * one too), 2 where an informed suspect was also read at the vertices a simplifier kept,
   * 4 where both. Absent means 1.
   */
  structures?: number;
}
