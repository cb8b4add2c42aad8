// The verification report a user attaches to a takedown request: a JSON document with SHA-256
// hashes of the files checked, the parameters, the core's full result, the verdict in words and
// a timestamp. The passphrase itself is never written into it.

import type { ExtractReport } from '../lib/index.js';
import type { Verdict } from './words.js';

/** A file as the report identifies it. */
export interface HashedFile {
  name: string;
  bytes: number;
  /** Lower-case hex SHA-256, or a note when the browser offers no crypto.subtle. */
  sha256: string;
}

/** Everything the report says. */
export interface VerificationReport {
  tool: string;
  coreVersion: string;
  createdAt: string;
  files: { suspect: HashedFile; original?: HashedFile };
  parameters: {
    evidence: ExtractReport['evidence'];
    scheme: string;
    expectedMessage?: string;
    passphrase: string;
  };
  verdict: Verdict;
  result: ExtractReport;
}

/** SHA-256 of `bytes` as hex; crypto.subtle exists on https and localhost pages only. */
export async function sha256(bytes: Uint8Array): Promise<string> {
  if (globalThis.crypto?.subtle === undefined) {
    return 'unavailable: the page is not served from a secure origin';
  }
  const digest = await crypto.subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>);
  return [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('');
}

/** Identifies a file for the report. */
export async function hashedFile(name: string, bytes: Uint8Array): Promise<HashedFile> {
  return { name, bytes: bytes.byteLength, sha256: await sha256(bytes) };
}

/** Assembles the report; `now` is injectable so the output is testable. */
export function verificationReport(input: {
  suspect: HashedFile;
  original?: HashedFile;
  expectedMessage?: string;
  coreVersion: string;
  verdict: Verdict;
  result: ExtractReport;
  now?: Date;
}): VerificationReport {
  return {
    tool: 'meshmark browser app',
    coreVersion: input.coreVersion,
    createdAt: (input.now ?? new Date()).toISOString(),
    files: { suspect: input.suspect, ...(input.original ? { original: input.original } : {}) },
    parameters: {
      evidence: input.result.evidence,
      scheme: input.result.scheme,
      ...(input.expectedMessage ? { expectedMessage: input.expectedMessage } : {}),
      passphrase: 'given, not recorded',
    },
    verdict: input.verdict,
    result: input.result,
  };
}

/** "suspect.obj" -> "suspect.verification.json". */
export function reportName(suspect: string): string {
  const dot = suspect.lastIndexOf('.');
  return `${dot > 0 ? suspect.slice(0, dot) : suspect}.verification.json`;
}
