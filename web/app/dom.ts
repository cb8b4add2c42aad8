// Typed access to the page's elements: a missing or mistyped id fails loudly at start-up
// instead of as an undefined later.

/** The element with `id`, checked to be a `type`. */
export function byId<T extends HTMLElement>(id: string, type: new () => T): T {
  const element = document.getElementById(id);
  if (!(element instanceof type)) throw new Error(`the page lacks #${id}`);
  return element;
}
