// Posting with transferred buffers where possible: a buffer that cannot be transferred (Node's
// pooled Buffers, for one) makes the message go again with everything copied.

/**
 * Calls `send` with `transfer`, and again with nothing to transfer if that throws.
 *
 * @example
 * ```ts
 * postOrCopy((t) => worker.postMessage(message, t), [bytes.buffer]);
 * ```
 */
export function postOrCopy(
  send: (transfer: Transferable[]) => void,
  transfer: Transferable[],
): void {
  try {
    send(transfer);
  } catch (e) {
    if (transfer.length === 0) throw e;
    send([]);
  }
}
