// ONNX policies: the bundled ones (`models/index.json`) and files given to the page. A file
// is loaded in a throwaway worker first: one that crashes tract must not take the walk with it.
import * as rdw from './pkg/rdw_web.js';
import { st, changed } from './state.js';
import { say, errText } from './messages.js';

/** The registered models, `[[name, actions, part or null], ...]` (empty on an error). */
export function models() {
  try { return rdw.models(); } catch (e) { say(`models: ${errText(e)}`, 'error'); return []; }
}

/** The controllers the models make, `[{name, controller, note}]` (empty on an error). */
export function modelPresets() {
  try { return rdw.modelPresets(); } catch (e) { say(`models: ${errText(e)}`, 'error'); return []; }
}

function checkInWorker(name, bytes) {
  return new Promise((ok, fail) => {
    const w = new Worker('bench-worker.js', { type: 'module' });
    const done = (f, v) => { w.terminate(); f(v); };
    w.onmessage = (e) => (e.data.error ? done(fail, new Error(e.data.error)) : done(ok, e.data.checked));
    w.onerror = (e) => { e.preventDefault(); done(fail, new Error(`the model crashed the checker (${e.message || 'no message'})`)); };
    w.postMessage({ check: { name, bytes } });
  });
}

/** What a loaded model is for, in words. */
function describe(name) {
  const m = models().find(([n]) => n === name);
  if (!m) return 'loaded';
  const [, k, part] = m;
  if (k === 3) return 'a joint model (3 actions): choose it as a preset or in any part';
  if (part && part !== 'joint') return `a ${part} model: choose it under ${part}`;
  return 'a one-action model; its file does not say which part it was trained for, so it is offered for every part';
}

/** Loads a file given to the page (file input or drop). */
export async function loadFile(file) {
  try {
    const bytes = new Uint8Array(await file.arrayBuffer());
    await checkInWorker(file.name, bytes);
    rdw.addModel(file.name, bytes);
    st.modelBytes.set(file.name, bytes);
    changed('models');
    say(`loaded ${file.name}: ${describe(file.name)}`, 'ok');
  } catch (e) {
    const m = errText(e);
    say(m.startsWith(file.name) ? m : `${file.name}: ${m}`, 'error');
  }
}

/** Loads the models the page is served with (none when the module has no RL). */
export async function loadBundled() {
  if (!st.names.rl) return;
  let list = [];
  try {
    const r = await fetch('models/index.json');
    if (r.ok) list = await r.json();
  } catch (_) { /* no models served */ }
  for (const file of list) {
    try {
      const r = await fetch(`models/${file}`);
      if (!r.ok) throw new Error(`HTTP ${r.status}`);
      const bytes = new Uint8Array(await r.arrayBuffer());
      const name = file.replace(/\.onnx$/, '');
      rdw.addModel(name, bytes);
      st.modelBytes.set(name, bytes);
    } catch (e) { say(`models/${file}: ${errText(e)}`, 'error'); }
  }
  changed('models');
}
