// @ts-check
// The perceptual thresholds on the gain plots: the sets the core defines
// (`rdw.thresholdSets()`, `rdw_core::thresholds`), the one chosen (`st.thresholds`), its bands
// and each lane's share of steps beyond it (counted by the core's rule, `pg.beyond`).
import * as rdw from './pkg/rdw_web.js';
import { st } from './state.js';
import { say, errText } from './messages.js';
import { $, option } from './dom.js';

let sets = null;
const all = () => (sets ??= rdw.thresholdSets());
const chosen = () => all().find((t) => t.name === st.thresholds) ?? all()[0];
const pct = (v) => `${(100 * v).toFixed(1)} %`;
const title = (t) => t.citation.split(',')[0];

/** The plot band of the chosen set for `what` ('curvature' or 'translation'), or null. */
export function band(what) {
  const t = chosen();
  if (what === 'curvature') {
    const k = 1 / t.curvature_radius_m;
    return { lo: -k, hi: k, label: `${title(t)}: radius ≥ ${t.curvature_radius_m} m` };
  }
  if (!t.translation) return null;
  return { lo: t.translation[0], hi: t.translation[1], label: `${title(t)}: ${t.translation[0]}–${t.translation[1]}` };
}

const shown = new Map();
function set(id, html) {
  if (shown.get(id) === html) return;
  shown.set(id, html);
  $(id).innerHTML = html;
}

/**
 * Writes each lane's share of steps beyond the chosen set under the plots; `extra`: one more
 * lane's shares ("your controller", `UserLane.beyond()`), coloured `colours[laneCount]`.
 */
export function showBeyond(colours, extra = null) {
  const t = chosen();
  const rows = [];
  for (let i = 0; i < st.pg.laneCount(); i++) {
    const b = st.pg.beyond(i).find((x) => x.name === t.name);
    rows.push({ i, b });
  }
  const b = extra?.find((x) => x.name === t.name);
  if (b) rows.push({ i: rows.length, b });
  const line = (what) => rows.map(({ i, b }) => `<b style="color:${colours[i % colours.length]}">${pct(b[what])}</b>`).join(' · ');
  // Written only when a share shown changed (they move by 0.1 % now and then, not each frame).
  set('beyond-curvature', `beyond ${title(t)}'s curvature threshold (|g<sub>C</sub>| > 1/${t.curvature_radius_m} m): ${line('curvature')} of the steps walked`);
  set('beyond-translation', t.translation
    ? `beyond ${title(t)}'s translation thresholds: ${line('translation')} of the steps walked (the step clamps g<sub>T</sub> to this range)`
    : `${title(t)} gives no translation threshold`);
}

export function wireThresholds() {
  const sel = $('thresholds');
  sel.replaceChildren(...all().map((t) => option(t.name, t.citation, t.citation)));
  sel.value = chosen().name;
  const note = () => {
    const t = chosen();
    $('threshold-note').textContent = t.rotation
      ? `rotation ${t.rotation[0]}–${t.rotation[1]} (the step clamps turns in place to it); S2C steers at the step's curvature clamp (the plot's edge) most of the time, beyond every curvature threshold`
      : 'no translation or rotation threshold in this set; S2C steers at the step\'s curvature clamp (the plot\'s edge), beyond its curvature threshold';
  };
  note();
  sel.onchange = () => {
    try {
      st.thresholds = sel.value;
      note();
      st.dirty = true;
    } catch (e) { say(`thresholds: ${errText(e)}`, 'error'); }
  };
}
