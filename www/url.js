// The shared link: `#s=<scenario JSON>` and, in race mode, `&race=<JSON list of controllers>`;
// `&js=<base64 of the code>` once "your controller" ran (or came from a link).
// The scenario carries the virtual world (`virtual`, absent for the open plane) and the
// turning speed (`turn_speed`, absent for instant turns), so links made before either
// existed load as the open plane with instant turns.
import * as rdw from './pkg/rdw_web.js';
import { st } from './state.js';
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

/**
 * Reads the address: `{scenario, race}` with `race` the lanes' controllers (2 to 4, the
 * first being the scenario's) or null. Broken parts are named and replaced by defaults.
 */
export function readUrl() {
  const h = new URLSearchParams(location.hash.slice(1));
  let scenario = rdw.defaultScenario();
  if (h.has('s')) {
    const r = rdw.readScenario(h.get('s'));
    scenario = r.scenario;
    for (const p of r.problems) say(`link: ${p}`, 'error');
  }
  if (h.has('js')) codeFromLink(h.get('js'));
  let race = null;
  if (h.has('race')) {
    try {
      const lanes = JSON.parse(h.get('race'));
      if (!Array.isArray(lanes) || lanes.length < 2 || lanes.length > 4) throw new Error('a list of 2 to 4 controllers expected');
      race = [scenario.controller, ...lanes.slice(1).map(toController)];
    } catch (e) {
      say(`link: race: ${errText(e)}; race mode off`, 'error');
    }
  }
  return { scenario, race };
}
