// @ts-check
// The views: the renderer choice, the canvases (one physical view, or one per race lane, and
// the virtual view) and the mouse editing of obstacles on the physical view.
import * as rdw from './pkg/rdw_web.js';
import { st, scenario, setObstacles } from './state.js';
import { say, errText } from './messages.js';
import { removeObstacle } from './controls.js';
import { writeUrl } from './url.js';
import { $ } from './dom.js';


// Whether what the view draws reaches the canvas (read back in the same task). Headless
// Chromium with SwiftShader offers WebGPU but does not present its canvases.
function presents(canvas, view) {
  view.clear();
  const o = document.createElement('canvas');
  o.width = 4; o.height = 4;
  const g = o.getContext('2d');
  g.drawImage(canvas, 0, 0, 4, 4);
  return g.getImageData(1, 1, 1, 1).data[3] > 0;
}
function freshCanvas(canvas) {
  const fresh = canvas.cloneNode();
  canvas.replaceWith(fresh);
  return fresh;
}

/**
 * The name of the WebGL renderer when it draws in software (SwiftShader, llvmpipe), else null.
 * There the GPU path costs the page more per frame than a Canvas2D in memory (race, 4 lanes,
 * 10,000-point trails, on this machine's headless Chromium: a median of 16.5 ms against 8.7 ms,
 * `tests/e2e/measure-frame.mjs`), so "auto" starts with Canvas2D.
 */
let software;
export function softwareGl() {
  if (software !== undefined) return software;
  software = null;
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    if (/swiftshader|llvmpipe|softpipe|software/i.test(name)) software = name;
    gl?.getExtension('WEBGL_lose_context')?.loseContext();
  } catch (_) { /* no WebGL: the order below finds out */ }
  return software;
}

/**
 * A view with the preferred renderer: "auto" tries WebGPU, then WebGL2 (both through wgpu),
 * then Canvas2D (Canvas2D first on a software GL, `softwareGl`); a canvas whose GPU start failed keeps its context, so each try gets a fresh
 * one. Once a renderer failed, later views skip it (a failed WebGPU start can cost the page
 * its WebGL contexts in SwiftShader). Resolves to `{view, canvas}`.
 */
export async function makeView(canvas, prefer) {
  const auto = softwareGl() ? ['2d'] : ['gpu', 'webgl', '2d'];
  const order = (prefer === 'auto' ? auto : [prefer, '2d']).filter((p) => !st.failedRenderers.has(p));
  let last = 'every renderer failed before';
  for (const p of order) {
    try {
      const v = await rdw.View.create(canvas, p);
      if (p === '2d' || presents(canvas, v)) return { view: v, canvas };
      st.failedRenderers.add(p);
      v.free();
      last = `${p}: the canvas shows nothing`;
    } catch (e) {
      st.failedRenderers.add(p);
      last = errText(e);
    }
    canvas = freshCanvas(canvas);
  }
  throw new Error(`no renderer works here (${last})`);
}

/** The physical and virtual views; the physical one is edited with the mouse. */
export async function makeMainViews() {
  const phys = await makeView($('phys'), st.prefer);
  st.phys = phys.view;
  wirePhysicalMouse(phys.canvas);
  st.virt = (await makeView($('virt'), st.prefer)).view;
  $('backend').textContent = st.phys.backend();
  if (st.prefer === 'auto' && softwareGl()) $('backend').title = `renderer (Canvas2D: WebGL here is ${softwareGl()}, in software; ?renderer=webgl to use it)`;
}

let laying = Promise.resolve();
/** Shows one physical view, or one per race lane (made the first time a lane needs one). */
export function layoutViews() {
  laying = laying.then(async () => {
    const n = st.pg ? st.pg.laneCount() : 1;
    $('phys-fig').hidden = st.race;
    $('race-fig').hidden = !st.race;
    if (!st.race) return;
    const box = $('race-views');
    while (st.raceViews.length < n) {
      const c = document.createElement('canvas');
      c.width = 240; c.height = 240; c.id = `race-${st.raceViews.length}`;
      box.append(c);
      const i = st.raceViews.length;
      st.raceViews.push(null);
      st.raceViews[i] = (await makeView(c, st.prefer)).view;
    }
    [...box.children].forEach((c, i) => { /** @type {HTMLElement} */ (c).hidden = i >= n; });
    st.dirty = true;
  }).catch((e) => say(`views: ${errText(e)}`, 'error'));
  return laying;
}

/** The crowd's user the views follow (`st.crowdUser`, within the users there are; 0 alone). */
export const chosenUser = () => Math.max(0, Math.min(st.crowdUser, st.pg.laneCount() - 1));

/** Draws every view of the walk. */
export function draw() {
  const pg = st.pg;
  if (st.race) {
    st.raceViews.forEach((v, i) => { if (v && i < pg.laneCount()) { v.setHeatMap(st.heat); v.drawPhysical(pg, i, -1); } });
  } else if (st.phys) {
    st.phys.setHeatMap(st.heat);
    st.phys.drawPhysical(pg, chosenUser(), st.selected);
  }
  if (st.virt) st.virt.drawVirtual(pg, st.race ? 0 : chosenUser());
}

/** The CSS pixel of point (x, z) in a view's canvas, by the view's last drawing. */
function viewPoint(view, c, x, z) {
  const o = view.toWorld(0, 0), k = view.metresPerPixel();
  const css = c.clientWidth / c.width;
  return { x: ((x - o[0]) / k) * css, y: ((o[1] - z) / k) * css };
}
/** The CSS pixel of world point (x, z) in the physical view's canvas. */
export const physicalPoint = (x, z) => viewPoint(st.phys, $('phys'), x, z);
/** The CSS pixel of virtual point (x, z) in the virtual view's canvas. */
export const virtualPoint = (x, z) => viewPoint(st.virt, $('virt'), x, z);

/**
 * The colour `[r, g, b, a]` (0-255) a view shows at point (x, z): draws the views and reads
 * the canvas back in the same task (a WebGL canvas keeps its pixels only so).
 */
function pixel(view, id, x, z) {
  draw();
  const c = $(id);
  const p = viewPoint(view(), c, x, z), css = c.clientWidth / c.width;
  const o = document.createElement('canvas');
  o.width = 1; o.height = 1;
  const g = o.getContext('2d');
  g.drawImage(c, Math.round(p.x / css), Math.round(p.y / css), 1, 1, 0, 0, 1, 1);
  return [...g.getImageData(0, 0, 1, 1).data];
}
/** The colour the virtual view shows at virtual point (x, z). */
export const virtualPixel = (x, z) => pixel(() => st.virt, 'virt', x, z);
/** The colour the physical view shows at room point (x, z). */
export const physicalPixel = (x, z) => pixel(() => st.phys, 'phys', x, z);

/** @returns {[number, number]} */
function canvasPoint(e) {
  const c = e.currentTarget;
  return [(e.offsetX * c.width) / c.clientWidth, (e.offsetY * c.height) / c.clientHeight];
}
function worldAt(e) {
  const w = st.phys.toWorld(...canvasPoint(e));
  return [w[0], w[1]];
}

// Every handler keeps its errors: a mouse edit never throws past the page.
const safe = (f) => (e) => { try { f(e); } catch (err) { say(`mouse: ${errText(err)}`, 'error'); } };

function wirePhysicalMouse(canvas) {
  canvas.addEventListener('mousedown', safe((e) => {
    if (e.button !== 0 || st.race) return;
    const w = worldAt(e);
    const i = st.pg.obstacleAt(w[0], w[1]);
    if (i >= 0) {
      st.selected = i;
      const o = scenario().obstacles.fixed[i];
      st.drag = { i, dx: o.x - w[0], dz: o.z - w[1], moved: false };
      st.dirty = true;
    } else {
      const size = Number($('obstacle-size').value) || 1.5;
      const list = [...scenario().obstacles.fixed, { x: +w[0].toFixed(2), z: +w[1].toFixed(2), size }];
      if (setObstacles(list)) st.selected = list.length - 1;
    }
  }));
  canvas.addEventListener('mousemove', safe((e) => {
    if (!st.drag || !(e.buttons & 1)) return;
    const w = worldAt(e);
    const list = scenario().obstacles.fixed.map((o) => ({ ...o }));
    const o = list[st.drag.i];
    if (!o) { st.drag = null; return; }
    o.x = +(w[0] + st.drag.dx).toFixed(2);
    o.z = +(w[1] + st.drag.dz).toFixed(2);
    // A refused place keeps the last good one; the link is written when the drag ends. The
    // drag is one edit to undo: its first accepted move starts it, the others amend it.
    if (setObstacles(list, { quiet: true, announce: false, amend: st.drag.moved })) st.drag.moved = true;
  }));
  window.addEventListener('mouseup', safe(() => { if (st.drag) { st.drag = null; writeUrl(); } }));
  canvas.addEventListener('contextmenu', safe((e) => {
    e.preventDefault();
    const w = worldAt(e);
    const i = st.pg.obstacleAt(w[0], w[1]);
    if (i >= 0) removeObstacle(i);
  }));
}
