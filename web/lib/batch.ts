// The file names of recipients' copies in batch marking (one marked copy per buyer, made from
// one PreparedMesh: see prepared.ts).

/**
 * A recipient id as part of a file name: letters, digits, `.`, `_` and `-` kept, every other
 * run of characters one `_`, no leading or trailing `.` or `_`, at most 64 characters. Different
 * ids can give the same name (`a b` and `a/b`); callers check for that.
 *
 * @example
 * ```ts
 * safeFileId('alice@example.com'); // 'alice_example.com'
 * safeFileId('../etc'); // 'etc'
 * ```
 */
export function safeFileId(id: string): string {
  return id
    .replace(/[^A-Za-z0-9._-]+/g, '_')
    .replace(/^[._]+|[._]+$/g, '')
    .slice(0, 64)
    .replace(/[._]+$/, '');
}

/**
 * The name of a recipient's copy: `<stem>.<safe id><ext>` (`spot.obj`, `alice` ->
 * `spot.alice.obj`). An id with nothing safe in it becomes `recipient`.
 *
 * @example
 * ```ts
 * copyFileName('scene.gltf', 'Bob Smith'); // 'scene.Bob_Smith.gltf' (its buffer: scene.Bob_Smith.bin)
 * ```
 */
export function copyFileName(inputName: string, id: string): string {
  const base = inputName.slice(inputName.lastIndexOf('/') + 1);
  const dot = base.lastIndexOf('.');
  const [stem, ext] = dot > 0 ? [base.slice(0, dot), base.slice(dot)] : [base, ''];
  return `${stem}.${safeFileId(id) || 'recipient'}${ext}`;
}
