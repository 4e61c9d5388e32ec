// @ts-check
// The readouts drawn each frame: one counter per lane, the label, the gain plots.
import { st } from './state.js';
import { say } from './messages.js';
import { drawPlot } from './plot.js';
import { band, showBeyond } from './thresholds.js';
import * as rdw from './pkg/rdw_web.js';
import { $ } from './dom.js';

// The lanes' colours come from the wasm module, which draws the trails in them too.
let colours = null;
const laneColours = () => (colours ??= rdw.laneColours());

/** "Your controller"'s colour (its trail's in its view). */
export const USER_COLOUR = 'rgb(120,60,200)';

/** "Your controller"'s lane as the counters and plots show it, once it ran, or null. */
function userLane() {
  const u = st.user;
  if (!(u.running || u.failed) || !u.stats) return null;
  return { stats: { ...u.stats, label: `your controller (JavaScript): ${u.stats.label}`, error: u.failed }, gains: u.gains, beyond: u.beyond };
}

/**
 * Reads the lanes' stats into `st.lastStats` and draws the counters and plots from them;
 * "your controller", once it ran, is the last counter and plot line (its own colour).
 */
export function showStats() {
  const stats = st.pg.stats();
  st.lastStats = stats;
  const mine = userLane();
  const rows = mine ? [...stats, mine.stats] : stats;
  const colourOf = (i) => (i < stats.length ? laneColours()[i % laneColours().length] : USER_COLOUR);
  const box = $('counters');
  while (box.children.length < rows.length) box.append(document.createElement('div'));
  while (box.children.length > rows.length) box.lastChild.remove();
  rows.forEach((s, i) => {
    // A counter's element keeps its text fields (`fields`) once made.
    const d = /** @type {any} */ (box.children[i]);
    d.className = 'counter';
    d.id = i < stats.length ? `counter-${i}` : 'counter-user';
    d.style.setProperty('--c', colourOf(i));
    d.dataset.resets = s.resets;
    d.dataset.steps = s.steps;
    // The counter's markup once; each frame only its numbers (text nodes: no parsing).
    if (!d.fields) {
      d.innerHTML = '<span></span><br>resets <b class="resets"></b> · <span></span> / 100 m<br>walked <span></span> km physical, <span></span> km virtual<br>g<sub>T</sub> <span></span> · g<sub>C</sub> <span></span> /m<span class="err"></span>';
      d.fields = [...d.querySelectorAll(':scope > span, :scope > b')];
    }
    const f = d.fields;
    const text = [s.label, s.resets, s.resets_per_100m.toFixed(2), (s.physical_m / 1000).toFixed(3), (s.virtual_m / 1000).toFixed(3),
      s.gains[0].toFixed(3), s.gains[1].toFixed(4), s.error ? ` stopped: ${s.error}` : ''];
    text.forEach((t, k) => { const v = String(t); if (f[k].textContent !== v) f[k].textContent = v; });
    // "Your controller"'s stop is said where it stops (user-controller.js).
    if (s.error && i < stats.length && st.reportedError !== s.error) { st.reportedError = s.error; say(`controller ${i + 1}: ${s.error}`, 'error'); }
  });
  $('label').textContent = stats[0].label;
  const series = stats.map((_, i) => st.pg.gains(i));
  if (mine?.gains) series.push(mine.gains);
  const colours = series.map((_, i) => colourOf(i));
  drawPlot($('plot-curvature'), series, 2, -0.14, 0.14, colours, band('curvature'));
  drawPlot($('plot-translation'), series, 1, 0.84, 1.28, colours, band('translation'));
  showBeyond(colours, mine?.beyond ?? null);
  showCrowd();
}

/**
 * A crowd's figures under the counters (`Playground.crowd`): resets by cause, per user per
 * 100 virtual m, and fairness; hidden for one user. Each count is also the element's
 * `data-*` (the tests read them).
 */
function showCrowd() {
  const c = st.pg.crowd();
  const box = $('crowd-box');
  box.hidden = !c;
  if (!c) return;
  const s = c.summary, b = s.by_cause;
  const el = $('crowd-causes');
  Object.assign(el.dataset, { cycles: c.cycles, resets: s.resets, wall: b.wall, obstacle: b.obstacle, user: b.user, sync: b.sync });
  const fair = s.resets_max_over_min === null ? 'max/min ∞' : `max/min ${s.resets_max_over_min.toFixed(2)}`;
  const text = `${s.users} users${c.separate ? ' in separate rooms' : ''}, ${c.movers.length} moving obstacle(s) · resets by cause: wall ${b.wall} · obstacle ${b.obstacle} · user ${b.user} · sync ${b.sync} · ${s.resets_per_100m_virtual.toFixed(2)} per user per 100 virtual m · fairness: CV ${s.resets_cv.toFixed(2)}, ${fair}${c.error ? ` · stopped: ${c.error}` : ''}`;
  if (el.textContent !== text) el.textContent = text;
  const pick = $('crowd-user');
  if (pick.options.length !== s.users) {
    pick.replaceChildren(...Array.from({ length: s.users }, (_, i) => new Option(`user ${i + 1}`, String(i))));
    st.crowdUser = Math.min(st.crowdUser, s.users - 1);
    pick.value = String(st.crowdUser);
  }
}
