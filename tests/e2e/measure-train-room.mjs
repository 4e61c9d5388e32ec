// A policy trained in the page for the paper's room with 3 random obstacles within a budget,
// then evaluated natively over 100 km against the heuristic on the same seeds:
//   cargo xtask web && node tests/e2e/measure-train-room.mjs [--minutes 10] [--steps 4000000] [--seeds 3] [--out DIR] [--overwrite]
// The page trains with the paper's settings (the settings left empty) and `--steps` as the
// run's length (its schedules run over it), stopping at `--minutes` of training; the walk on
// screen is paused meanwhile. The ONNX file and card are saved to DIR (refused up front if
// either is there, unless --overwrite; each written to a temporary file and renamed); then `rdw eval
// --obstacles 3 --steps 1000000 --seed S` with `--curvature rl:FILE`, with the heuristic and
// with the committed `models/rl-curvature-obs3.onnx` (16 M steps natively), seeds 1..N.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, renameSync, writeFileSync } from 'node:fs';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve, browser, open, rdwBin } from './harness.mjs';

const arg = (k, d) => (process.argv.includes(k) ? process.argv[process.argv.indexOf(k) + 1] : d);
const MINUTES = Number(arg('--minutes', 10)), STEPS = Number(arg('--steps', 4000000)), SEEDS = Number(arg('--seeds', 3));
const OUT = resolve(arg('--out', '/tmp/rdw-train-room'));
const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const RDW = rdwBin();
const ONNX = join(OUT, 'trained.onnx'), CARD = join(OUT, 'trained.json');
for (const f of [ONNX, CARD]) {
  if (existsSync(f) && !process.argv.includes('--overwrite')) {
    console.error(`error: --out: ${f} exists (--overwrite replaces it)`);
    process.exit(2);
  }
}
mkdirSync(OUT, { recursive: true });

const server = await serve();
const ctx = await browser();
let card, t0;
try {
  const errors = [];
  let page = await open(ctx, server.url, errors);
  const s = await page.evaluate(() => window.rdwPage.scenario());
  s.obstacles.random = 3;
  await page.close();
  page = await open(ctx, `${server.url}#${new URLSearchParams({ s: JSON.stringify(s) })}`, errors);
  const got = await page.evaluate(() => window.rdwPage.scenario());
  if (got.obstacles.random !== 3 || got.room.width !== 15) throw new Error(`scenario ${JSON.stringify(got.room)} ${JSON.stringify(got.obstacles)}`);
  if (await page.evaluate(() => window.rdwPage.playing)) await page.click('#play');
  await page.waitForSelector('#train-fields input', { state: 'attached', timeout: 20000 });
  await page.fill('#train-steps', String(STEPS));
  await page.fill('#train-minutes', String(MINUTES));
  t0 = Date.now();
  await page.click('#train-start');
  for (;;) {
    const t = await page.evaluate(() => window.rdwPage.training());
    if (t.error) throw new Error(t.error);
    if (t.model) { card = JSON.parse(t.model.card); break; }
    const r = t.rows[t.rows.length - 1];
    console.error(`${((Date.now() - t0) / 1000).toFixed(0)} s: ${t.steps} steps, update ${t.updates}${r ? `, ${Math.round(r.steps_per_s)} steps/s, reward ${r.episode_reward.toFixed(1)}, resets/100 m ${r.resets_per_100m.toFixed(3)}` : ''}${t.finishing ? ', exporting and evaluating' : ''}`);
    if (Date.now() - t0 > (MINUTES + 10) * 60000) throw new Error('no model after the budget and 10 minutes');
    await new Promise((ok) => setTimeout(ok, 15000));
  }
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#train-onnx')]);
  await dl.saveAs(`${ONNX}.tmp`);
  renameSync(`${ONNX}.tmp`, ONNX);
  writeFileSync(`${CARD}.tmp`, JSON.stringify(card, null, 2));
  renameSync(`${CARD}.tmp`, CARD);
  if (errors.length) console.error(errors.join('\n'));
} finally {
  await ctx.close();
  await server.close();
}

console.log(`trained in the page: ${card.steps} steps, ${card.updates} updates, ${card.wall_time_s.toFixed(0)} s of training (${(card.steps / card.wall_time_s).toFixed(0)} steps/s), ${((Date.now() - t0) / 1000).toFixed(0)} s to the model with the card's evaluation`);
console.log(`card (in the worker, ${card.evaluation.km.toFixed(1)} km, seed ${card.evaluation.seed}): rl ${card.evaluation.rl.resets}, heuristic ${card.evaluation.heuristic.resets}, ${card.evaluation.rl_resets_vs_heuristic.toFixed(3)}x`);
const evalResets = (flags) => JSON.parse(execFileSync(RDW, ['eval', '--obstacles', '3', '--steps', '1000000', ...flags, '--json'], { encoding: 'utf8', cwd: ROOT })).resets;
const sum = { page: 0, heuristic: 0, obs3: 0 };
for (let seed = 1; seed <= SEEDS; seed++) {
  const f = ['--seed', String(seed)];
  const r = { page: evalResets(['--curvature', `rl:${ONNX}`, ...f]), heuristic: evalResets(f), obs3: evalResets(['--curvature', 'rl:models/rl-curvature-obs3.onnx', ...f]) };
  for (const k of Object.keys(sum)) sum[k] += r[k];
  console.log(`seed ${seed}, 100 km (1,000,000 steps), 3 random obstacles: trained in the page ${r.page}, heuristic ${r.heuristic}, rl-curvature-obs3 ${r.obs3} resets`);
}
console.log(`over ${SEEDS} seeds: trained in the page ${(sum.page / sum.heuristic).toFixed(3)}x the heuristic's resets (goal <= 0.90), rl-curvature-obs3 ${(sum.obs3 / sum.heuristic).toFixed(3)}x`);
