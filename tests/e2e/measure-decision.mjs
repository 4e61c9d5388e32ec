// One RL decision in wasm against onnxruntime-web, in one run of headless chromium, timed like
// with like: models/rl-curvature.onnx's forward pass called once per observation from
// JavaScript (batch 1, warm) on both sides, ours through the module's `ForwardPass.run` (the
// `rdw_policy` path `rl:` runs) and onnxruntime-web's (wasm backend, one thread) through
// `await session.run()`, on the same observations of a walk, each timed with performance.now()
// over blocks of --block calls (Chromium coarsens performance.now() to 100 us, 5 us when
// cross-origin isolated, as this page is; a call takes a few microseconds), the rows taking turns block by
// block, and their actions compared. Also
// the older figures timed as one loop inside wasm (`timeDecisionParts`, `timeDecision`), as
// their own rows. The walk's room and obstacles are printed with the figures.
// A measurement, not a test: onnxruntime-web is fetched only for it
// (`npm install --no-save onnxruntime-web@1.31.1` in tests/e2e; without it its rows are skipped).
// Usage (after `cargo xtask web`): node tests/e2e/measure-decision.mjs [--n 20000] [--block 100]
//   [--room 15 | --room 10x8] [--obstacles 0] [--out FILE [--overwrite]]
import { existsSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve, browser } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const FLAGS = { '--n': true, '--block': true, '--room': true, '--obstacles': true, '--out': true, '--overwrite': false };
const die = (msg) => { console.error(`error: ${msg}`); process.exit(2); };
const args = {};
for (let i = 2; i < process.argv.length; i++) {
  const a = process.argv[i];
  if (!(a in FLAGS)) die(`unknown flag ${a} (${Object.keys(FLAGS).join(', ')})`);
  if (FLAGS[a]) {
    if (i + 1 >= process.argv.length) die(`${a}: needs a value`);
    args[a] = process.argv[++i];
  } else args[a] = true;
}
const int = (flag, dflt, min) => {
  const v = args[flag] === undefined ? dflt : Number(args[flag]);
  if (!Number.isInteger(v) || v < min) die(`${flag}: ${args[flag]} is not an integer >= ${min}`);
  return v;
};
const n = int('--n', 20000, 1);
const block = int('--block', 100, 1);
if (n % block) die(`--block: ${block} does not divide --n ${n}`);
const obstacles = int('--obstacles', 0, 0);
const roomText = args['--room'] ?? '15';
const room = roomText.split('x').map(Number);
if (room.length > 2 || !room.every((v) => Number.isFinite(v) && v > 0)) die(`--room: ${roomText} is not a side or WxD in metres`);
const [width, depth] = [room[0], room[1] ?? room[0]];
const out = args['--out'] && resolve(args['--out']);
if (out && existsSync(out) && !args['--overwrite']) die(`--out: ${out} exists (--overwrite replaces it)`);
if (out && !existsSync(dirname(out))) die(`--out: no folder ${dirname(out)}`);
const scenario = `[room]\nwidth = ${width}\ndepth = ${depth}\n[obstacles]\nrandom = ${obstacles}\n`;

const ORT = join(here, 'node_modules/onnxruntime-web/dist');
const model = await readFile(join(here, '../../models/rl-curvature.onnx'));
const load = () => readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
const load0 = load();

const server = await serve();
const ctx = await browser();
const errors = [];
let r;
try {
  const p = await ctx.newPage();
  p.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  if (existsSync(ORT)) {
    await p.route('**/ort/**', (route) => {
      const file = join(ORT, new URL(route.request().url()).pathname.split('/ort/')[1]);
      const type = file.endsWith('.wasm') ? 'application/wasm' : 'text/javascript';
      return readFile(file).then((body) => route.fulfill({ body, contentType: type }), () => route.fulfill({ status: 404 }));
    });
  }
  // A document of the page's origin without the playground (its frame loop would share the
  // CPU), served cross-origin isolated so that performance.now() is finer (5 us, not 100 us).
  await p.route('**/measure-decision.html', (route) => route.fulfill({
    body: '<!doctype html><title>measure-decision</title>', contentType: 'text/html',
    headers: { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' },
  }));
  await p.goto(`${server.url}measure-decision.html`);
  r = await p.evaluate(async ({ bytes, n, block, scenario, ort }) => {
    const rdw = await import('/pkg/rdw_web.js');
    await rdw.default();
    rdw.addModel('bench-curvature', new Uint8Array(bytes));
    const res = { ua: navigator.userAgent, isolated: self.crossOriginIsolated };
    // performance.now()'s resolution here: the smallest step between two readings.
    let tick = Infinity;
    for (let k = 0, t = performance.now(); k < 200000; k++) {
      const u = performance.now();
      if (u > t) { tick = Math.min(tick, u - t); t = u; }
    }
    res.tick_us = tick * 1000;

    // The older figures: each timed as one loop inside wasm.
    rdw.timeDecisionParts('bench-curvature', 3000, false, scenario); // warm the wasm tiers up
    rdw.timeDecisionParts('bench-curvature', 3000, true, scenario);
    const parts = rdw.timeDecisionParts('bench-curvature', n, false, scenario);
    const tractParts = rdw.timeDecisionParts('bench-curvature', n, true, scenario);
    Object.assign(res, {
      room: parts.room, obstacles: parts.obstacles, engine: parts.engine,
      loop: {
        observe_us: parts.observe_us, forward_us: parts.forward_us, tract_us: tractParts.forward_us,
        decision_us: rdw.timeDecision('bench-curvature', n, false, scenario),
        decision_tract_us: rdw.timeDecision('bench-curvature', n, true, scenario),
      },
    });
    const obs = parts.observations;
    const at = (k) => obs.subarray(k * 64, k * 64 + 64);

    // Per call from JavaScript, every row the same way: `call(k)` gives observation k's action
    // (a promise-returning call, onnxruntime-web's, is awaited; a plain one is not); after 3000
    // warm-up calls per row, each block of `block` observations is timed with performance.now()
    // on every row in turn, so a change of load on the shared cores falls on all rows alike.
    const ours = new rdw.ForwardPass('bench-curvature');
    const tract = new rdw.ForwardPass('bench-curvature', true);
    res.ours_engine = ours.engine;
    const rows = {
      ours: { call: (k) => ours.run(at(k))[0] },
      tract: { call: (k) => tract.run(at(k))[0] },
      // What any call into the module costs, without a forward pass: the `engine` getter.
      empty: { call: (k) => ours.engine.length + k },
      // Our call awaited: an `await` costs a microtask, which onnxruntime-web's
      // promise-returning `run` cannot avoid.
      ours_awaited: { call: async (k) => ours.run(at(k))[0], awaited: true },
    };
    let session;
    if (ort) {
      const m = await import('/ort/ort.wasm.min.mjs');
      m.env.wasm.numThreads = 1;
      m.env.wasm.wasmPaths = '/ort/';
      session = await m.InferenceSession.create(new Uint8Array(bytes), { executionProviders: ['wasm'] });
      res.ort_version = m.env.versions?.web ?? '';
      rows.ort = {
        call: async (k) => {
          const feeds = { obs_0: new m.Tensor('float32', at(k), [1, 64]) };
          return (await session.run(feeds, ['deterministic_continuous_actions'])).deterministic_continuous_actions.data[0];
        },
        awaited: true,
      };
    }
    for (const row of Object.values(rows)) {
      Object.assign(row, { actions: new Float32Array(n), blocks: [] });
      for (let k = 0; k < 3000; k++) if (row.awaited) await row.call(k % n); else row.call(k % n);
    }
    for (let b = 0; b < n; b += block) {
      for (const row of Object.values(rows)) {
        const { call, actions } = row;
        const t = performance.now();
        if (row.awaited) for (let k = b; k < b + block; k++) actions[k] = await call(k);
        else for (let k = b; k < b + block; k++) actions[k] = call(k);
        row.blocks.push((performance.now() - t) * 1000 / block);
      }
    }
    await session?.release();
    ours.free();
    tract.free();
    for (const [name, row] of Object.entries(rows)) {
      const s = [...row.blocks].sort((x, y) => x - y);
      const q = (f) => s[Math.min(s.length - 1, Math.floor(f * s.length))];
      res[name] = { median_us: q(0.5), p95_us: q(0.95), mean_us: s.reduce((a, v) => a + v, 0) / s.length, actions: row.actions };
    }
    // Same actions? The largest |a - b| over all observations, and whether all are finite.
    const diff = (a, b) => { let d = 0; for (let k = 0; k < n; k++) d = Math.max(d, Math.abs(a[k] - b[k])); return d; };
    const finite = (a) => a.every(Number.isFinite);
    res.finite = [res.ours, res.tract, res.ours_awaited, res.ort].every((x) => !x || finite(x.actions));
    res.diff_tract = diff(res.ours.actions, res.tract.actions);
    res.diff_awaited = diff(res.ours.actions, res.ours_awaited.actions);
    if (res.ort) {
      res.diff_ort = diff(res.ours.actions, res.ort.actions);
      res.diff_tract_ort = diff(res.tract.actions, res.ort.actions);
    }
    for (const k of ['ours', 'tract', 'ours_awaited', 'ort', 'empty']) if (res[k]) delete res[k].actions;
    return res;
  }, { bytes: [...model], n, block, scenario, ort: existsSync(ORT) });
} finally {
  await ctx.close();
  await server.close();
}
const load1 = load();

const f = (v) => v.toFixed(2).padStart(7);
const rm = r.room, ob = r.obstacles;
const roomName = rm.shape === 'rect' ? `${rm.width} x ${rm.depth} m rect` : `${rm.shape} (${JSON.stringify(rm)})`;
const obName = ob.random ? `${ob.random} random ${ob.size} m squares, re-placed every ${ob.replace_every} steps` : 'no random obstacles';
const lines = [
  `$ node tests/e2e/measure-decision.mjs ${process.argv.slice(2).join(' ')}`.trimEnd(),
  `${new Date().toISOString().slice(0, 16)}Z, load average ${load0} before, ${load1} after (2 cores)`,
  `browser: ${r.ua.match(/(Headless)?Chrome\/[\d.]+/)?.[0] ?? r.ua}, one page of the built page's origin without the playground`,
  `model: models/rl-curvature.onnx; ${n} observations (60 rays, 64 values) along a walk (the default scenario's path, controller and seed) in: room ${roomName}, ${obName}${(ob.fixed?.length ? `, ${ob.fixed.length} fixed` : '')}`,
  `performance.now() resolution: ${r.tick_us.toFixed(1)} us (cross-origin isolated: ${r.isolated}); so each call's time is a block of ${block} calls / ${block}, identically on every row`,
  '',
  `per call from JavaScript, batch 1, warm (3000 calls first), rows taking turns per block:  median   p95    mean  (us per call)`,
  `  ours, ForwardPass.run (${r.ours_engine}, as rl: runs it):          ${f(r.ours.median_us)} ${f(r.ours.p95_us)} ${f(r.ours.mean_us)}`,
  `  ours, await ForwardPass.run:                         ${f(r.ours_awaited.median_us)} ${f(r.ours_awaited.p95_us)} ${f(r.ours_awaited.mean_us)}`,
  `  tract, ForwardPass.run (tract):                      ${f(r.tract.median_us)} ${f(r.tract.p95_us)} ${f(r.tract.mean_us)}`,
  `  a call into the module alone (ForwardPass.engine):   ${f(r.empty.median_us)} ${f(r.empty.p95_us)} ${f(r.empty.mean_us)}`,
  r.ort
    ? `  onnxruntime-web ${r.ort_version}, await session.run (wasm, 1 thread): ${f(r.ort.median_us)} ${f(r.ort.p95_us)} ${f(r.ort.mean_us)}`
    : '  onnxruntime-web: not installed (npm install --no-save onnxruntime-web@1.31.1 in tests/e2e)',
];
if (r.ort) {
  lines.push(`  onnxruntime-web / ours (median): ${(r.ort.median_us / r.ours.median_us).toFixed(2)}x (goal >= 3x); / ours awaited ${(r.ort.median_us / r.ours_awaited.median_us).toFixed(2)}x; / tract ${(r.ort.median_us / r.tract.median_us).toFixed(2)}x`);
  lines.push(`  same actions: max |ours - onnxruntime-web| ${r.diff_ort.toExponential(2)}, |tract - onnxruntime-web| ${r.diff_tract_ort.toExponential(2)}, |ours - tract| ${r.diff_tract.toExponential(2)} over ${n} observations`);
} else {
  lines.push(`  same actions: max |ours - tract| ${r.diff_tract.toExponential(2)} over ${n} observations`);
}
lines.push(`  all actions finite: ${r.finite}; ours awaited = ours: ${r.diff_awaited === 0}`);
lines.push('');
lines.push('timed as one loop inside wasm (timeDecisionParts / timeDecision, Date.now() around the loop, mean):');
lines.push(`  observe (60 rays):                ${f(r.loop.observe_us)} us (goal: whole decision <= 15 us)`);
lines.push(`  forward pass, ours (${r.engine}):        ${f(r.loop.forward_us)} us`);
lines.push(`  forward pass, tract:              ${f(r.loop.tract_us)} us`);
lines.push(`  whole decision, ours (${r.engine}):      ${f(r.loop.decision_us)} us`);
lines.push(`  whole decision, tract:            ${f(r.loop.decision_tract_us)} us`);
if (errors.length) lines.push(`page errors: ${errors.join('; ')}`);
const text = lines.join('\n') + '\n';
process.stdout.write(text);
if (out) {
  writeFileSync(`${out}.tmp`, text);
  renameSync(`${out}.tmp`, out);
  console.log(`written: ${out}`);
}
// The two engines must agree: a forward pass that differs is not the same model.
const TOL = 1e-5;
const apart = [r.diff_tract, r.diff_ort ?? 0].some((d) => !(d <= TOL));
if (apart) console.error(`error: actions differ by more than ${TOL} between engines`);
if (errors.length || !r.finite || apart) process.exitCode = 1;
