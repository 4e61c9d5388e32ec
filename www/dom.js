// @ts-check
// Small DOM helpers the controls share.

/**
 * A page element by id, typed as any of the kinds the page looks up (inputs, selects,
 * buttons, canvases, tables, details, progress bars): each id names one of them in
 * index.html. `value` is a string, or a progress bar's number.
 * @typedef {Omit<HTMLInputElement & HTMLSelectElement, 'value'> & HTMLCanvasElement & Pick<HTMLTableElement, 'tBodies'> & Pick<HTMLDetailsElement, 'open'> & {value: any}} Control
 */

/** @type {(id: string) => Control} */
export const $ = (id) => /** @type {Control} */ (document.getElementById(id));

/**
 * An `<option>` with a `title` (the registry's description and citation).
 * @param {string} value
 * @param {string} text
 * @param {string} [title]
 */
export function option(value, text, title) {
  const o = new Option(text, value);
  if (title) o.title = title;
  return o;
}

/**
 * Sets a select to `value`, adding an option for a value it does not offer (e.g. from a link);
 * an option added so earlier and no longer shown is removed.
 * @param {HTMLSelectElement} sel
 * @param {string} value
 * @param {string} [text]
 */
export function selectValue(sel, value, text = value) {
  for (const o of [...sel.options]) if (o.dataset.extra && o.value !== value) o.remove();
  if (![...sel.options].some((o) => o.value === value)) {
    const o = option(value, text);
    o.dataset.extra = '1';
    sel.add(o);
  }
  sel.value = value;
}
