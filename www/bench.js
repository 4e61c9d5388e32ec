// The benchmark: the walk's scenario (each race lane too) to `km` km in a worker.
import { st } from './state.js';
import { say, errText } from './messages.js';

const $ = (id) => document.getElementById(id);

function stop() {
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

/** Starts the benchmark, or stops the one running. */
export function runBench() {
  if (st.bench) { stop(); return; }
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
    w.postMessage({ scenario, lanes, km, models: [...st.modelBytes], walks: [...st.walkTexts] });
  } catch (e) {
    say(`benchmark: ${errText(e)}`, 'error');
    stop();
  }
}

export function wireBench() {
  $('bench').onclick = runBench;
}
