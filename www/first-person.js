// @ts-check
// The first-person view (issue 12, optional): what the user of lane 1 sees in the virtual
// world while the physical view shows where they really walk. The wasm module casts the rays
// in the virtual layout (`pg.firstPerson`: one per column, the target's bearing and distance);
// here each column becomes a wall slice whose height falls with its distance (corrected to
// the view plane, so straight walls look straight) and the target a marker on the horizon.
// Drawn only while it is switched on.
import { st } from './state.js';
import { say, errText } from './messages.js';
import { $ } from './dom.js';

/** Horizontal field of view (degrees) and the columns cast across it. */
export const FOV_DEG = 90;
const COLUMNS = 160;
/** Eye height over wall height: the height (in view heights) of a wall 1 m ahead. */
const WALL_AT_1M = 0.9;

/** Draws the view of lane 1 now (when switched on). */
export function drawFirstPerson() {
  if (!st.firstPerson || !st.pg) return;
  try {
    const c = $('fp'), g = c.getContext('2d', { willReadFrequently: true });
    const w = c.width, h = c.height, mid = h / 2;
    const r = st.pg.firstPerson(0, COLUMNS, FOV_DEG);
    g.fillStyle = '#dfe8f2'; g.fillRect(0, 0, w, mid);
    g.fillStyle = '#ece8dc'; g.fillRect(0, mid, w, h - mid);
    const fov = (FOV_DEG * Math.PI) / 180, col = w / COLUMNS;
    const ahead = new Float32Array(COLUMNS);
    for (let i = 0; i < COLUMNS; i++) {
      const off = fov / 2 - (fov * (i + 0.5)) / COLUMNS;
      const d = r[i] * Math.cos(off);
      ahead[i] = d;
      if (!Number.isFinite(d)) continue;
      const wall = Math.min(h, (WALL_AT_1M * h) / Math.max(d, 0.05));
      const shade = Math.round(70 + 150 * Math.min(1, d / 25));
      g.fillStyle = `rgb(${shade},${shade},${shade + 12})`;
      g.fillRect(Math.floor(i * col), mid - wall / 2, Math.ceil(col), wall);
    }
    // The target, where it stands in the view, unless a wall is in front of it.
    const bearing = r[COLUMNS], dist = r[COLUMNS + 1];
    if (Math.abs(bearing) < fov / 2) {
      const x = w / 2 - (bearing / (fov / 2)) * (w / 2), i = Math.min(COLUMNS - 1, Math.max(0, Math.floor(x / col)));
      if (!(ahead[i] < dist * Math.cos(bearing))) {
        const rad = Math.max(3, Math.min(h / 3, (0.25 * h) / Math.max(dist, 0.1)));
        g.fillStyle = '#f08a00'; g.beginPath(); g.arc(x, mid, rad, 0, 2 * Math.PI); g.fill();
      }
    }
    g.fillStyle = '#445'; g.font = '11px sans-serif';
    g.fillText(`${FOV_DEG}° ahead in the virtual world · target ${dist.toFixed(1)} m`, 6, h - 6);
  } catch (e) {
    st.firstPerson = false;
    $('first-person').checked = false;
    $('fp-fig').hidden = true;
    say(`first-person view: ${errText(e)}`, 'error');
  }
}

export function wireFirstPerson() {
  $('first-person').onchange = () => {
    st.firstPerson = $('first-person').checked;
    $('fp-fig').hidden = !st.firstPerson;
    st.dirty = true;
  };
}
