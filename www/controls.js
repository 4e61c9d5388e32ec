// @ts-check
// The controls: controller menu (whole redirectors), part selects and presets, room, virtual
// world and path (world.js), run, race lanes, export, keys.
// `syncControls` draws every control from the state (the walk's scenario and controllers);
// the handlers only call the edits of state.js.
import { st, scenario, controllers, edit, applyRace, undoEdit, redoEdit, setController, setResetBuffer, setObstacles, restart, step } from './state.js';
import { models, modelPresets, loadFile, modelsForRoom } from './models.js';
import { say, errText, guard } from './messages.js';
import { $, option, selectValue } from './dom.js';
import { fillWorldSelects, syncWorldControls, wireWorldControls } from './world.js';
import { download } from './download.js';
import { importRoom } from './room-editor.js';
/** @typedef {import('./state.js').Controller} Controller */
export const PARTS = ['translation', 'reset', 'curvature'];
// Heuristic combinations offered besides the registry's presets.
const EXAMPLES = [
  ['actg', 't2f', 's2c'], ['none', 't2f', 's2c'], ['ctg', 't2c', 's2c'], ['actg', 't2f', 's2o'],
  ['none', 't2f', 'none'], ['none', '2to1', 'none'], ['none', 'corner', 'none'], ['actg', 't2c', 's2o'],
];

/** @type {(parts: string[]) => Controller} */
const spec = ([translation, reset, curvature]) => ({ translation, reset, curvature });
const same = (a, b) => a && b && PARTS.every((p) => a[p] === b[p]);
const wholeName = (c) => (c.translation === c.reset && c.reset === c.curvature ? c.translation : null);

/** How the page names a controller: `(ACTG, T2F, S2C)`, or a whole one's name. */
export function controllerLabel(c) {
  const w = wholeName(c);
  return w ? w.toUpperCase() : `(${PARTS.map((p) => c[p].toUpperCase()).join(', ')})`;
}

/** A registered part's `{name, description, citation}`, or null. */
function partInfo(part, name) {
  return st.catalogue?.parts?.[part]?.find((i) => i.name === name) ?? null;
}
const infoText = (i) => (i ? `${i.description}${i.citation ? ` (${i.citation})` : ''}` : '');

/** The registry's whole redirectors, `[{name, description, citation}]`. */
const redirectors = () => st.catalogue?.redirectors ?? [];
const redirectorInfo = (name) => redirectors().find((i) => i.name === name) ?? null;
/** The registered whole redirector controller `c` is (all three slots name it), or null. */
function wholeRedirector(c) {
  const w = c && wholeName(c);
  return w && redirectorInfo(w) ? w : null;
}
/** The registry's first preset (the paper's heuristic): what leaving a whole controller gives. */
const heuristic = () => st.catalogue?.presets?.[0]?.controller ?? spec(EXAMPLES[0]);

/** What a model (`rl:NAME`) is, in words; `part`: the slot it is shown for. */
function modelText(name) {
  const m = models().find(([n]) => `rl:${n}` === name);
  if (!m) return 'an RL model that is not loaded';
  const [n, k, p] = m;
  const c = st.modelCards.get(n);
  const room = c ? `, trained for ${c.room}${c.spread ? `; ${c.spread}` : ''}` : '';
  if (k === 3) return `${n}: a joint RL model (all three parts)${room}`;
  if (p && p !== 'joint') return `${n}: an RL ${p} model${room}`;
  return `${n}: a one-action RL model; its file does not say which part it was trained for${room}`;
}

/** One line about a part choice (the `title` of its option and the line under the selects). */
function partText(part, name) {
  if (name.startsWith('rl:')) return modelText(name);
  const i = partInfo(part, name);
  return i ? `${name.toUpperCase()}: ${infoText(i)}` : name;
}

/**
 * Every preset: the registry's, the page's examples, the whole redirectors, the models'
 * (`note` when there is one).
 */
export function presets() {
  const out = [];
  for (const p of st.catalogue?.presets ?? []) {
    out.push({ name: `${p.info.name} ${controllerLabel(p.controller)}`, controller: p.controller, title: infoText(p.info), note: null });
  }
  for (const e of EXAMPLES) {
    const c = spec(e);
    if (out.some((p) => same(p.controller, c))) continue;
    if (!PARTS.every((p) => st.names[p].includes(c[p]))) continue;
    out.push({ name: controllerLabel(c), controller: c, title: PARTS.map((p) => partText(p, c[p])).join('\n'), note: null });
  }
  for (const i of redirectors()) {
    const c = spec([i.name, i.name, i.name]);
    out.push({ name: controllerLabel(c), controller: c, title: infoText(i), note: null });
  }
  for (const p of modelPresets()) {
    out.push({ name: p.name, controller: p.controller, title: p.note ?? PARTS.map((q) => partText(q, p.controller[q])).join('\n'), note: p.note ?? null });
  }
  return out;
}

/** `f` with its errors kept as messages: no handler throws past the page. */
const safe = (f) => function handler(...a) {
  try { return f.apply(this, a); } catch (e) { say(errText(e), 'error'); return undefined; }
};

/** The message shown when a preset with a note is chosen (the note without its model name). */
function noteMessage(p) {
  const i = p.note.indexOf(': ');
  const rest = i > 0 && p.name.endsWith(p.note.slice(0, i)) ? p.note.slice(i + 2) : p.note;
  return `${p.name}: ${rest}`;
}

// ---------- drawing the controls from the state ----------

/** Fills the controller menu, the part selects and the preset list (after the models changed). */
export function fillControllerSelects() {
  $('whole').replaceChildren(option('', 'three parts (below)', 'a translation gain, a reset and a curvature gain chosen apart'),
    ...redirectors().map((i) => option(i.name, i.name.toUpperCase(), infoText(i))));
  fillWorldSelects();
  const ms = st.pg ? modelsForRoom(models(), scenario()) : models();
  for (const part of PARTS) {
    const opts = st.names[part].map((n) => option(n, n, partText(part, n)));
    for (const [n, k, p] of ms) {
      const name = `rl:${n}`;
      if (k === 3) opts.push(option(name, `RL joint: ${n}`, modelText(name)));
      else if (!p || p === 'joint' || p === part) opts.push(option(name, `RL: ${n}${p ? '' : ' (part not named)'}`, modelText(name)));
    }
    $(`part-${part}`).replaceChildren(...opts);
  }
  const ps = presets();
  $('preset').replaceChildren(option('', 'choose a preset…'), ...ps.map((p, i) => option(String(i), p.name, p.title)));
  $('preset').value = '';
}

/** Draws every control from the walk's scenario and controllers. */
export function syncControls() {
  if (!st.pg) return;
  const s = scenario();
  const c = controllers()[0];
  const whole = wholeRedirector(c);
  $('whole').value = whole ?? '';
  for (const part of PARTS) selectValue($(`part-${part}`), c[part], whole ? `${c[part]} (whole controller)` : c[part]);
  $('about').textContent = whole
    ? `controller: ${whole.toUpperCase()}: ${infoText(redirectorInfo(whole))}`
    : PARTS.map((p) => `${p}: ${partText(p, c[p])}`).join('\n');
  const preset = guard('room', () => st.pg.roomPreset(), null);
  if (preset) $('room-shape').value = preset;
  else selectValue($('room-shape'), '', `other (${s.room.shape})`);
  $('room-size').value = s.room.shape === 'rect' || s.room.shape === 'square' ? s.room.width : s.room.size;
  $('buffer').value = s.reset_buffer;
  selectValue($('path'), s.path);
  syncWorldControls(s);
  $('seed').value = s.seed;
  $('race').checked = st.race;
  $('race-n').value = String(st.raceN);
  renderRaceLanes();
}

/** The race lanes' selects (lanes 2 to 4; lane 1 is the controller above). */
function renderRaceLanes() {
  const box = $('race-lanes');
  box.replaceChildren();
  if (!st.race) return;
  const ps = presets();
  const lanes = controllers();
  for (let i = 1; i < st.raceN; i++) {
    const sel = document.createElement('select');
    sel.id = `race-lane-${i}`;
    sel.replaceChildren(...ps.map((p, j) => option(String(j), p.name, p.title)));
    const cur = lanes[i] ?? st.raceLanes[i - 1];
    const j = ps.findIndex((p) => same(p.controller, cur));
    if (j >= 0) sel.value = String(j);
    else if (cur) { sel.add(option('own', controllerLabel(cur))); sel.value = 'own'; }
    sel.onchange = safe(() => {
      const p = ps[Number(sel.value)];
      if (!p) return;
      if (p.note) say(noteMessage(p));
      st.raceLanes[i - 1] = p.controller;
      applyRace();
    });
    const l = document.createElement('label');
    l.append(`controller ${i + 1} `, sel);
    // What it is, from the registry (the option's title), under the select.
    const about = document.createElement('div');
    about.className = 'about';
    about.textContent = sel.selectedOptions[0]?.title ?? '';
    box.append(l, about);
  }
}

/** Race lanes not chosen yet get the presets after the first. */
function fillRaceLanes() {
  const ps = presets();
  for (let i = 1; i < st.raceN; i++) {
    if (!st.raceLanes[i - 1]) st.raceLanes[i - 1] = ps[Math.min(i, ps.length - 1)].controller;
  }
}

/** Race mode from a link: the lanes' controllers. */
export function setRaceLanes(lanes) {
  st.race = true;
  st.raceN = lanes.length;
  st.raceLanes = lanes.slice(1);
}

// ---------- handlers ----------

/** The controller the part selects show, after `changedPart` was changed. */
function selectedController(changedPart) {
  const c = Object.fromEntries(PARTS.map((p) => [p, $(`part-${p}`).value]));
  const joints = new Set(models().filter(([, k]) => k === 3).map(([n]) => `rl:${n}`));
  const picked = c[changedPart];
  if (joints.has(picked)) return { translation: picked, reset: picked, curvature: picked };
  // Leaving a joint model or a whole redirector: the other parts become the heuristic's.
  const h = heuristic();
  const leavingWhole = wholeRedirector(controllers()[0]) !== null;
  for (const p of PARTS) if (p !== changedPart && (leavingWhole || joints.has(c[p]))) c[p] = h[p];
  return c;
}

/** The room from the shape and size controls (the core's presets). */
function applyRoom() {
  let shape = $('room-shape').value;
  const size = Number($('room-size').value);
  // A size typed for the user study's (or another) room makes a square of that size.
  if (shape === '' || (shape === 'user-study' && st.pg.roomPreset() === 'user-study' && size !== scenario().room.width)) shape = 'square';
  return edit((pg) => pg.setRoom(shape, size));
}

export function speedFromSlider() {
  st.speed = Math.round(10 ** Number($('speed').value));
  $('speed-label').textContent = String(st.speed);
}

export function togglePlay() {
  st.playing = !st.playing;
  $('play').textContent = st.playing ? 'pause' : 'play';
}

/** Removes fixed obstacle `i`. */
export function removeObstacle(i) {
  const list = scenario().obstacles.fixed.filter((_, j) => j !== i);
  if (setObstacles(list)) st.selected = -1;
}

export function wireControls() {
  for (const part of PARTS) {
    $(`part-${part}`).onchange = () => setController(0, selectedController(part));
  }
  $('whole').onchange = () => {
    const w = $('whole').value;
    if (w) setController(0, spec([w, w, w]));
    else if (wholeRedirector(controllers()[0])) setController(0, heuristic());
  };
  $('preset').onchange = () => {
    const p = presets()[Number($('preset').value)];
    $('preset').value = '';
    if (!p) return;
    if (p.note) say(noteMessage(p));
    setController(0, p.controller);
  };
  $('room-shape').onchange = applyRoom;
  $('room-size').onchange = applyRoom;
  $('path').onchange = () => edit((pg) => pg.setPath($('path').value));
  wireWorldControls();
  $('seed').onchange = () => edit((pg) => pg.setSeed(Math.max(0, Math.floor(Number($('seed').value) || 0))));
  $('undo').onclick = () => undoEdit();
  $('redo').onclick = () => redoEdit();
  $('buffer').onchange = () => setResetBuffer(Number($('buffer').value));
  $('restart').onclick = () => restart();
  $('play').onclick = togglePlay;
  $('step').onclick = () => step(1);
  $('speed').oninput = speedFromSlider;
  speedFromSlider();
  $('race').onchange = () => {
    st.race = $('race').checked;
    if (st.race) fillRaceLanes();
    applyRace();
  };
  $('race-n').onchange = () => {
    st.raceN = Number($('race-n').value);
    fillRaceLanes();
    if (st.race) applyRace();
  };
  $('random-obstacles').onclick = () => guard('random obstacles', () => {
    const n = Math.max(1, Math.min(30, Number($('random-n').value) || 3));
    const size = Number($('obstacle-size').value) || 1.5;
    setObstacles(st.pg.randomObstacles(n, size, (Math.random() * 2 ** 32) >>> 0));
  });
  $('clear-obstacles').onclick = () => setObstacles([]);
  $('onnx').onchange = () => { for (const f of $('onnx').files) loadFile(f); $('onnx').value = ''; };
  document.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); });
  document.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
  document.addEventListener('drop', safe((e) => {
    e.preventDefault();
    document.body.classList.remove('dragging');
    for (const f of e.dataTransfer.files) (/\.toml$/i.test(f.name) ? importRoom(f) : loadFile(f));
  }));
  $('export-trace').onclick = () => guard('export', () => download('rdw-trace.csv', st.pg.traceCsv(0), 'text/csv'));
  $('export-results').onclick = () => guard('export', () => {
    const r = JSON.parse(st.pg.resultsJson());
    if (st.lastBench) r.benchmark = st.lastBench;
    download('rdw-results.json', JSON.stringify(r, null, 2), 'application/json');
  });
  $('copy-link').onclick = () => {
    navigator.clipboard?.writeText(location.href).then(() => say('link copied', 'ok'), () => say(location.href));
  };
  for (const el of document.querySelectorAll('#controls *')) {
    for (const on of ['onchange', 'onclick', 'oninput']) if (el[on]) el[on] = safe(el[on]);
  }
  document.addEventListener('keydown', safe((e) => {
    if (['INPUT', 'SELECT', 'TEXTAREA'].includes(e.target.tagName)) return;
    if (e.code === 'Space') { e.preventDefault(); togglePlay(); }
    else if (e.code === 'ArrowRight') { e.preventDefault(); step(e.shiftKey ? 100 : 1); }
    else if (e.code === 'ArrowUp' || e.code === 'ArrowDown') {
      e.preventDefault();
      const v = Math.max(0, Math.min(4, Number($('speed').value) + (e.code === 'ArrowUp' ? 0.25 : -0.25)));
      $('speed').value = v;
      speedFromSlider();
    } else if ((e.code === 'Delete' || e.code === 'Backspace') && st.selected >= 0) removeObstacle(st.selected);
    else if (e.code === 'KeyR') restart();
    // Ctrl+Z / Ctrl+Shift+Z (or Ctrl+Y): the scenario edits (the room editor, when open,
    // takes these keys for its drawing first).
    else if ((e.ctrlKey || e.metaKey) && e.code === 'KeyZ') { e.preventDefault(); if (e.shiftKey) redoEdit(); else undoEdit(); }
    else if ((e.ctrlKey || e.metaKey) && e.code === 'KeyY') { e.preventDefault(); redoEdit(); }
  }));
}
