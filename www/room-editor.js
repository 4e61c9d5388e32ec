// @ts-check
// The room editor (the tracked room, or the virtual layout the same way): the tracked space drawn as a polygon by clicking its corners (snapped to
// 0.05 m), corners dragged, inserted (double-click an edge) and deleted (right-click, or
// select + Delete), obstacles as rectangles (drag on the floor to draw one) or polygons
// ("polygon obstacle", then click its corners), dragged to move, right-clicked to delete,
// undo/redo, the sizes shown. Whether a shape is valid is the core's
// rule (`Playground.outlineProblem`): a refused edit leaves the previous shape and says why. The
// room file it imports and exports is the core's (`outlineRoomFile`, `importRoomFile`), the
// one `rdw eval --room-file` reads. Its state is `st.room`; the walk owns the scenario.
import * as rdw from './pkg/rdw_web.js';
import { st, edit, onChange } from './state.js';
import { say, errText } from './messages.js';
import { $ } from './dom.js';
import { download } from './download.js';

/** The snap grid (m). */
export const SNAP = 0.05;
/** How near (CSS px) a corner or an edge must be to be hit. */
const HIT = 9;
const snap = (v) => +(Math.round(v / SNAP) * SNAP).toFixed(2);
const clone = (d) => structuredClone(d);

const virtualTarget = () => R().target === 'virtual';
const r4 = (v) => +v.toFixed(4);

/** An obstacle's corners, absolute (a rectangle's four; a polygon's are relative to (x, z)). */
export function cornersOf(o) {
  if (o.polygon) return o.polygon.map(([dx, dz]) => [o.x + dx, o.z + dz]);
  const w = o.width / 2, d = o.depth / 2;
  return [[o.x - w, o.z - d], [o.x + w, o.z - d], [o.x + w, o.z + d], [o.x - w, o.z + d]];
}
/** Whether (x, z) is inside the polygon (crossing count). */
function inside([x, z], poly) {
  let odd = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, zi] = poly[i], [xj, zj] = poly[j];
    if ((zi > z) !== (zj > z) && x < ((xj - xi) * (z - zi)) / (zj - zi) + xi) odd = !odd;
  }
  return odd;
}
/** An obstacle as the scenario holds it: a rectangle's size, or a polygon's corners. */
const asFixed = (o) => (o.polygon ? { x: o.x, z: o.z, polygon: o.polygon.map((c) => [...c]) } : { x: o.x, z: o.z, width: o.width, depth: o.depth });

/**
 * The draft the walk's scenario makes of what is edited (its room, or its virtual layout): the
 * outline (closed) and obstacles; the open plane gives an empty outline to draw.
 */
function draftOf() {
  const s = st.pg.scenarioJson();
  const o = virtualTarget() ? rdw.virtualOutline(s) : rdw.roomOutline(s);
  if (!o) return { polygon: [], obstacles: [], closed: false };
  const obstacle = (r) => {
    const o = { x: r4(r.x), z: r4(r.z), width: r4(r.width), depth: r4(r.depth) };
    if (r.polygon) o.polygon = r.polygon.map(([x, z]) => [r4(x), r4(z)]);
    return o;
  };
  return { polygon: o.polygon.map(([x, z]) => [r4(x), r4(z)]), obstacles: o.obstacles.map(obstacle), closed: true };
}

/** The draft as the walk's room or, editing the virtual world, as its layout (which walks
 * its own roadmap: the random path): the Playground's `setOutline` arguments. */
/** @type {(d: any) => [boolean, any, any]} */
const outline = (d) => [virtualTarget(), d.polygon, d.obstacles.map(asFixed)];

/** Why the core refuses the draft, or null (an open outline is not checked yet). */
function problemOf(d) {
  if (!d.closed) return null;
  return st.pg.outlineProblem(...outline(d));
}

const R = () => st.room;

/**
 * What another module (crowd.js: users' starts, moving obstacles' paths) adds to the editor:
 * `tool`, while one is active, takes the mouse and keys (`down(w)`, `move(w)`, `up(w)`,
 * `key(e)` true when it used the key, `context(w)`), and `overlay(g, px)` draws over the draft.
 * @typedef {{down: (w: number[]) => void, move?: (w: number[]) => void, up?: (w: number[]) => void, key?: (e: KeyboardEvent) => boolean, context?: (w: number[]) => void}} Tool
 * `toolState()` tells the tests what the tool holds.
 * @type {{tool: Tool | null, overlay: ((g: CanvasRenderingContext2D, px: (x: number, z: number) => number[]) => void) | null, toolState: (() => object | null) | null}}
 */
export const extra = { tool: null, overlay: null, toolState: null };
/** The snap of the editor's grid, for a tool's points. @type {(w: number[]) => [number, number]} */
export const snapped = (w) => [snap(w[0]), snap(w[1])];
/** Says why an edit was refused in the editor's problem line (null: clears it). */
export function setProblem(text) { R().problem = text; draw(); }
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

/** Makes `next` the draft, if the core accepts it; a closed draft becomes the walk's room. */
function commit(next, what) {
  const r = R();
  if (same(next, r.draft)) return true;
  const p = problemOf(next);
  if (p) {
    r.problem = `${what} refused: ${p}`;
    say(r.problem, 'error');
    draw();
    return false;
  }
  r.undo.push(r.draft);
  if (r.undo.length > 200) r.undo.shift();
  r.redo = [];
  r.draft = next;
  r.problem = null;
  if (next.closed) apply(next);
  draw();
  return true;
}

/** Starts the walk again in the draft's room. */
function apply(d) {
  R().applying = true;
  try { edit((pg) => pg.setOutline(...outline(d))); } finally { R().applying = false; }
}

function travel(from, to, what) {
  const r = R();
  if (!r[from].length) { say(`nothing to ${what}`); return; }
  const next = r[from].pop();
  const p = problemOf(next);
  if (p) { r[from].push(next); r.problem = `${what} refused: ${p}`; say(r.problem, 'error'); draw(); return; }
  r[to].push(r.draft);
  r.draft = next;
  r.problem = null;
  if (next.closed) apply(next);
  draw();
}
export const undo = () => travel('undo', 'redo', 'undo');
export const redo = () => travel('redo', 'undo', 'redo');

// ---------- geometry of the canvas ----------

const canvas = () => $('room-canvas');
/** Fits the view to the draft (and the walk's room) with a margin; fixed while editing. */
function fit() {
  const c = canvas();
  const pts = [...R().draft.polygon];
  for (const o of R().draft.obstacles) pts.push(...cornersOf(o));
  if (pts.length < 2) pts.push([-6, -6], [6, 6]);
  const xs = pts.map((p) => p[0]), zs = pts.map((p) => p[1]);
  const [x0, x1, z0, z1] = [Math.min(...xs), Math.max(...xs), Math.min(...zs), Math.max(...zs)];
  const span = Math.max(x1 - x0, z1 - z0, 4) * 1.25;
  R().view = { cx: (x0 + x1) / 2, cz: (z0 + z1) / 2, k: Math.min(c.width, c.height) / span };
}
/** Canvas pixel of world point (x, z). */
function px(x, z) {
  const c = canvas(), v = R().view;
  return [c.width / 2 + (x - v.cx) * v.k, c.height / 2 - (z - v.cz) * v.k];
}
/** World point of a mouse event. */
function world(e) {
  const c = canvas(), v = R().view;
  const x = (e.offsetX * c.width) / c.clientWidth, y = (e.offsetY * c.height) / c.clientHeight;
  return [v.cx + (x - c.width / 2) / v.k, v.cz - (y - c.height / 2) / v.k];
}
/** The CSS pixel `{x, y}` of world point (x, z) from the canvas's border box (the tests'). */
export function roomPoint(x, z) {
  const c = canvas(), [a, b] = px(x, z), css = c.clientWidth / c.width;
  return { x: c.clientLeft + a * css, y: c.clientTop + b * css };
}
const hitM = () => HIT * (canvas().width / canvas().clientWidth) / R().view.k;

function cornerAt(d, w) {
  let best = -1, bd = hitM();
  d.polygon.forEach((p, i) => { const dd = Math.hypot(p[0] - w[0], p[1] - w[1]); if (dd < bd) { bd = dd; best = i; } });
  return best;
}
function obstacleAt(d, w) {
  for (let i = d.obstacles.length - 1; i >= 0; i--) {
    const o = d.obstacles[i];
    if (o.polygon ? inside(w, cornersOf(o)) : Math.abs(w[0] - o.x) <= o.width / 2 && Math.abs(w[1] - o.z) <= o.depth / 2) return i;
  }
  return -1;
}
/** The edge nearest `w` within reach: `{i, t}` (the new corner goes after corner i), or null. */
function edgeAt(d, w) {
  const n = d.polygon.length;
  let best = null, bd = hitM();
  for (let i = 0; i < n; i++) {
    const a = d.polygon[i], b = d.polygon[(i + 1) % n];
    const ex = b[0] - a[0], ez = b[1] - a[1], l2 = ex * ex + ez * ez;
    if (l2 === 0) continue;
    const t = Math.max(0, Math.min(1, ((w[0] - a[0]) * ex + (w[1] - a[1]) * ez) / l2));
    const dd = Math.hypot(a[0] + t * ex - w[0], a[1] + t * ez - w[1]);
    if (dd < bd) { bd = dd; best = { i, t }; }
  }
  return best;
}
/** The rectangle spanned by two snapped corners. */
function rect(a, b) {
  return { x: snap((a[0] + b[0]) / 2), z: snap((a[1] + b[1]) / 2), width: snap(Math.abs(a[0] - b[0])), depth: snap(Math.abs(a[1] - b[1])) };
}

// ---------- edits ----------

function deleteCorner(i) {
  const d = clone(R().draft);
  d.polygon.splice(i, 1);
  R().selected = null;
  commit(d, `deleting corner ${i + 1}`);
}
function deleteObstacle(i) {
  const d = clone(R().draft);
  d.obstacles.splice(i, 1);
  R().selected = null;
  commit(d, `deleting obstacle ${i + 1}`);
}
function deleteSelected() {
  const s = R().selected;
  if (!s) return false;
  if (s.kind === 'corner') deleteCorner(s.i); else deleteObstacle(s.i);
  return true;
}
/** A new outline: the corners are clicked one by one; the obstacles stay. */
function newOutline() {
  const d = { polygon: [], obstacles: clone(R().draft.obstacles), closed: false };
  commit(d, 'a new outline');
  say('click the corners of the room; click the first corner again (or press Enter) to close it', 'ok');
}
/** Starts a polygon obstacle: its corners are clicked one by one. */
function newPolygonObstacle() {
  if (!R().draft.closed) { say('close the room\'s outline first'); return; }
  R().poly = [];
  R().selected = null;
  say('click the corners of the obstacle; click its first corner again (or press Enter) to close it, Escape to cancel', 'ok');
  draw();
}
/** Closes the polygon obstacle being drawn: placed at its box's snapped centre, corners relative. */
function closePolygonObstacle() {
  const r = R(), c = r.poly;
  if (!c || c.length < 3) { say('a polygon obstacle needs at least 3 corners'); return; }
  const xs = c.map((p) => p[0]), zs = c.map((p) => p[1]);
  const x = snap((Math.min(...xs) + Math.max(...xs)) / 2), z = snap((Math.min(...zs) + Math.max(...zs)) / 2);
  const o = { x, z, width: r4(Math.max(...xs) - Math.min(...xs)), depth: r4(Math.max(...zs) - Math.min(...zs)), polygon: c.map(([a, b]) => [r4(a - x), r4(b - z)]) };
  const d = clone(r.draft);
  d.obstacles.push(o);
  r.poly = null;
  if (commit(d, 'the new polygon obstacle')) r.selected = { kind: 'obstacle', i: d.obstacles.length - 1 };
  draw();
}
function closeOutline() {
  const d = R().draft;
  if (d.closed) return;
  commit({ ...clone(d), closed: true }, 'closing the outline');
}

/** What a drag in progress would make of the draft (null: no change). */
function dragged(w) {
  const r = R(), g = r.drag, d = clone(r.draft);
  if (g.kind === 'corner') { d.polygon[g.i] = [snap(w[0]), snap(w[1])]; return d; }
  if (g.kind === 'move') {
    const o = d.obstacles[g.i];
    o.x = snap(w[0] + g.dx); o.z = snap(w[1] + g.dz);
    return d;
  }
  const o = rect(g.from, w);
  if (o.width < SNAP || o.depth < SNAP) return null;
  d.obstacles.push(o);
  return d;
}
const dragWhat = (g) => (g.kind === 'corner' ? `moving corner ${g.i + 1}` : g.kind === 'move' ? `moving obstacle ${g.i + 1}` : 'the new obstacle');

// Every handler keeps its errors: an edit never throws past the page.
const safe = (f) => (e) => { try { f(e); } catch (err) { say(`room editor: ${errText(err)}`, 'error'); } };

function onDown(e) {
  if (e.button !== 0) return;
  const r = R(), d = r.draft, w = world(e);
  r.mouse = w;
  if (extra.tool) { extra.tool.down(w); draw(); return; }
  if (r.poly) {
    if (r.poly.length >= 3 && cornerAt({ polygon: [r.poly[0]] }, w) === 0) { closePolygonObstacle(); return; }
    r.poly.push([snap(w[0]), snap(w[1])]);
    draw();
    return;
  }
  if (!d.closed) {
    if (d.polygon.length >= 3 && cornerAt({ polygon: [d.polygon[0]] }, w) === 0) { closeOutline(); return; }
    const next = clone(d);
    next.polygon.push([snap(w[0]), snap(w[1])]);
    commit(next, 'a corner');
    return;
  }
  const c = cornerAt(d, w);
  if (c >= 0) { r.drag = { kind: 'corner', i: c }; r.selected = { kind: 'corner', i: c }; draw(); return; }
  const o = obstacleAt(d, w);
  if (o >= 0) {
    r.drag = { kind: 'move', i: o, dx: d.obstacles[o].x - w[0], dz: d.obstacles[o].z - w[1] };
    r.selected = { kind: 'obstacle', i: o };
    draw();
    return;
  }
  r.selected = null;
  r.drag = { kind: 'rect', from: [snap(w[0]), snap(w[1])] };
  draw();
}
function onMove(e) {
  const r = R();
  r.mouse = world(e);
  if (extra.tool) { extra.tool.move?.(r.mouse); draw(); return; }
  if (r.drag && !(e.buttons & 1)) { r.drag = null; r.preview = null; }
  if (r.drag) {
    r.preview = dragged(r.mouse);
    r.previewProblem = r.preview ? problemOf(r.preview) : null;
  }
  draw();
}
function onUp(e) {
  const r = R();
  if (extra.tool && r.open && e.target === canvas()) { extra.tool.up?.(world(e)); draw(); return; }
  if (!r.drag) return;
  const g = r.drag, next = r.preview;
  r.drag = null; r.preview = null; r.previewProblem = null;
  if (next) {
    if (commit(next, dragWhat(g)) && g.kind === 'rect') r.selected = { kind: 'obstacle', i: next.obstacles.length - 1 };
  }
  draw();
}
function onDouble(e) {
  const r = R(), d = r.draft;
  if (!d.closed) return;
  const w = world(e);
  if (cornerAt(d, w) >= 0) return;
  const h = edgeAt(d, w);
  if (!h) return;
  const next = clone(d);
  next.polygon.splice(h.i + 1, 0, [snap(w[0]), snap(w[1])]);
  if (commit(next, 'a new corner')) r.selected = { kind: 'corner', i: h.i + 1 };
  draw();
}
function onContext(e) {
  e.preventDefault();
  const r = R(), d = r.draft, w = world(e);
  if (extra.tool) { extra.tool.context?.(w); draw(); return; }
  if (r.poly) { r.poly.pop(); draw(); return; }
  if (!d.closed) {
    // Right-click while drawing: takes the last corner back.
    if (d.polygon.length) { const next = clone(d); next.polygon.pop(); commit(next, 'removing a corner'); }
    return;
  }
  const c = cornerAt(d, w);
  if (c >= 0) { deleteCorner(c); return; }
  const o = obstacleAt(d, w);
  if (o >= 0) deleteObstacle(o);
}
function onKey(e) {
  if (!R().open || ['INPUT', 'SELECT', 'TEXTAREA'].includes(e.target.tagName)) return;
  const ctrl = e.ctrlKey || e.metaKey;
  let done = true;
  if (extra.tool?.key?.(e)) draw();
  else if (ctrl && e.code === 'KeyZ' && e.shiftKey) redo();
  else if (ctrl && e.code === 'KeyZ') undo();
  else if (ctrl && e.code === 'KeyY') redo();
  else if ((e.code === 'Delete' || e.code === 'Backspace') && R().selected) deleteSelected();
  else if (e.code === 'Enter' && R().poly) closePolygonObstacle();
  else if (e.code === 'Enter' && !R().draft.closed) closeOutline();
  else if (e.code === 'Escape' && R().poly) { R().poly = null; draw(); }
  else if (e.code === 'Escape' && R().drag) { R().drag = null; R().preview = null; draw(); }
  else done = false;
  if (done) { e.preventDefault(); e.stopImmediatePropagation(); }
}

// ---------- drawing ----------

const len = (a, b) => Math.hypot(b[0] - a[0], b[1] - a[1]);
function area(poly) {
  let s = 0;
  for (let i = 0; i < poly.length; i++) { const a = poly[i], b = poly[(i + 1) % poly.length]; s += a[0] * b[1] - b[0] * a[1]; }
  return Math.abs(s) / 2;
}

/** Draws the draft (or the drag's preview, red when the core refuses it). */
export function draw() {
  const r = R();
  if (!r.open) return;
  const c = canvas(), g = c.getContext('2d'), v = r.view;
  g.fillStyle = '#fafaf6';
  g.fillRect(0, 0, c.width, c.height);
  // Grid: 1 m, every 5 m darker.
  const [wx0, wz1] = [v.cx - c.width / 2 / v.k, v.cz + c.height / 2 / v.k];
  const [wx1, wz0] = [v.cx + c.width / 2 / v.k, v.cz - c.height / 2 / v.k];
  for (let x = Math.ceil(wx0); x <= wx1; x++) {
    g.strokeStyle = x % 5 === 0 ? '#d4d4cc' : '#ececE4'; g.beginPath();
    const [a] = px(x, 0); g.moveTo(a, 0); g.lineTo(a, c.height); g.stroke();
  }
  for (let z = Math.ceil(wz0); z <= wz1; z++) {
    g.strokeStyle = z % 5 === 0 ? '#d4d4cc' : '#ececE4'; g.beginPath();
    const [, b] = px(0, z); g.moveTo(0, b); g.lineTo(c.width, b); g.stroke();
  }
  const d = r.preview ?? r.draft;
  const bad = r.preview && r.previewProblem;
  const poly = d.polygon;
  g.font = '11px sans-serif';
  if (poly.length) {
    g.beginPath();
    poly.forEach((p, i) => { const [a, b] = px(...p); if (i === 0) g.moveTo(a, b); else g.lineTo(a, b); });
    if (d.closed) {
      g.closePath();
      g.fillStyle = bad ? 'rgba(220,40,40,.10)' : 'rgba(34,102,221,.08)';
      g.fill();
    } else if (r.mouse) {
      const [a, b] = px(snap(r.mouse[0]), snap(r.mouse[1])); g.lineTo(a, b);
    }
    g.strokeStyle = bad ? '#c22' : '#223';
    g.lineWidth = 2;
    g.stroke();
    g.lineWidth = 1;
    // Edge lengths at the edges' middles.
    const n = poly.length, edges = d.closed ? n : n - 1;
    g.fillStyle = '#334';
    for (let i = 0; i < edges; i++) {
      const a = poly[i], b = poly[(i + 1) % n];
      const [x, y] = px((a[0] + b[0]) / 2, (a[1] + b[1]) / 2);
      g.fillText(`${len(a, b).toFixed(2)} m`, x + 4, y - 4);
    }
    poly.forEach((p, i) => {
      const [a, b] = px(...p);
      const sel = r.selected?.kind === 'corner' && r.selected.i === i;
      g.fillStyle = sel ? '#e80' : i === 0 && !d.closed ? '#2a2' : '#223';
      g.fillRect(a - 4, b - 4, 8, 8);
    });
  }
  d.obstacles.forEach((o, i) => {
    const k = cornersOf(o);
    const sel = r.selected?.kind === 'obstacle' && r.selected.i === i;
    g.beginPath();
    k.forEach((p, j) => { const [a, b] = px(...p); if (j === 0) g.moveTo(a, b); else g.lineTo(a, b); });
    g.closePath();
    g.fillStyle = sel ? 'rgba(238,136,0,.45)' : 'rgba(90,90,90,.45)';
    g.fill();
    g.strokeStyle = bad ? '#c22' : '#444';
    g.stroke();
    g.fillStyle = '#222';
    const [a, b] = px(Math.min(...k.map((p) => p[0])), Math.max(...k.map((p) => p[1])));
    g.fillText(o.polygon ? `${o.polygon.length} corners, ${o.width.toFixed(2)} x ${o.depth.toFixed(2)}` : `${o.width.toFixed(2)} x ${o.depth.toFixed(2)}`, a + 2, b - 3);
  });
  // The polygon obstacle being drawn.
  if (r.poly?.length) {
    g.beginPath();
    r.poly.forEach((p, j) => { const [a, b] = px(...p); if (j === 0) g.moveTo(a, b); else g.lineTo(a, b); });
    if (r.mouse) { const [a, b] = px(snap(r.mouse[0]), snap(r.mouse[1])); g.lineTo(a, b); }
    g.strokeStyle = '#444'; g.lineWidth = 2; g.stroke(); g.lineWidth = 1;
    r.poly.forEach((p, j) => { const [a, b] = px(...p); g.fillStyle = j === 0 ? '#2a2' : '#444'; g.fillRect(a - 3, b - 3, 6, 6); });
  }
  if (extra.overlay && !virtualTarget()) extra.overlay(g, px);
  // The user where the walk is now, when the draft is the walk's room (a crowd's users: the
  // overlay).
  if (d.closed && !r.preview && st.lastStats && !(extra.overlay && st.lastStats.length > 1)) {
    const [a, b] = px(...(virtualTarget() ? st.lastStats[0].virt_pos : st.lastStats[0].pos));
    g.fillStyle = '#2266dd'; g.beginPath(); g.arc(a, b, 4, 0, 2 * Math.PI); g.fill();
  }
  // A 1 m scale bar.
  g.strokeStyle = '#223'; g.lineWidth = 2; g.beginPath(); g.moveTo(10, c.height - 10); g.lineTo(10 + v.k, c.height - 10); g.stroke(); g.lineWidth = 1;
  g.fillStyle = '#223'; g.fillText('1 m', 14, c.height - 14);
  // The sizes and the reason of the last refusal.
  const xs = poly.map((p) => p[0]), zs = poly.map((p) => p[1]);
  $('room-sizes').textContent = poly.length
    ? `${poly.length} corners${d.closed ? '' : ' (open: click the first corner to close)'} · ${(Math.max(...xs) - Math.min(...xs)).toFixed(2)} x ${(Math.max(...zs) - Math.min(...zs)).toFixed(2)} m${d.closed ? ` · ${area(poly).toFixed(2)} m²` : ''} · ${d.obstacles.length} obstacle(s)`
    : 'click the first corner of the room';
  const p = $('room-problem');
  p.textContent = bad ? `${dragWhat(r.drag)}: ${r.previewProblem}` : r.problem ?? '';
  p.hidden = !p.textContent;
  $('room-undo').disabled = !r.undo.length;
  $('room-redo').disabled = !r.redo.length;
}

// ---------- the panel ----------

export function openEditor() {
  const r = R();
  r.target = $('room-target').value === 'virtual' ? 'virtual' : 'room';
  r.draft = draftOf();
  r.undo = []; r.redo = []; r.selected = null; r.problem = null; r.drag = null; r.preview = null; r.poly = null;
  r.open = true;
  $('room-fig').hidden = false;
  fit();
  draw();
}
function closeEditor() {
  R().open = false;
  $('room-fig').hidden = true;
}

function exportRoom() {
  const d = R().draft;
  if (!d.closed) { say('room file: close the outline first'); return; }
  // A virtual layout is written as a room file too: `rdw eval --virtual FILE` reads it.
  download(virtualTarget() ? 'virtual.toml' : 'room.toml', st.pg.outlineRoomFile(d.polygon, d.obstacles.map(asFixed)), 'application/toml');
}

/** Reads a room file (`--room-file`'s schema); a refused file leaves the room as it was. */
export async function importRoom(file) {
  try {
    const text = await file.text();
    // Into the virtual layout when the editor draws it: the file's room and obstacles.
    const into = R().open && virtualTarget();
    const before = R().open ? R().draft : null;
    R().applying = true;
    try { if (!edit((pg) => pg.importRoomFile(text, into), { what: `${file.name} refused` })) return false; } finally { R().applying = false; }
    if (before) { R().undo.push(before); R().redo = []; R().draft = draftOf(); fit(); draw(); }
    say(`room from ${file.name}`, 'ok');
    return true;
  } catch (e) {
    say(`${file.name}: ${errText(e)}`, 'error');
    return false;
  }
}

/** The editor's state for the tests: `{open, target, closed, polygon, obstacles, problem, undo, redo}`. */
export function editorState() {
  const r = R();
  if (!r.draft) return { open: false };
  return { open: r.open, target: r.target, closed: r.draft.closed, polygon: clone(r.draft.polygon), obstacles: clone(r.draft.obstacles), drawing: r.poly ? clone(r.poly) : null, problem: r.problem, undo: r.undo.length, redo: r.redo.length };
}

export function wireRoomEditor() {
  const c = canvas();
  c.addEventListener('mousedown', safe(onDown));
  c.addEventListener('mousemove', safe(onMove));
  window.addEventListener('mouseup', safe(onUp));
  c.addEventListener('dblclick', safe(onDouble));
  c.addEventListener('contextmenu', safe(onContext));
  window.addEventListener('keydown', safe(onKey), true);
  const click = (id, f) => { $(id).onclick = safe(f); };
  click('room-edit', () => (R().open ? closeEditor() : openEditor()));
  click('room-close', closeEditor);
  click('room-new', newOutline);
  click('room-close-outline', closeOutline);
  click('room-poly', newPolygonObstacle);
  click('room-undo', undo);
  click('room-redo', redo);
  click('room-fit', () => { fit(); draw(); });
  click('room-export', exportRoom);
  $('room-target').onchange = safe(() => { if (R().open) openEditor(); });
  $('room-import').onchange = safe(() => { for (const f of $('room-import').files) importRoom(f); $('room-import').value = ''; });
  // Another control changed the room (a preset, an obstacle clicked in the physical view):
  // the editor shows it, and undo goes back.
  onChange((what) => {
    const r = R();
    if (!r.open || r.applying || !['build', 'scenario'].includes(what) || !r.draft.closed) return;
    const d = draftOf();
    if (same(d, r.draft)) return;
    r.undo.push(r.draft); r.redo = [];
    r.draft = d;
    r.selected = null;
    draw();
  });
}
