// The trainer's throughput in the page's training worker (headless Chromium) against the
// native trainer on one thread, the same configuration in one run:
//   cargo xtask web && node tests/e2e/measure-train.mjs [--updates N] [--rounds R] [--obstacles K]
// The configuration is the paper's curvature settings (the worker's own `paperConfig`) in the
// paper's 15 x 15 m room with K random obstacles (default 3); both sides run N PPO updates
// (default 3) through `train::session::Session` and report each update's simulation steps
// per second; the two sides take turns R times (default 2), so a change in the machine's load
// falls on both. The native side is `cargo run --release -p train --example throughput` with
// RAYON_NUM_THREADS=1 (rayon's rollouts and candle's matrix products on one thread).
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readFileSync } from 'node:fs';
import { join, dirname, resolve } from 'node:path';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { serve, browser } from './harness.mjs';

const arg = (k, d) => (process.argv.includes(k) ? Number(process.argv[process.argv.indexOf(k) + 1]) : d);
const UPDATES = arg('--updates', 3), OBSTACLES = arg('--obstacles', 3), ROUNDS = arg('--rounds', 2);
const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2; };

const load = () => readFileSync('/proc/loadavg', 'utf8').split(' ')[0];
const server = await serve();
const ctx = await browser();
const web = [], native = [];
try {
  const page = await ctx.newPage();
  // A document of the page's origin without the playground (its frame loop would share the CPU).
  await page.goto(`${server.url}models/index.json`);
  const ask = (msg) => page.evaluate((m) => new Promise((ok, fail) => {
    const w = new Worker('/train-worker.js', { type: 'module' });
    w.onmessage = (e) => { w.terminate(); if (e.data.error) fail(new Error(e.data.error)); else ok(e.data); };
    w.onerror = (e) => { w.terminate(); fail(new Error(e.message || 'worker failed')); };
    w.postMessage(m);
  }), msg);
  const config = (await ask({ defaults: 'curvature' })).defaults;
  config.obstacles = OBSTACLES;
  const file = join(mkdtempSync(join(tmpdir(), 'rdw-throughput-')), 'config.json');
  writeFileSync(file, JSON.stringify(config));
  execFileSync('cargo', ['build', '--release', '-p', 'train', '--example', 'throughput'], { cwd: ROOT, stdio: ['ignore', 'ignore', 'inherit'] });
  const bin = join(process.env.CARGO_TARGET_DIR || join(ROOT, 'target'), 'release/examples/throughput');
  for (let round = 1; round <= ROUNDS; round++) {
    const l0 = load();
    web.push(...(await ask({ bench: { config, updates: UPDATES } })).bench);
    const l1 = load();
    const out = execFileSync(bin, [file, String(UPDATES)], { encoding: 'utf8', env: { ...process.env, RAYON_NUM_THREADS: '1' } });
    native.push(...out.trim().split('\n').map((l) => JSON.parse(l)));
    console.error(`round ${round}: load average ${l0} before the worker, ${l1} before native, ${load()} after`);
  }
  console.log(`configuration: curvature, the paper's settings (envs ${config.envs}, buffer ${config.buffer_size}, minibatch ${config.batch_size}, ${config.epochs} epochs, ${config.layers} x ${config.hidden}), 15 x 15 m, ${OBSTACLES} random obstacle(s), ${ROUNDS} rounds of ${UPDATES} updates each`);
} finally {
  await ctx.close();
  await server.close();
}

const show = (rows) => rows.map((r) => Math.round(r.steps_per_s)).join(', ');
const w = median(web.map((r) => r.steps_per_s)), n = median(native.map((r) => r.steps_per_s));
console.log(`worker (headless Chromium, wasm32): ${show(web)} steps/s per update, median ${Math.round(w)}`);
console.log(`native, one thread:                 ${show(native)} steps/s per update, median ${Math.round(n)}`);
console.log(`worker / native one thread: ${(w / n).toFixed(2)} (goal >= 0.5)`);
for (const [k, rows] of [['worker', web], ['native', native]]) {
  const r = rows[rows.length - 1];
  console.log(`${k} last update: rollout ${r.t_rollout.toFixed(2)} s (env ${r.t_env.toFixed(2)} s, act ${r.t_act.toFixed(2)} s), forward ${r.t_forward.toFixed(2)} s, backward ${r.t_backward.toFixed(2)} s, adam ${r.t_optimizer.toFixed(2)} s`);
}
