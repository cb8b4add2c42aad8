// How a failure is worded for people, the same in the CLI and the app: problems with a file are
// prefixed with its name; a bad option (INVALID_ARGUMENT) is about what was typed, not the file.

import type { MeshmarkError } from '../lib/index.js';

/** "cow.obj: face 5 refers to vertex 99, ..." or, for a bad option, just the message. */
export function failureText(label: string, error: MeshmarkError): string {
  return error.code === 'INVALID_ARGUMENT' ? error.message : `${label}: ${error.message}`;
}
