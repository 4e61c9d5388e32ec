// @ts-check
// The experimenter's view of a VR session: the person drawn live over the page's physical
// and virtual views (their trails, the head and its heading) with a counter, in the tab that
// runs the session (`showLive`) or in another tab that hears it (`follow`).
import { st } from './state.js';
import { physicalPoint, virtualPoint } from './views.js';
import { $ } from './dom.js';

const TRAIL = 5000;
const COLOUR = 'rgb(230, 40, 160)';
/** @type {{phys: [number, number][], virt: [number, number][], overlays: Map<string, HTMLCanvasElement>, lastSeen: number}} */
const live = { phys: [], virt: [], overlays: new Map(), lastSeen: 0 };

/** A transparent canvas over the view `id` (made once, kept on its size). */
function overlay(id) {
  const under = /** @type {HTMLCanvasElement} */ ($(id));
  let c = live.overlays.get(id);
  if (!c) {
    c = document.createElement('canvas');
    c.className = 'xr-overlay';
    c.style.position = 'absolute';
    c.style.pointerEvents = 'none';
    under.parentElement.style.position = 'relative';
    under.parentElement.append(c);
    live.overlays.set(id, c);
  }
  if (c.width !== under.clientWidth || c.height !== under.clientHeight) { c.width = under.clientWidth; c.height = under.clientHeight; }
  c.style.left = `${under.offsetLeft}px`;
  c.style.top = `${under.offsetTop}px`;
  return c;
}

function drawOn(id, toPx, trail, pos, heading, resetting) {
  const c = overlay(id), g = /** @type {CanvasRenderingContext2D} */ (c.getContext('2d'));
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = COLOUR;
  g.lineWidth = 1.5;
  g.beginPath();
  trail.forEach(([x, z], i) => { const p = toPx(x, z); if (i) g.lineTo(p.x, p.y); else g.moveTo(p.x, p.y); });
  g.stroke();
  const p = toPx(pos[0], pos[1]), a = toPx(pos[0] + 0.8 * Math.cos(heading), pos[1] + 0.8 * Math.sin(heading));
  g.fillStyle = resetting ? 'rgb(220, 30, 20)' : COLOUR;
  g.beginPath(); g.arc(p.x, p.y, 6, 0, 2 * Math.PI); g.fill();
  g.beginPath(); g.moveTo(p.x, p.y); g.lineTo(a.x, a.y); g.lineWidth = 3; g.stroke();
}

/**
 * Draws one frame of the person (`last` of xr.js: the head `[x, z, yaw]`, the frame, the counters).
 * @param {any} last
 */
export function showLive(last) {
  if (!last || !st.phys || !st.virt) return;
  const f = last.frame, [x, z, yaw] = last.head;
  const add = (list, p) => {
    const q = list[list.length - 1];
    if (!q || Math.hypot(q[0] - p[0], q[1] - p[1]) > 0.02) { list.push(p); if (list.length > TRAIL) list.shift(); }
  };
  add(live.phys, [x, z]);
  add(live.virt, [f.virt_pos[0], f.virt_pos[1]]);
  // The 2D views at 10 Hz at most: the headset's frames come first.
  const now = performance.now();
  if (now - live.lastSeen < 100) return;
  live.lastSeen = now;
  const resetting = f.reset === 'due' || f.reset === 'turning';
  drawOn('phys', physicalPoint, live.phys, [x, z], yaw, resetting);
  drawOn('virt', virtualPoint, live.virt, f.virt_pos, f.virt_heading, resetting);
  const c = last.counts, box = $('xr-live');
  box.hidden = false;
  box.textContent = `headset: resets ${c.resets} · ${c.resets_per_100m.toFixed(2)} / 100 m · walked ${c.physical_m.toFixed(1)} m physical, ${c.virtual_m.toFixed(1)} m virtual · gT ${f.gains.translation.toFixed(3)} · gC ${f.gains.curvature.toFixed(4)} /m${resetting ? ' · RESET: turning' : ''}`;
}

/** The session ended: the overlays stay as they are, the counter says so. */
export function endLive() {
  const box = $('xr-live');
  box.textContent += ' (ended)';
}

/** Another tab's frame (BroadcastChannel): the same drawing. */
export function follow(last) {
  if (last && last.frame && Array.isArray(last.head)) showLive(last);
}
