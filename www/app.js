// The playground page: wires the controls to the wasm handles (rdw_web) and runs the frame loop.
import init, * as rdw from './pkg/rdw_web.js';
import { drawPlot } from './plot.js';

const $ = (id) => document.getElementById(id);
const t0 = performance.now();
const WALK = 'openrdw-props-searching-user0-1';
const LANE_COLOURS = ['#2266dd', '#dd4422', '#22aa55', '#aa22aa'];
const HEURISTIC_PRESETS = [
  ['actg', 't2f', 's2c'], ['none', 't2f', 's2c'], ['ctg', 't2c', 's2c'], ['actg', 't2f', 's2o'],
  ['none', 't2f', 'none'], ['none', '2to1', 'none'], ['none', 'corner', 'none'], ['actg', 't2c', 's2o'],
];

const st = {
  scenario: null, lanes: [['actg', 't2f', 's2c']], race: false, speed: 10, playing: true,
  selected: -1, pg: null, phys: null, virt: null, raceViews: [], models: [], drag: null,
  failedRenderers: new Set(), frames: 0, fpsT: performance.now(), fps: 0, firstDrawMs: null, bench: null, lastBench: null, names: null,
};
window.rdwPage = st; // for the end-to-end tests and the measuring script

// ---------- messages ----------
function say(text, kind = 'warn') {
  const d = document.createElement('div');
  d.className = kind;
  d.textContent = text;
  $('messages').prepend(d);
  while ($('messages').children.length > 6) $('messages').lastChild.remove();
  if (kind === 'error') console.warn(text);
}
const errText = (e) => (e && e.message) ? e.message : String(e);

// ---------- presets and selects ----------
const label = (n) => `(${n.map((p) => p.toUpperCase()).join(', ')})`;
function presets() {
  const out = HEURISTIC_PRESETS.map((n) => ({ name: label(n), parts: n }));
  for (const [name, k] of st.models) {
    const m = `rl:${name}`;
    if (k === 3) out.push({ name: `RL joint: ${name}`, parts: [m, m, m] });
    else {
      out.push({ name: `RL curvature: ${name}`, parts: ['actg', 't2f', m] });
      out.push({ name: `RL translation: ${name}`, parts: [m, 't2f', 's2c'] });
      out.push({ name: `RL reset: ${name}`, parts: ['actg', m, 's2c'] });
    }
  }
  return out;
}
function fillSelect(sel, items, value) {
  sel.replaceChildren(...items.map(([v, text]) => new Option(text, v)));
  if (value !== undefined) sel.value = value;
}
function refreshControllerSelects() {
  const parts = ['translation', 'reset', 'curvature'];
  const cur = st.lanes[0];
  parts.forEach((p, i) => {
    const rl = st.models.filter(([, k]) => k === 1).map(([n]) => [`rl:${n}`, `RL: ${n}`]);
    const joint = st.models.filter(([, k]) => k === 3).map(([n]) => [`rl:${n}`, `RL joint: ${n}`]);
    fillSelect($(`part-${p}`), [...st.names[p].map((n) => [n, n]), ...rl, ...joint], cur[i]);
  });
  const ps = presets();
  fillSelect($('preset'), [['', 'choose a preset…'], ...ps.map((p, i) => [String(i), p.name])], '');
  renderRaceLanes();
}
function renderRaceLanes() {
  const box = $('race-lanes');
  box.replaceChildren();
  if (!st.race) return;
  const ps = presets();
  const n = Number($('race-n').value);
  for (let i = 1; i < n; i++) {
    const sel = document.createElement('select');
    sel.id = `race-lane-${i}`;
    fillSelect(sel, ps.map((p, j) => [String(j), p.name]));
    const want = st.lanes[i] ? JSON.stringify(st.lanes[i]) : null;
    const j = ps.findIndex((p) => JSON.stringify(p.parts) === want);
    sel.value = String(j >= 0 ? j : Math.min(i, ps.length - 1));
    sel.onchange = () => { st.lanes[i] = ps[Number(sel.value)].parts; rebuild(); };
    const l = document.createElement('label');
    l.append(`controller ${i + 1} `, sel);
    box.append(l);
    st.lanes[i] = ps[Number(sel.value)].parts;
  }
  st.lanes.length = n;
}

// ---------- scenario <-> controls <-> URL ----------
function controlsToScenario() {
  const s = structuredClone(st.scenario);
  const shape = $('room-shape').value;
  const size = Number($('room-size').value);
  if (shape === 'user-study') {
    const us = rdw.userStudyScenario();
    s.room = us.room;
    if (st.lastShape !== 'user-study') { s.obstacles = us.obstacles; $('buffer').value = us.reset_buffer; }
  } else {
    s.room = { ...s.room, shape: shape === 'square' ? 'rect' : shape, width: size, depth: size, size };
  }
  s.reset_buffer = Number($('buffer').value);
  s.path = $('path').value;
  s.seed = Math.max(0, Math.floor(Number($('seed').value) || 0));
  [s.controller.translation, s.controller.reset, s.controller.curvature] = st.lanes[0];
  st.lastShape = shape;
  return s;
}
// `infer`: guess the user-study preset from the values (a scenario read from a link).
function scenarioToControls(s, infer = false) {
  const us = s.room.shape === 'rect' && s.room.width === 8 && s.room.depth === 8;
  const shape = s.room.shape === 'rect' ? 'square' : s.room.shape;
  if (infer) $('room-shape').value = us && s.reset_buffer === 0.5 ? 'user-study' : shape;
  else if (!($('room-shape').value === 'user-study' && us)) $('room-shape').value = shape;
  $('room-size').value = s.room.shape === 'rect' ? s.room.width : s.room.size;
  $('buffer').value = s.reset_buffer;
  if (![...$('path').options].some((o) => o.value === s.path)) $('path').add(new Option(s.path, s.path));
  $('path').value = s.path;
  $('seed').value = s.seed;
  st.lastShape = $('room-shape').value;
}
function writeUrl() {
  const h = new URLSearchParams();
  h.set('s', JSON.stringify(st.scenario));
  if (st.race) h.set('race', JSON.stringify(st.lanes));
  history.replaceState(null, '', `#${h.toString()}`);
}
function readUrl() {
  const h = new URLSearchParams(location.hash.slice(1));
  let s = rdw.defaultScenario();
  if (h.has('s')) {
    const r = rdw.readScenario(h.get('s'));
    s = r.scenario;
    for (const p of r.problems) say(`link: ${p}`, 'error');
  }
  st.lanes = [[s.controller.translation, s.controller.reset, s.controller.curvature]];
  if (h.has('race')) {
    try {
      const lanes = JSON.parse(h.get('race'));
      if (!Array.isArray(lanes) || lanes.length < 2 || lanes.length > 4 || !lanes.every((l) => Array.isArray(l) && l.length === 3 && l.every((x) => typeof x === 'string'))) throw new Error('2 to 4 [translation, reset, curvature] lists expected');
      st.lanes = [st.lanes[0], ...lanes.slice(1)];
      st.race = true;
    } catch (e) { say(`link: race: ${errText(e)}; race mode off`, 'error'); }
  }
  return s;
}

// ---------- the walk ----------
function makePlayground(s, lanes) {
  const pg = new rdw.Playground(JSON.stringify(s), lanes);
  pg.setTrailLength(10000);
  return pg;
}
// Restarts the walk from the controls; a broken value keeps the walk that was running.
function rebuild() {
  let s = controlsToScenario();
  const r = rdw.readScenario(JSON.stringify(s));
  for (const p of r.problems) say(p, 'error');
  s = r.scenario;
  for (let attempt = 0; attempt < 2; attempt++) {
    try {
      const pg = makePlayground(s, st.race ? st.lanes : [st.lanes[0]]);
      if (st.pg) st.pg.free();
      st.pg = pg;
      st.dirty = true;
      st.scenario = s;
      st.selected = -1;
      scenarioToControls(s);
      writeUrl();
      layoutViews();
      return true;
    } catch (e) {
      say(errText(e), 'error');
      if (st.race) { st.race = false; $('race').checked = false; renderRaceLanes(); } else break;
    }
  }
  return false;
}
function setController(parts) {
  st.dirty = true;
  try {
    st.pg.setController(0, ...parts);
    st.lanes[0] = parts;
    st.scenario.controller = { translation: parts[0], reset: parts[1], curvature: parts[2] };
    writeUrl();
  } catch (e) {
    say(errText(e), 'error');
  }
  ['translation', 'reset', 'curvature'].forEach((p, i) => { $(`part-${p}`).value = st.lanes[0][i]; });
}
// The walk goes on with the new buffer; a buffer the user already stands within is refused.
function setResetBuffer(b) {
  st.dirty = true;
  try {
    st.pg.setResetBuffer(b);
    st.scenario.reset_buffer = b;
    writeUrl();
  } catch (e) {
    say(errText(e), 'error');
    $('buffer').value = st.scenario.reset_buffer;
  }
}
function setObstacles(list) {
  st.dirty = true;
  try {
    st.pg.setObstacles(list);
    st.scenario.obstacles.fixed = list;
    writeUrl();
    return true;
  } catch (e) {
    say(errText(e), 'error');
    return false;
  }
}

// ---------- views ----------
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
// A view with the preferred renderer: "auto" tries WebGPU, then WebGL2 (both through wgpu),
// then Canvas2D; a canvas whose GPU start failed keeps its context, so each try gets a fresh one.
async function makeView(canvas, prefer) {
  // Once a renderer failed here, later views skip it (a failed WebGPU start can cost the
  // page its WebGL contexts in SwiftShader).
  const order = (prefer === 'auto' ? ['gpu', 'webgl', '2d'] : [prefer, '2d']).filter((p) => !st.failedRenderers.has(p));
  let last;
  for (const p of order) {
    try {
      const v = await rdw.View.create(canvas, p);
      if (p === '2d' || presents(canvas, v)) return v;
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
async function layoutViews() {
  $('phys-fig').hidden = st.race;
  $('race-fig').hidden = !st.race;
  if (st.race) {
    const box = $('race-views');
    while (st.raceViews.length < st.lanes.length) {
      const c = document.createElement('canvas');
      c.width = 240; c.height = 240; c.id = `race-${st.raceViews.length}`;
      box.append(c);
      st.raceViews.push(null);
      const i = st.raceViews.length - 1;
      st.raceViews[i] = await makeView(c, st.prefer);
    }
    [...box.children].forEach((c, i) => { c.hidden = i >= st.lanes.length; });
  }
}
function draw() {
  const pg = st.pg;
  if (st.race) {
    st.raceViews.forEach((v, i) => { if (v && i < pg.laneCount()) v.drawPhysical(pg, i, -1); });
  } else if (st.phys) {
    st.phys.drawPhysical(pg, 0, st.selected);
  }
  if (st.virt) st.virt.drawVirtual(pg, 0);
  if (st.firstDrawMs === null) { st.firstDrawMs = performance.now(); st.moduleMs = performance.now() - t0; performance.mark('rdw-first-draw'); }
}
function showStats() {
  const stats = st.pg.stats();
  st.lastStats = stats;
  const box = $('counters');
  while (box.children.length < stats.length) box.append(document.createElement('div'));
  while (box.children.length > stats.length) box.lastChild.remove();
  stats.forEach((s, i) => {
    const d = box.children[i];
    d.className = 'counter';
    d.id = `counter-${i}`;
    d.style.setProperty('--c', LANE_COLOURS[i]);
    d.dataset.resets = s.resets;
    d.dataset.steps = s.steps;
    d.innerHTML = '';
    const lines = [
      `${s.label}`,
      `resets <b class="resets">${s.resets}</b> · ${s.resets_per_100m.toFixed(2)} / 100 m`,
      `walked ${(s.physical_m / 1000).toFixed(3)} km physical, ${(s.virtual_m / 1000).toFixed(3)} km virtual`,
      `g<sub>T</sub> ${s.gains[0].toFixed(3)} · g<sub>C</sub> ${s.gains[1].toFixed(4)} /m`,
    ];
    if (s.error) lines.push(`<span class="err">stopped: ${s.error.replace(/</g, '&lt;')}</span>`);
    d.innerHTML = lines.join('<br>');
    if (s.error && st.reportedError !== s.error) { st.reportedError = s.error; say(`controller ${i + 1}: ${s.error}`, 'error'); }
  });
  $('label').textContent = stats[0].label;
  const series = stats.map((_, i) => st.pg.gains(i));
  drawPlot($('plot-curvature'), series, 2, -0.14, 0.14, LANE_COLOURS);
  drawPlot($('plot-translation'), series, 1, 0.84, 1.28, LANE_COLOURS);
}
function frame() {
  const start = performance.now();
  try {
    if (st.playing) st.pg.step(st.speed);
    // Paused and unchanged: nothing to draw.
    if (st.playing || st.dirty) {
      st.dirty = false;
      draw();
      showStats();
    }
  } catch (e) {
    say(`frame: ${errText(e)}`, 'error');
  }
  st.frames++;
  const now = performance.now();
  // Main-thread time of a frame (step, draw, counters, plots), smoothed.
  st.workMs = st.workMs === undefined ? now - start : 0.95 * st.workMs + 0.05 * (now - start);
  if (now - st.fpsT >= 1000) {
    st.fps = (st.frames * 1000) / (now - st.fpsT);
    st.frames = 0; st.fpsT = now;
    $('fps').textContent = `${st.fps.toFixed(0)} fps`;
  }
  requestAnimationFrame(frame);
}

// ---------- mouse on the physical view ----------
function canvasPoint(e) {
  const c = e.target;
  return [(e.offsetX * c.width) / c.clientWidth, (e.offsetY * c.height) / c.clientHeight];
}
function obstacleAt(w) {
  const size = st.scenario.obstacles.size;
  return st.scenario.obstacles.fixed.findIndex((o) => {
    const hw = (o.width ?? o.size ?? size) / 2, hd = (o.depth ?? o.size ?? size) / 2;
    return Math.abs(w[0] - o.x) <= hw && Math.abs(w[1] - o.z) <= hd;
  });
}
function wirePhysicalMouse(canvas) {
  canvas.addEventListener('mousedown', (e) => {
    if (e.button !== 0) return;
    const w = st.phys.toWorld(...canvasPoint(e));
    const i = obstacleAt(w);
    if (i >= 0) {
      st.selected = i;
      const o = st.scenario.obstacles.fixed[i];
      st.drag = { i, dx: o.x - w[0], dz: o.z - w[1], moved: false };
      st.dirty = true;
    } else {
      const size = Number($('obstacle-size').value) || 1.5;
      const list = [...st.scenario.obstacles.fixed, { x: +w[0].toFixed(2), z: +w[1].toFixed(2), size }];
      if (setObstacles(list)) st.selected = list.length - 1;
      st.dirty = true;
    }
  });
  canvas.addEventListener('mousemove', (e) => {
    if (!st.drag || !(e.buttons & 1)) return;
    const w = st.phys.toWorld(...canvasPoint(e));
    const list = st.scenario.obstacles.fixed.map((o) => ({ ...o }));
    list[st.drag.i].x = +(w[0] + st.drag.dx).toFixed(2);
    list[st.drag.i].z = +(w[1] + st.drag.dz).toFixed(2);
    st.dirty = true;
    try { st.pg.setObstacles(list); st.scenario.obstacles.fixed = list; } catch (_) { /* keep the last good place */ }
  });
  window.addEventListener('mouseup', () => { if (st.drag) { st.drag = null; writeUrl(); } });
  canvas.addEventListener('contextmenu', (e) => {
    e.preventDefault();
    const i = obstacleAt(st.phys.toWorld(...canvasPoint(e)));
    if (i >= 0) removeObstacle(i);
  });
}
function removeObstacle(i) {
  const list = st.scenario.obstacles.fixed.filter((_, j) => j !== i);
  if (setObstacles(list)) st.selected = -1;
}

// ---------- files: own ONNX ----------
// Loads the model in a throwaway worker first: a file that crashes tract must not take the walk with it.
function checkInWorker(name, bytes) {
  return new Promise((ok, fail) => {
    const w = new Worker('bench-worker.js', { type: 'module' });
    const done = (f, v) => { w.terminate(); f(v); };
    w.onmessage = (e) => (e.data.error ? done(fail, new Error(e.data.error)) : done(ok, e.data.checked));
    w.onerror = (e) => { e.preventDefault(); done(fail, new Error(`the model crashed the checker (${e.message || 'no message'})`)); };
    w.postMessage({ check: { name, bytes } });
  });
}
async function loadOnnx(file) {
  try {
    const bytes = new Uint8Array(await file.arrayBuffer());
    await checkInWorker(file.name, bytes);
    const k = rdw.addModel(file.name, bytes);
    st.models = rdw.models();
    st.modelBytes.set(file.name, bytes);
    refreshControllerSelects();
    say(`loaded ${file.name}: ${k === 3 ? 'a joint model (3 actions)' : 'a one-part model; choose it for a part'}`, 'ok');
  } catch (e) {
    const m = errText(e);
    say(m.startsWith(file.name) ? m : `${file.name}: ${m}`, 'error');
  }
}

// ---------- benchmark ----------
function runBench() {
  if (st.bench) { st.bench.terminate(); st.bench = null; $('bench').textContent = 'run 100 km'; return; }
  const km = Number($('bench-km').value) || 100;
  const w = new Worker('bench-worker.js', { type: 'module' });
  st.bench = w;
  $('bench').textContent = 'stop';
  $('bench-progress').value = 0;
  const lanes = st.race ? st.lanes : [st.lanes[0]];
  w.onmessage = (e) => {
    const m = e.data;
    if (m.progress !== undefined) $('bench-progress').value = m.progress;
    if (m.error) { say(`benchmark: ${m.error}`, 'error'); }
    if (m.results || m.error) {
      w.terminate(); st.bench = null; $('bench').textContent = 'run 100 km';
    }
    if (m.results) {
      st.lastBench = { km, seconds: m.seconds, results: m.results };
      const body = $('bench-table').tBodies[0];
      for (const r of m.results) {
        const s = r.summary, tr = body.insertRow();
        const cells = [r.label + (r.error ? ` (stopped: ${r.error})` : ''), s.resets, s.mean_virtual_m_between_resets?.toFixed(1) ?? '–',
          s.resets_per_100m.toFixed(3), s.mean_abs_delta_curvature.toExponential(2), m.seconds.toFixed(2)];
        for (const c of cells) tr.insertCell().textContent = c;
      }
    }
  };
  w.onerror = (e) => { say(`benchmark worker: ${e.message}`, 'error'); w.terminate(); st.bench = null; $('bench').textContent = 'run 100 km'; };
  w.postMessage({ scenario: JSON.stringify(st.scenario), lanes, km, models: [...st.modelBytes], walks: [...st.walkTexts] });
}

// ---------- export ----------
function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// ---------- start ----------
async function main() {
  await init();
  st.names = rdw.partNames();
  st.modelBytes = new Map();
  st.walkTexts = new Map();
  st.prefer = new URLSearchParams(location.search).get('renderer') || 'auto';
  fillSelect($('path'), [...st.names.paths.map((p) => [p, p]), [`replay:${WALK}`, 'recorded walk (OpenRDW)']]);
  // The views first, so the first drawing does not wait for the models.
  st.phys = await makeView($('phys'), st.prefer);
  st.virt = await makeView($('virt'), st.prefer);
  $('backend').textContent = st.phys.backend();
  wirePhysicalMouse($('phys'));
  try {
    const text = await (await fetch(`data/openrdw/${WALK.replace('openrdw-', '')}.csv`)).text();
    rdw.addWalk(WALK, text);
    st.walkTexts.set(WALK, text);
  } catch (e) { say(`recorded walk: ${errText(e)}`, 'error'); }
  await loadModels();
  const s = readUrl();
  st.scenario = s;
  scenarioToControls(s, true);
  $('race').checked = st.race;
  if (st.race) $('race-n').value = String(st.lanes.length);
  if (!rebuild()) { st.scenario = rdw.defaultScenario(); scenarioToControls(st.scenario); st.lanes = [['actg', 't2f', 's2c']]; rebuild(); }
  refreshControllerSelects();
  requestAnimationFrame(frame);
  wireControls();
}
async function loadModels() {
  if (!st.names.rl) return;
  let list = [];
  try {
    const r = await fetch('models/index.json');
    if (r.ok) list = await r.json();
  } catch (_) { /* no models served */ }
  for (const file of list) {
    try {
      const bytes = new Uint8Array(await (await fetch(`models/${file}`)).arrayBuffer());
      const name = file.replace(/\.onnx$/, '');
      rdw.addModel(name, bytes);
      st.modelBytes.set(name, bytes);
    } catch (e) { say(`models/${file}: ${errText(e)}`, 'error'); }
  }
  st.models = rdw.models();
}
function wireControls() {
  for (const p of ['translation', 'reset', 'curvature']) {
    $(`part-${p}`).onchange = () => {
      const parts = ['translation', 'reset', 'curvature'].map((q) => $(`part-${q}`).value);
      setController(parts);
    };
  }
  $('preset').onchange = () => { const p = presets()[Number($('preset').value)]; if (p) setController(p.parts); $('preset').value = ''; };
  for (const id of ['room-shape', 'room-size', 'path', 'seed']) $(id).onchange = () => rebuild();
  $('buffer').onchange = () => setResetBuffer(Number($('buffer').value));
  $('restart').onclick = () => { st.dirty = true; try { st.pg.restart(); } catch (e) { say(errText(e), 'error'); } };
  $('play').onclick = () => { st.playing = !st.playing; $('play').textContent = st.playing ? 'pause' : 'play'; };
  $('step').onclick = () => { st.pg.step(1); st.dirty = true; };
  const speed = () => { st.speed = Math.round(10 ** Number($('speed').value)); $('speed-label').textContent = st.speed; };
  $('speed').oninput = speed;
  speed();
  $('race').onchange = () => { st.race = $('race').checked; renderRaceLanes(); rebuild(); };
  $('race-n').onchange = () => { renderRaceLanes(); if (st.race) rebuild(); };
  $('random-obstacles').onclick = () => {
    try {
      const n = Math.max(1, Math.min(30, Number($('random-n').value) || 3));
      const list = st.pg.randomObstacles(n, Number($('obstacle-size').value) || 1.5, (Math.random() * 2 ** 32) >>> 0);
      setObstacles(list);
    } catch (e) { say(errText(e), 'error'); }
  };
  $('clear-obstacles').onclick = () => setObstacles([]);
  $('onnx').onchange = () => { for (const f of $('onnx').files) loadOnnx(f); $('onnx').value = ''; };
  document.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); });
  document.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    document.body.classList.remove('dragging');
    for (const f of e.dataTransfer.files) loadOnnx(f);
  });
  $('bench').onclick = runBench;
  $('export-trace').onclick = () => download('rdw-trace.csv', st.pg.traceCsv(0), 'text/csv');
  $('export-results').onclick = () => {
    const r = JSON.parse(st.pg.resultsJson());
    if (st.lastBench) r.benchmark = st.lastBench;
    download('rdw-results.json', JSON.stringify(r, null, 2), 'application/json');
  };
  $('copy-link').onclick = () => { writeUrl(); navigator.clipboard?.writeText(location.href).then(() => say('link copied', 'ok'), () => say(location.href)); };
  document.addEventListener('keydown', (e) => {
    if (['INPUT', 'SELECT', 'TEXTAREA'].includes(e.target.tagName)) return;
    if (e.code === 'Space') { e.preventDefault(); $('play').click(); }
    else if (e.code === 'ArrowRight') { e.preventDefault(); st.pg.step(e.shiftKey ? 100 : 1); st.dirty = true; }
    else if (e.code === 'ArrowUp' || e.code === 'ArrowDown') {
      e.preventDefault();
      const v = Math.max(0, Math.min(4, Number($('speed').value) + (e.code === 'ArrowUp' ? 0.25 : -0.25)));
      $('speed').value = v; speed();
    } else if ((e.code === 'Delete' || e.code === 'Backspace') && st.selected >= 0) removeObstacle(st.selected);
    else if (e.code === 'KeyR') $('restart').click();
  });
}

main().catch((e) => say(`start: ${errText(e)}`, 'error'));
