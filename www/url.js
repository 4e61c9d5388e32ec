// @ts-check
// The shared link: `#s=<scenario JSON>` and, in race mode, `&race=<JSON list of controllers>`;
// `&js=<base64 of the code>` once "your controller" ran (or came from a link).
// The scenario carries the virtual world (`virtual`, absent for the open plane) and the
// turning speed (`turn_speed`, absent for instant turns), so links made before either
// existed load as the open plane with instant turns.
import { st, readLink } from './state.js';
import { say, errText } from './messages.js';
import { linkCode, codeFromLink } from './user-controller.js';

const PARTS = ['translation', 'reset', 'curvature'];

/**
 * A controller read from a link: `{translation, reset, curvature}`, or a `[t, r, c]` array
 * (links made before controllers were objects); throws on anything else.
 */
export function toController(c) {
  if (Array.isArray(c) && c.length === 3 && c.every((x) => typeof x === 'string')) {
    return { translation: c[0], reset: c[1], curvature: c[2] };
  }
  if (c && typeof c === 'object' && !Array.isArray(c) && PARTS.every((p) => typeof c[p] === 'string')
    && Object.keys(c).every((k) => PARTS.includes(k))) {
    return { translation: c.translation, reset: c.reset, curvature: c.curvature };
  }
  throw new Error(`${JSON.stringify(c)} is not a controller {translation, reset, curvature}`);
}

/** Writes the walk's scenario (and the race lanes) into the address. */
export function writeUrl() {
  if (!st.pg) return;
  try {
    const h = new URLSearchParams();
    h.set('s', st.pg.scenarioJson());
    if (st.race) h.set('race', JSON.stringify(st.pg.controllers()));
    const js = linkCode();
    if (js) h.set('js', js);
    history.replaceState(null, '', `#${h.toString()}`);
  } catch (e) {
    say(`link: ${errText(e)}`, 'error');
  }
}

/** The address's parts as written: `{s, race, js}` (each a string, or null). */
export function linkParts() {
  const h = new URLSearchParams(location.hash.slice(1));
  return { s: h.get('s'), race: h.get('race'), js: h.get('js') };
}

/**
 * Reads the address once: the walk of its scenario (`readLink`; broken fields are named and
 * replaced by defaults) and "your controller"'s code. Returns the race lanes' controllers (2
 * to 4, the first being the scenario's) or null.
 */
export function readUrl() {
  const h = linkParts();
  readLink(h.s);
  if (h.js !== null) codeFromLink(h.js);
  if (h.race === null) return null;
  try {
    const lanes = JSON.parse(h.race);
    if (!Array.isArray(lanes) || lanes.length < 2 || lanes.length > 4) throw new Error('a list of 2 to 4 controllers expected');
    return [st.pg.controllers()[0], ...lanes.slice(1).map(toController)];
  } catch (e) {
    say(`link: race: ${errText(e)}; race mode off`, 'error');
    return null;
  }
}
