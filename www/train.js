// @ts-check
// "Train for this room": PPO on the room, obstacles and path model on screen, for one part, in
// a dedicated worker (train-worker.js, the trainer's own wasm module, loaded on the first
// click, never at first paint). A live learning curve, pause / go on / cancel, the checkpoint
// in IndexedDB (a reload offers to resume it), and the finished policy registered as a model
// at once (menus, race, benchmark; kept in IndexedDB) with its ONNX file and card to download.
import { st, scenario } from './state.js';
import { say, errText } from './messages.js';
import { addTrained } from './models.js';
import { download } from './download.js';
import { get, del, put, entries, RUN, MODELS } from './train-store.js';

/** @type {(id: string) => import('./dom.js').Control} */
const $ = (id) => /** @type {any} */ (document.getElementById(id));

/** The settings the form offers beside the part and the steps: [key, integer?]. Their
 * ranges are the trainer's (`Config::check`); a field left empty keeps the paper's value. */
/** @type {[string, boolean][]} */
export const FIELDS = [
  ['seed', true], ['envs', true], ['episode_steps', true], ['buffer_size', true], ['batch_size', true],
  ['epochs', true], ['learning_rate', false], ['gamma', false], ['lambda', false], ['hidden', true],
  ['layers', true], ['checkpoint_every', true], ['eval_steps', true],
];

const T = () => st.train;

function status(t) { $('train-status').textContent = t; }

// `cargo xtask run` serves the page as soon as its own module is built and builds the
// trainer's module (pkg-train) after it: until that is there, training waits and says so.
const BUILDING = 'the training module is still building (cargo xtask run builds it after the page); "train" works once it is here';
let moduleReady = false;
const moduleHere = (async () => {
  for (;;) {
    try {
      const r = await fetch('pkg-train/rdw_train_web_bg.wasm', { method: 'HEAD', cache: 'no-store' });
      if (r.status !== 404) break;
    } catch (e) { /* the server is restarting: ask again */ }
    if ($('train-status').textContent === '') status(BUILDING);
    await new Promise((ok) => setTimeout(ok, 2000));
  }
  moduleReady = true;
  if ($('train-status').textContent === BUILDING) status('');
  buttons();
})();

function buttons() {
  const t = T();
  $('train-start').disabled = !!t.worker || !moduleReady;
  $('train-resume').disabled = !moduleReady;
  $('train-pause').disabled = !t.worker || t.finishing;
  $('train-pause').textContent = t.paused ? 'go on' : 'pause';
  $('train-cancel').disabled = !t.worker;
  $('train-finish').disabled = !t.worker || t.finishing;
  $('train-onnx').disabled = $('train-card').disabled = !t.model;
  $('train-saved').hidden = !!t.worker || !t.saved;
  if (t.saved) $('train-saved-text').textContent = `a training is saved (${t.saved.name}, ${Math.round(t.saved.steps).toLocaleString('en')} steps):`;
}

/** The learning curve: reward per episode (blue) and resets per 100 m (red), each on its own scale. */
export function drawCurve() {
  const c = $('train-curve'), g = c.getContext('2d'), rows = T().rows;
  const w = c.width, h = c.height;
  g.fillStyle = '#fafaf6'; g.fillRect(0, 0, w, h);
  g.font = '10px sans-serif';
  const lines = [['episode_reward', '#2a6fdb', 'reward'], ['resets_per_100m', '#c0392b', 'resets/100 m']];
  lines.forEach(([k, col, label], li) => {
    const v = rows.map((r) => r[k]).filter(Number.isFinite);
    g.fillStyle = col;
    g.fillText(v.length ? `${label} ${v[v.length - 1].toFixed(2)}` : label, 4 + li * (w / 2), 10);
    if (v.length < 2) return;
    let lo = Math.min(...v), hi = Math.max(...v);
    if (hi - lo < 1e-9) { lo -= 1; hi += 1; }
    g.strokeStyle = col; g.beginPath();
    v.forEach((y, i) => {
      const px = (i / (v.length - 1)) * (w - 8) + 4, py = h - 4 - ((y - lo) / (hi - lo)) * (h - 20);
      if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
    });
    g.stroke();
  });
}

function show(steps, total) {
  const t = T(), r = t.rows[t.rows.length - 1];
  t.steps = steps; t.total = total;
  $('train-progress').value = total ? Math.min(1, steps / total) : 0;
  const rate = r ? `, ${Math.round(r.steps_per_s).toLocaleString('en')} steps/s` : '';
  status(`${Math.round(steps).toLocaleString('en')} / ${Math.round(total).toLocaleString('en')} steps, update ${r ? r.update : 0}${rate}${t.paused ? ', paused' : ''}`);
  drawCurve();
}

function endWorker() {
  const t = T();
  if (t.worker) t.worker.terminate();
  t.worker = null; t.running = false; t.paused = false; t.held = false; t.finishing = false;
  buttons();
}

async function onModel(m) {
  const t = T();
  const card = JSON.parse(m.card);
  addTrained(m.name, m.onnx, card);
  t.model = { name: m.name, onnx: m.onnx, card: m.card };
  try {
    await put(MODELS, m.name, { onnx: m.onnx, card: m.card });
    await del(RUN, 'current');
  } catch (e) { say(`train: the model is in the menus but not kept for a reload: ${errText(e)}`, 'warn'); }
  t.saved = null;
  const ev = card.evaluation;
  const vs = ev && ev.rl_resets_vs_heuristic !== undefined ? `: ${ev.rl.resets} resets against the heuristic's ${ev.heuristic.resets} (${ev.rl_resets_vs_heuristic.toFixed(3)}x) over ${ev.km.toFixed(1)} km` : '';
  status(`done: rl:${m.name}${vs}`);
  say(`trained rl:${m.name}; choose it under ${card.component}${vs}`, 'ok');
  endWorker();
}

function onMessage(m) {
  const t = T();
  if (m.error) { t.error = m.error; say(`train: ${m.error}`, 'error'); status(`stopped: ${m.error}`); endWorker(); refreshSaved(); return; }
  if (m.history) { t.rows = m.history; t.record = m.record; t.running = true; show(m.steps, m.total); }
  if (m.row) { t.rows.push(m.row); show(m.steps, m.total); }
  if (m.saved !== undefined) t.savedSteps = m.saved;
  if (m.paused) { t.held = true; status(`${$('train-status').textContent.replace(/, paused$/, '')}, paused`); }
  if (m.finishing) { t.finishing = true; buttons(); status(`exporting and evaluating rl:${t.record ? t.record.name : ''} over ${t.record ? t.record.config.eval_steps : ''} steps`); }
  if (m.model) onModel(m.model).catch((e) => { t.error = errText(e); say(`train: ${t.error}`, 'error'); endWorker(); });
}

function startWorker() {
  const t = T();
  const w = new Worker('train-worker.js', { type: 'module' });
  t.worker = w; t.error = null; t.model = null; t.finishing = false; t.paused = false; t.savedSteps = null;
  w.onmessage = (e) => onMessage(e.data);
  w.onerror = (e) => { e.preventDefault(); onMessage({ error: `the training worker crashed (${e.message || 'no message'})` }); };
  buttons();
  return w;
}

/** The paper's settings for `part`, from the trainer itself (a worker of its own, closed after). */
async function defaults(part) {
  await moduleHere;
  return new Promise((ok, fail) => {
    const w = new Worker('train-worker.js', { type: 'module' });
    const done = (f, v) => { w.terminate(); f(v); };
    w.onmessage = (e) => (e.data.error ? done(fail, new Error(e.data.error)) : done(ok, e.data.defaults));
    w.onerror = (e) => { e.preventDefault(); done(fail, new Error(e.message || 'the training worker did not start')); };
    w.postMessage({ defaults: part });
  });
}

/** Fills the settings with the paper's values for the part chosen. */
async function fillDefaults() {
  try {
    const d = await defaults($('train-part').value);
    for (const [k] of FIELDS) $(`train-${k}`).value = d[k];
    $('train-steps').value = d.steps;
  } catch (e) { say(`train: ${errText(e)}`, 'error'); }
}

/** A field's number; a malformed one is an error naming it (the trainer checks the ranges). */
function field(k, integer) {
  const raw = $(`train-${k}`).value.trim();
  if (raw === '') return undefined;
  const v = Number(raw);
  if (!Number.isFinite(v) || (integer && (!Number.isInteger(v) || v < 0))) throw new Error(`${k}: '${raw}' is not ${integer ? 'a whole number' : 'a number'}`);
  return v;
}

/** The form's settings (only the fields given: the others stay the paper's) and the room on
 * screen: `{part, settings, scenario}`. */
export function settingsFromForm() {
  const settings = {};
  for (const [k, int] of [...FIELDS, ['steps', true]]) { const v = field(k, int); if (v !== undefined) settings[k] = v; }
  // The room, obstacles, buffer, path model and virtual world on screen; the controller, seed
  // and length of the walks are the trainer's.
  return { part: $('train-part').value, settings, scenario: scenario() };
}

function budgetFromForm() {
  const raw = $('train-minutes').value.trim();
  if (raw === '') return { kind: 'steps' };
  const v = Number(raw);
  if (!(v > 0 && v <= 24 * 60)) throw new Error(`minutes: '${raw}' is not a duration in (0, 1440]`);
  return { kind: 'minutes', value: v };
}

function modelName(part) {
  let k = 1;
  const taken = new Set(st.modelBytes.keys());
  while (taken.has(`trained-${part}-${k}`)) k++;
  return `trained-${part}-${k}`;
}

/** Starts a training from the form; resolves once it runs (or was refused: a message). */
export async function start() {
  const t = T();
  if (t.worker) { say('train: a training runs already', 'warn'); return false; }
  if (!moduleReady) { say(`train: ${BUILDING}`, 'warn'); return false; }
  try {
    const form = settingsFromForm();
    const budget = budgetFromForm();
    const name = modelName(form.part);
    t.rows = []; t.record = null;
    if (t.saved) { await del(RUN, 'current'); t.saved = null; }
    startWorker().postMessage({ start: { ...form, budget, name } });
    status(`starting rl:${name}`);
    return true;
  } catch (e) { say(`train: ${errText(e)}`, 'error'); return false; }
}

/** Resumes the training saved in IndexedDB. */
export function resume() {
  const t = T();
  if (t.worker || !t.saved || !moduleReady) return false;
  t.rows = [];
  startWorker().postMessage({ resume: true });
  status(`resuming rl:${t.saved.name}`);
  return true;
}

export function pause() {
  const t = T();
  if (!t.worker || t.finishing) return;
  t.paused = !t.paused;
  t.held = false;
  t.worker.postMessage(t.paused ? { pause: true } : { go: true });
  buttons();
}

/** Cancels: the worker ends now; the last checkpoint stays in IndexedDB to resume. */
export async function cancel() {
  if (!T().worker) return;
  endWorker();
  status('cancelled; the last checkpoint is kept');
  await refreshSaved();
}

/** Ends the training now with what it learnt so far: export, evaluation, the model. */
export function finishNow() {
  const t = T();
  if (!t.worker || t.finishing) return;
  t.worker.postMessage({ stop: true });
}

async function refreshSaved() {
  try {
    const r = await get(RUN, 'current');
    T().saved = r && r.checkpoint ? { name: r.name, steps: r.steps } : null;
  } catch (e) { T().saved = null; say(`train: ${errText(e)}`, 'warn'); }
  buttons();
}

/** The models trained in this browser earlier, back in the menus. */
async function loadKept() {
  try {
    for (const [name, m] of await entries(MODELS)) {
      try { addTrained(name, m.onnx, JSON.parse(m.card)); T().kept.push(name); } catch (e) { say(`train: rl:${name}: ${errText(e)}`, 'error'); }
    }
  } catch (e) { say(`train: ${errText(e)}`, 'warn'); }
}

export async function wireTrain() {
  $('train-start').onclick = () => start();
  $('train-pause').onclick = () => pause();
  $('train-cancel').onclick = () => cancel();
  $('train-finish').onclick = () => finishNow();
  $('train-resume').onclick = () => resume();
  $('train-discard').onclick = async () => { try { await del(RUN, 'current'); } catch (e) { say(`train: ${errText(e)}`, 'error'); } refreshSaved(); };
  $('train-settings').ontoggle = () => { if ($('train-settings').open && $('train-seed').value === '') fillDefaults(); };
  $('train-part').onchange = () => { if ($('train-settings').open) fillDefaults(); };
  $('train-onnx').onclick = () => { const m = T().model; if (m) download(`${m.name}.onnx`, m.onnx, 'application/octet-stream'); };
  $('train-card').onclick = () => { const m = T().model; if (m) download(`${m.name}.json`, m.card, 'application/json'); };
  $('train-fields').replaceChildren(...FIELDS.map(([k]) => {
    const l = document.createElement('label');
    l.append(`${k} `);
    const i = document.createElement('input');
    i.id = `train-${k}`; i.placeholder = "paper's";
    l.append(i);
    return l;
  }));
  await loadKept();
  await refreshSaved();
  drawCurve();
}
