// @ts-check
// The benchmark: the walk's scenario (each race lane too) to `km` km in a worker; "your
// controller", when it runs, in a worker of its own (user-controller.js).
import { st } from './state.js';
import { say, errText } from './messages.js';
import { assets } from './assets.js';
import { benchCode, stopBenchCode } from './user-controller.js';
import { $ } from './dom.js';


/** Ends the benchmark's worker; `all`: "your controller"'s too (the stop button). */
function stop(all = false) {
  if (all) stopBenchCode();
  if (st.bench) st.bench.terminate();
  st.bench = null;
  $('bench').textContent = 'run 100 km';
}

function showResults(m) {
  const body = $('bench-table').tBodies[0];
  for (const r of m.results) {
    const s = r.summary, tr = body.insertRow();
    const cells = [r.label + (r.error ? ` (stopped: ${r.error})` : ''), s.resets, s.mean_virtual_m_between_resets?.toFixed(1) ?? '–',
      s.resets_per_100m.toFixed(3), s.mean_abs_delta_curvature?.toExponential(2) ?? '–', m.seconds.toFixed(2)];
    for (const c of cells) tr.insertCell().textContent = c;
  }
}

/** "Your controller" over the same kilometres: its own row when it ends. */
function benchUser(km) {
  st.lastUserBench = null;
  benchCode(st.user.code, km).then((r) => {
    st.lastUserBench = { km, seconds: r.seconds, summary: r.summary, error: null };
    showResults({ results: [{ label: 'your controller (JS)', summary: r.summary, error: null }], seconds: r.seconds });
  }, (e) => {
    st.lastUserBench = { km, seconds: null, summary: null, error: errText(e) };
    if (errText(e) !== 'stopped') say(`benchmark, your controller: ${errText(e)}`, 'error');
  });
}

/** Starts the benchmark, or stops the one running. */
export function runBench() {
  if (st.bench) { stop(true); return; }
  try {
    const km = Number($('bench-km').value) || 100;
    const all = st.pg.controllers();
    const lanes = st.race ? all : [all[0]];
    const scenario = st.pg.scenarioJson();
    const w = new Worker('bench-worker.js', { type: 'module' });
    st.bench = w;
    $('bench').textContent = 'stop';
    $('bench-progress').value = 0;
    w.onmessage = (e) => {
      const m = e.data;
      if (m.progress !== undefined) $('bench-progress').value = m.progress;
      if (m.error) say(`benchmark: ${m.error}`, 'error');
      if (m.results || m.error) stop();
      if (m.results) {
        st.lastBench = { km, seconds: m.seconds, results: m.results };
        try { showResults(m); } catch (err) { say(`benchmark: ${errText(err)}`, 'error'); }
      }
    };
    w.onerror = (e) => { e.preventDefault(); say(`benchmark worker: ${e.message}`, 'error'); stop(); };
    w.postMessage({ scenario, lanes, km, ...assets(st) });
    if (st.user.running) benchUser(km);
  } catch (e) {
    say(`benchmark: ${errText(e)}`, 'error');
    stop();
  }
}

export function wireBench() {
  $('bench').onclick = runBench;
}
