// @ts-check
// "Rank for my room": walks the suite runs the page hands this worker, one at a time, and
// computes the suite's statistics when asked (rdw-suite's code, as `rdw suite run` does).
// "Your controller"'s runs are walked by the worker holding its code; this one names them
// (`user`: job and scenario) and turns their metrics into records.
import init, * as rdw from './pkg/rdw_web.js';
import { register } from './assets.js';

const ready = init();
/** @type {import('./pkg/rdw_web.js').Rank | null} */
let rank = null;

/**
 * What the page asks: `init` (the suite's text, the scenario on screen as JSON, the rows and
 * paths, the models trained in the page, whether "your controller" ranks, and the models and
 * walks to register), a `job` to walk, the record of a job "your controller" walked
 * (`userRecord`), or the results of every record (`tabulate`, with the seconds taken and "your controller"'s code, whose hash the
 * provenance records).
 * @typedef {{init?: {toml: string, scenario: string, rows: string[] | null, paths: string[], extra: object[] | null, user: boolean} & import('./assets.js').Assets, job?: number, userRecord?: {job: number, metrics: object}, tabulate?: object[], seconds?: number, userSource?: string}} RankRequest
 * What it answers: `ready` (the number of jobs) with "your controller"'s runs, a job's
 * `record`, the `results`, or an error (with its job).
 * @typedef {{ready?: number, user?: {job: number, scenario: string}[], job?: number, record?: object, results?: object, error?: string}} RankReply
 */
/** @type {(m: RankReply) => void} */
const reply = (m) => postMessage(m);

onmessage = async (/** @type {MessageEvent<RankRequest>} */ e) => {
  const m = e.data;
  try {
    await ready;
    if (m.init) {
      const { toml, scenario, rows, paths, extra, user } = m.init;
      register(rdw, m.init);
      rank = new rdw.Rank(toml, scenario, rows, paths, extra ?? null, Boolean(user));
      const runs = [...rank.userJobs()].map((job) => ({ job, scenario: rank.jobScenario(job) }));
      reply({ ready: rank.jobs(), user: runs });
    } else if (m.userRecord) {
      const { job, metrics } = m.userRecord;
      reply({ job, record: rank.jobRecord(job, metrics) });
    } else if (m.job !== undefined) {
      reply({ job: m.job, record: rank.walk(m.job) });
    } else if (m.tabulate) {
      reply({ results: rank.results(m.tabulate, m.seconds, m.userSource ?? null) });
    }
  } catch (err) {
    reply({ error: err && err.message ? err.message : String(err), job: m.job });
  }
};
