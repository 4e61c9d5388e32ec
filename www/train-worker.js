// @ts-check
// "Train for this room": the PPO trainer (crates/train through crates/train-web, its own wasm
// module, loaded only here) in a dedicated worker, so the page never waits on it. One update
// at a time; between updates the worker reads its messages (pause, go on, finish now). The
// checkpoint goes to IndexedDB every `checkpoint_every` updates, at a pause and at the end.
//
// In:  {defaults: component} | {start: {part, settings, scenario, budget, name}} (the paper's
//      settings for the part, `settings` over them, the scenario on screen) | {resume: true}
//      | {pause: true} | {go: true} | {stop: true} (finish now with what is learnt)
//      | {bench: {config, updates}} (throughput: the rows of `updates` updates, nothing kept)
// Out: {defaults} | {history, steps, total, record} | {row, steps, total} | {saved: update}
//      | {paused} | {finishing} | {model: {name, onnx, card}} | {bench: rows} | {error}
import init, * as tr from './pkg-train/rdw_train_web.js';
import { put, get, RUN } from './train-store.js';

const ready = init();
let trainer = null, record = null, paused = false, stopNow = false, wake = null;

const tick = () => new Promise((ok) => setTimeout(ok, 0));
const text = (e) => (e && e.message ? e.message : String(e));

async function save() {
  record.checkpoint = trainer.checkpoint();
  record.steps = trainer.steps();
  await put(RUN, 'current', record);
  postMessage({ saved: record.steps });
}

function overBudget(row) {
  const b = record.budget;
  return b && b.kind === 'minutes' && row && row.wall_s >= b.value * 60;
}

async function loop() {
  const t0 = performance.now();
  const every = record.config.checkpoint_every;
  let row = null;
  while (!trainer.done() && !stopNow && !overBudget(row)) {
    if (paused) {
      await save();
      postMessage({ paused: true });
      await new Promise((ok) => { wake = ok; });
      continue;
    }
    row = JSON.parse(trainer.iterate());
    postMessage({ row, steps: trainer.steps(), total: trainer.totalSteps() });
    if (row.update % every === 0) await save();
    await tick(); // messages (pause, stop) are read here
  }
  await save();
  postMessage({ finishing: true });
  const m = trainer.finish((performance.now() - t0) / 1000);
  const onnx = m.onnx();
  postMessage({ model: { name: record.name, onnx, card: m.card() } }, { transfer: [onnx.buffer] });
  m.free();
}

/**
 * What the page asks: the paper's settings of a part (`defaults`), `pause`, go on (`go`),
 * `stop` (finish now), a few timed updates (`bench`), a new training (`start`: the part, the
 * settings, the scenario, the budget and the run's name) or `resume` the one saved.
 * @typedef {{defaults?: string, pause?: boolean, go?: boolean, stop?: boolean, bench?: {config: object, updates: number}, start?: {part: string, settings: object, scenario: object, budget: object, name: string}, resume?: boolean}} TrainRequest
 * What it answers: the `defaults`, the `bench` rows, the `history` so far (with the steps,
 * the total and the run's record), each update's `row`, `saved` (a checkpoint's steps),
 * `paused`, `finishing`, the `model` made, or an error.
 * @typedef {{defaults?: object, bench?: object[], history?: object[], row?: object, steps?: number, total?: number, record?: object, saved?: number, paused?: boolean, finishing?: boolean, model?: {name: string, onnx: Uint8Array, card: string}, error?: string}} TrainReply
 */
onmessage = async (/** @type {MessageEvent<TrainRequest>} */ e) => {
  const m = e.data;
  try {
    await ready;
    if (m.defaults) { postMessage({ defaults: JSON.parse(tr.paperConfig(m.defaults)) }); return; }
    if (m.pause) { paused = true; return; }
    if (m.go) { paused = false; if (wake) { wake(); wake = null; } return; }
    if (m.stop) { stopNow = true; paused = false; if (wake) { wake(); wake = null; } return; }
    if (m.bench) {
      const t = new tr.Trainer(JSON.stringify(m.bench.config));
      const rows = [];
      for (let i = 0; i < m.bench.updates; i++) rows.push(JSON.parse(t.iterate()));
      t.free();
      postMessage({ bench: rows });
      return;
    }
    if (trainer) throw new Error('a training runs in this worker already');
    if (m.start) {
      const { part, settings, scenario, budget, name } = m.start;
      const config = { ...JSON.parse(tr.paperConfig(part)), ...settings, scenario };
      record = { name, budget, config, checkpoint: null, steps: 0 };
      trainer = new tr.Trainer(JSON.stringify(config));
    } else if (m.resume) {
      record = await get(RUN, 'current');
      if (!record || !record.checkpoint) throw new Error('no saved training to resume');
      trainer = tr.Trainer.resume(record.checkpoint);
    } else return;
    postMessage({ history: JSON.parse(trainer.history()), steps: trainer.steps(), total: trainer.totalSteps(), record: { name: record.name, budget: record.budget, config: record.config } });
    await loop();
  } catch (err) {
    postMessage({ error: text(err) });
  }
};
