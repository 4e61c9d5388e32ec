// End-to-end: "train for this room". A short PPO run in the page's training worker: the curve
// moves while the walk goes on, cancel, reload, resume from IndexedDB, finish; the policy is a
// model in the menus at once (raced, benchmarked and ranked against the heuristic), kept for the next
// visit, and its downloaded ONNX file runs natively in `rdw eval --curvature rl:FILE`, whose
// walks on the card's seed give the card's heuristic and RL figures exactly.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { serve, browser, open, shot, stats, walksOn, rdwBin } from './harness.mjs';

const RDW = rdwBin();

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

// A run of seconds: small networks and buffers, one checkpoint per update.
const SETTINGS = { seed: 3, envs: 2, episode_steps: 1000, buffer_size: 4096, batch_size: 1024, epochs: 3, hidden: 64, checkpoint_every: 1, eval_steps: 3000 };
// More steps than the test waits for: it pauses, and after the resume finishes early ("finish now").
const STEPS = 4000000;
const training = (page) => page.evaluate(() => window.rdwPage.training());

async function wired(page) {
  await page.waitForSelector('#train-fields input', { state: 'attached', timeout: 20000 });
}

test('a policy trained in the page: curve, cancel, reload, resume from IndexedDB, finish, race, rdw eval', { timeout: 120000 }, async (t) => {
  const errors = [];
  let page = await open(ctx, server.url, errors);
  await wired(page);
  // The settings open with the paper's values, from the trainer itself.
  await page.click('#train-settings summary');
  await page.waitForFunction(() => document.getElementById('train-seed').value !== '', null, { timeout: 30000 });
  assert.equal(await page.inputValue('#train-buffer_size'), '20480');
  assert.equal(await page.inputValue('#train-steps'), '16000000');
  // A field out of range is refused with its name, before any training.
  await page.fill('#train-hidden', '100000');
  await page.click('#train-start');
  await page.waitForFunction(() => window.rdwPage.messages().some((m) => /hidden must be at most/.test(m)), null, { timeout: 30000 });
  assert.equal((await training(page)).model, null);
  for (const [k, v] of Object.entries(SETTINGS)) await page.fill(`#train-${k}`, String(v));
  await page.fill('#train-steps', String(STEPS));
  await page.click('#train-start');
  await page.waitForFunction(() => window.rdwPage.training().updates >= 3, null, { timeout: 40000 });
  const a = await training(page);
  assert.ok(a.running && a.error === null, JSON.stringify(a));
  // The curve moves: rows with growing steps and finite reward and resets per 100 m.
  assert.ok(a.rows[2].steps > a.rows[1].steps && a.rows[1].steps > a.rows[0].steps, JSON.stringify(a.rows));
  for (const r of a.rows) assert.ok(Number.isFinite(r.episode_reward) && Number.isFinite(r.resets_per_100m) && r.steps_per_s > 0);
  // The walk goes on meanwhile.
  const w0 = (await stats(page))[0].steps;
  await walksOn(page, w0 + 50);
  // Pause: the checkpoint goes to IndexedDB and the curve stops; then cancel.
  await page.click('#train-pause');
  await page.waitForFunction(() => { const t = window.rdwPage.training(); return t.held && t.checkpointSteps === t.steps; }, null, { timeout: 20000 });
  const p = await training(page);
  await new Promise((ok) => setTimeout(ok, 700));
  assert.equal((await training(page)).updates, p.updates, 'no update while paused');
  await page.click('#train-cancel');
  await page.waitForFunction(() => window.rdwPage.training().saved !== null, null, { timeout: 10000 });
  const kept = (await training(page)).saved;
  assert.ok(kept.steps > 0 && kept.steps < STEPS, JSON.stringify(kept));
  await shot(page, '40-train-cancelled');

  // Reload: the saved run is offered, and resumes where its checkpoint was.
  await page.reload();
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 30000 });
  await wired(page);
  await page.waitForFunction(() => window.rdwPage.training().saved !== null, null, { timeout: 10000 });
  assert.equal(await page.isVisible('#train-resume'), true);
  await page.click('#train-resume');
  await page.waitForFunction(() => window.rdwPage.training().running, null, { timeout: 30000 });
  const b = await training(page);
  assert.ok(b.steps >= kept.steps, `resumed at ${b.steps}, saved ${kept.steps}`);
  // The curve came back from the checkpoint, and grows on.
  assert.ok(b.updates >= p.updates, `${b.updates} rows after the resume, ${p.updates} before`);
  await page.waitForFunction((n) => window.rdwPage.training().updates >= n + 2, b.updates, { timeout: 20000 });
  await page.click('#train-finish');
  // Finish: export, evaluation, the model in the menus.
  await page.waitForFunction(() => window.rdwPage.training().model !== null || window.rdwPage.training().error !== null, null, { timeout: 60000 });
  const done = await training(page);
  assert.equal(done.error, null);
  const card = JSON.parse(done.model.card);
  assert.equal(card.component, 'curvature');
  assert.ok(card.steps > kept.steps && card.steps < STEPS, `card steps ${card.steps}`);
  assert.equal(card.hyperparameters.steps, STEPS);
  assert.equal(card.hyperparameters.hidden, 64);
  assert.ok(card.evaluation.rl.resets > 0 && card.evaluation.heuristic.resets > 0);
  const name = `rl:${done.model.name}`;
  assert.ok((await page.evaluate(() => window.rdwPage.models())).some(([n]) => `rl:${n}` === name));
  const opts = await page.$$eval('#part-curvature option', (os) => os.map((o) => o.value));
  assert.ok(opts.includes(name), opts.join(' '));

  // Race it against the heuristic and benchmark both.
  await page.selectOption('#part-curvature', name);
  await page.check('#race');
  await page.waitForSelector('#race-lane-1');
  const h = await page.evaluate(() => [...document.querySelectorAll('#race-lane-1 option')].findIndex((o) => o.textContent.startsWith('heuristic')));
  assert.ok(h >= 0, 'the heuristic in the race lane menu');
  await page.selectOption('#race-lane-1', String(h));
  await page.waitForSelector('#counter-1');
  await page.waitForFunction(() => window.rdwPage.controllers()[1]?.curvature === 's2c');
  const c = await page.evaluate(() => window.rdwPage.controllers());
  assert.equal(c[0].curvature, name);
  assert.equal(c[1].curvature, 's2c');
  const s0 = await stats(page);
  await walksOn(page, s0[0].steps + 300, 0);
  await walksOn(page, s0[1].steps + 300, 1);
  for (const s of await stats(page)) assert.equal(s.error, null);
  await page.evaluate(() => window.rdwPage.clearBench());
  await page.fill('#bench-km', '1');
  await page.click('#bench');
  await page.waitForFunction(() => window.rdwPage.lastBench !== null, null, { timeout: 30000 });
  const bench = await page.evaluate(() => window.rdwPage.lastBench);
  assert.equal(bench.results.length, 2);
  for (const r of bench.results) assert.ok(r.summary.resets >= 0 && !r.error, JSON.stringify(r));
  assert.ok(bench.results.some((r) => r.label.toLowerCase().includes(done.model.name)), bench.results.map((r) => r.label).join(', '));
  // "Rank for my room" ranks it as a row of its own, beside the heuristic.
  const ranked = await page.evaluate((n) => window.rdwPage.rankForRoom({ rows: [n, 'heuristic'], paths: ['random'] }), done.model.name);
  assert.ok(ranked.overall.some((o) => o.controller === done.model.name), JSON.stringify(ranked.overall.map((o) => o.controller)));
  assert.ok(ranked.runs.filter((r) => r.controller === done.model.name).length === 15);
  await shot(page, '41-train-raced');

  // Downloads: the ONNX file loads natively; the card's heuristic walk is the CLI's.
  const d = mkdtempSync(join(tmpdir(), 'rdw-train-e2e-'));
  const [onnx] = await Promise.all([page.waitForEvent('download'), page.click('#train-onnx')]);
  const file = join(d, 'trained.onnx');
  await onnx.saveAs(file);
  const [cardDl] = await Promise.all([page.waitForEvent('download'), page.click('#train-card')]);
  await cardDl.saveAs(join(d, 'trained.json'));
  assert.deepEqual(JSON.parse(readFileSync(join(d, 'trained.json'), 'utf8')), card);
  const ev = card.evaluation;
  const flags = ['--steps', String(ev.steps), '--seed', String(ev.seed), '--json'];
  const rl = JSON.parse(execFileSync(RDW, ['eval', '--curvature', `rl:${file}`, ...flags], { encoding: 'utf8' }));
  assert.ok(rl.resets > 0, JSON.stringify(rl));
  const heur = JSON.parse(execFileSync(RDW, ['eval', ...flags], { encoding: 'utf8' }));
  assert.equal(heur.resets, ev.heuristic.resets, 'the heuristic walk on the card is the CLI\'s');
  t.diagnostic(`${ev.km} km, seed ${ev.seed}: rl native ${rl.resets} resets, page ${ev.rl.resets}; heuristic ${heur.resets} both`);
  // Our exports run in rdw_policy::mlp, the same bits in wasm32 and natively: the same walk.
  assert.equal(rl.resets, ev.rl.resets, `native ${rl.resets}, page ${ev.rl.resets}`);

  // A reload keeps the model in the menus.
  await page.reload();
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 30000 });
  await page.waitForFunction((n) => window.rdwPage.training().kept.includes(n), done.model.name, { timeout: 20000 });
  assert.ok((await page.$$eval('#part-curvature option', (os) => os.map((o) => o.value))).includes(name));
  assert.deepEqual(errors, []);
  await page.close();
});
