// @ts-check
// The virtual world controls: the layout the user walks (the core's presets,
// `rdw_core::world::VIRTUAL_PRESETS`, offered by `partNames().worlds`) and the turning speed.
// Drawn from the walk's scenario like every control; the handlers only edit the scenario.
import { st, edit } from './state.js';
import { say } from './messages.js';
import { $, option, selectValue } from './dom.js';

const isOpen = (v) => v === undefined || v === null || v === 'open';
const speedText = (v) => (v === null || v === undefined ? 'instant' : `${v} deg/s`);

/** Fills the virtual world and turning speed menus from the module's lists. */
export function fillWorldSelects() {
  $('virtual').replaceChildren(...st.names.worlds.map((w) => option(w, w, w === 'open' ? "the paper's open plane: no walls" : `the ${w} layout: the user walks its roadmap`)));
  $('turn-speed').replaceChildren(...st.names.turn_speeds.map((v) => option(v === null ? '' : String(v), speedText(v))));
}

/** Draws the menus from scenario `s`; a layout walks only the random path. */
export function syncWorldControls(s) {
  const v = s.virtual;
  if (isOpen(v) || typeof v === 'string') selectValue($('virtual'), isOpen(v) ? 'open' : v);
  else selectValue($('virtual'), 'own', 'own layout (drawn or from a link)');
  const t = s.turn_speed ?? null;
  selectValue($('turn-speed'), t === null ? '' : String(t), speedText(t));
  for (const o of $('path').options) {
    o.disabled = !isOpen(v) && o.value !== 'random';
    o.title = o.disabled ? 'a virtual layout makes its own paths along its roadmap: random only' : '';
  }
}

export function wireWorldControls() {
  $('virtual').onchange = () => {
    const v = $('virtual').value;
    if (v === 'own') return;
    let moved = false;
    const ok = edit((pg) => { moved = pg.setVirtual(v); });
    if (ok && moved) say(`path: the ${v} layout makes its own paths along its roadmap; the path is random now`);
  };
  $('turn-speed').onchange = () => {
    const t = $('turn-speed').value;
    edit((pg) => pg.setTurnSpeed(t === '' ? undefined : Number(t)));
  };
}
