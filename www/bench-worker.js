// @ts-check
// The "run 100 km" benchmark: walks each controller in this worker, posting progress.
import init, * as rdw from './pkg/rdw_web.js';
import { register } from './assets.js';

const ready = init();

/**
 * What the page asks: a model to check (`check`), or the benchmark of `scenario` (JSON) for
 * `lanes` (controllers) to `km` km, with the models and walks to register (`assets.js`).
 * @typedef {{check?: {name: string, bytes: Uint8Array}, scenario?: string, lanes?: import('./state.js').Controller[], km?: number} & import('./assets.js').Assets} BenchRequest
 * What it answers: `checked` (the model's actions), progress in [0, 1], then the results
 * (`Bench.results`) and the time, or an error.
 * @typedef {{checked?: number, progress?: number, results?: any, seconds?: number, error?: string}} BenchReply
 */
/** @type {(m: BenchReply) => void} */
const reply = (m) => postMessage(m);

onmessage = async (/** @type {MessageEvent<BenchRequest>} */ e) => {
  const { scenario, lanes, km, check } = e.data;
  try {
    await ready;
    // A model the page was given: loaded here first, so a file that trips tract costs only this worker.
    if (check) { reply({ checked: rdw.addModel(check.name, check.bytes) }); return; }
    register(rdw, e.data);
    const bench = new rdw.Bench(scenario, lanes, km);
    const t = performance.now();
    let last = t;
    while (!bench.done()) {
      const p = bench.run(20000);
      const now = performance.now();
      if (now - last > 100) { reply({ progress: p }); last = now; }
    }
    reply({ progress: 1, results: bench.results(), seconds: (performance.now() - t) / 1000 });
    bench.free();
  } catch (err) {
    reply({ error: err && err.message ? err.message : String(err) });
  }
};
