// The "run 100 km" benchmark: walks each controller in this worker, posting progress.
import init, * as rdw from './pkg/rdw_web.js';
import { register } from './assets.js';

const ready = init();

onmessage = async (e) => {
  const { scenario, lanes, km, check } = e.data;
  try {
    await ready;
    // A model the page was given: loaded here first, so a file that trips tract costs only this worker.
    if (check) { postMessage({ checked: rdw.addModel(check.name, check.bytes) }); return; }
    register(rdw, e.data);
    const bench = new rdw.Bench(scenario, lanes, km);
    const t = performance.now();
    let last = t;
    while (!bench.done()) {
      const p = bench.run(20000);
      const now = performance.now();
      if (now - last > 100) { postMessage({ progress: p }); last = now; }
    }
    postMessage({ progress: 1, results: bench.results(), seconds: (performance.now() - t) / 1000 });
    bench.free();
  } catch (err) {
    postMessage({ error: err && err.message ? err.message : String(err) });
  }
};
