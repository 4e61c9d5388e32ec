// "Rank for my room": walks the suite runs the page hands this worker, one at a time, and
// computes the suite's statistics when asked (rdw-suite's code, as `rdw suite run` does).
// "Your controller"'s runs are walked by the worker holding its code; this one names them
// (`user`: job and scenario) and turns their metrics into records.
import init, * as rdw from './pkg/rdw_web.js';
import { register } from './assets.js';

const ready = init();
let rank = null;

onmessage = async (e) => {
  const m = e.data;
  try {
    await ready;
    if (m.init) {
      const { toml, scenario, rows, paths, extra, user } = m.init;
      register(rdw, m.init);
      rank = new rdw.Rank(toml, scenario, rows, paths, extra ?? null, Boolean(user));
      const runs = [...rank.userJobs()].map((job) => ({ job, scenario: rank.jobScenario(job) }));
      postMessage({ ready: rank.jobs(), user: runs });
    } else if (m.userRecord) {
      const { job, metrics } = m.userRecord;
      postMessage({ job, record: rank.jobRecord(job, metrics) });
    } else if (m.job !== undefined) {
      postMessage({ job: m.job, record: rank.walk(m.job) });
    } else if (m.tabulate) {
      postMessage({ results: rank.results(m.tabulate, m.seconds) });
    }
  } catch (err) {
    postMessage({ error: err && err.message ? err.message : String(err), job: m.job });
  }
};
