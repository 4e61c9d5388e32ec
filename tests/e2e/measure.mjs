// Measures the targets in headless chromium and prints them:
// fps at 100 steps/frame with 10,000-point trails, 100 km of the heuristic (and of an RL
// curvature policy) in the benchmark worker, one RL decision in wasm, page weight (gzip),
// first drawing time. Usage: node tests/e2e/measure.mjs [--km 100] (after `cargo xtask web`).
import { readdir, readFile, stat } from 'node:fs/promises';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { serve, browser, sleep, WWW, FIXTURE_ONNX } from './harness.mjs';

const km = Number(process.argv[process.argv.indexOf('--km') + 1]) || 100;
const out = [];
const report = (k, v) => { out.push([k, v]); console.log(`${k}: ${v}`); };

async function files(dir) {
  const r = [];
  for (const e of await readdir(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    if (e.isDirectory()) r.push(...await files(p)); else r.push(p);
  }
  return r;
}
// "Train for this room" loads after the first frame, its wasm only in its worker: counted apart.
const training = (f) => /[\\/](pkg-train[\\/]|train(-worker|-store)?\.js$)/.test(f);
let raw = 0, gz = 0, trainRaw = 0, trainGz = 0;
for (const f of (await files(WWW)).filter((f) => /\.(js|wasm)$/.test(f))) {
  const b = await readFile(f);
  const z = gzipSync(b, { level: 9 }).length;
  if (training(f)) { trainRaw += b.length; trainGz += z; } else { raw += b.length; gz += z; }
}
report('page weight, all wasm + JS', `${(raw / 1e6).toFixed(2)} MB raw, ${(gz / 1e6).toFixed(2)} MB gzip (target <= 4 MB gzip)`);
report('the trainer (train.js after the first frame, its worker and wasm when a training starts)', `${(trainRaw / 1e6).toFixed(2)} MB raw, ${(trainGz / 1e6).toFixed(2)} MB gzip`);

const server = await serve();
const ctx = await browser();
async function page(url) {
  const p = await ctx.newPage();
  await p.goto(url);
  await p.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 60000 });
  return p;
}
{
  const times = [];
  for (let i = 0; i < 3; i++) {
    const p = await page(server.url);
    times.push(await p.evaluate(() => window.rdwPage.firstDrawMs));
    await p.close();
  }
  report('first drawing after navigation start', `${times.map((t) => t.toFixed(0)).join(', ')} ms (target <= 2000 ms)`);
}
for (const renderer of ['auto', '2d']) {
  const p = await page(`${server.url}?renderer=${renderer}`);
  const backend = await p.textContent('#backend');
  await p.evaluate(() => { const s = document.getElementById('speed'); s.value = '2'; s.dispatchEvent(new Event('input')); });
  await p.waitForFunction(() => window.rdwPage.stats()[0].steps > 10500, null, { timeout: 120000 });
  const r = await p.evaluate(() => new Promise((ok) => {
    let n = 0; const t = performance.now(); const s0 = window.rdwPage.stats()[0].steps;
    const f = () => { n++; if (performance.now() - t < 5000) requestAnimationFrame(f); else ok({ fps: (n * 1000) / (performance.now() - t), steps: window.rdwPage.stats()[0].steps - s0, speed: window.rdwPage.speed, work: window.rdwPage.workMs, trail: window.rdwPage.stats()[0].steps }); };
    requestAnimationFrame(f);
  }));
  report(`fps, ${backend}, ${r.speed} steps/frame, 10,000-point trails`, `${r.fps.toFixed(1)} fps shown (${(r.steps / 5).toFixed(0)} steps/s); main-thread work ${r.work.toFixed(2)} ms per frame, i.e. ${(1000 / r.work).toFixed(0)} frames/s of page work (target 60 fps)`);
  await p.close();
}
{
  const p = await page(server.url);
  await p.fill('#bench-km', String(km));
  await p.click('#bench');
  await p.waitForFunction(() => window.rdwPage.lastBench, null, { timeout: 600000 });
  const b = await p.evaluate(() => window.rdwPage.lastBench);
  report(`benchmark worker, ${km} km of (ACTG, T2F, S2C)`, `${b.seconds.toFixed(2)} s, ${b.results[0].summary.resets} resets (target <= 3 s for 100 km)`);
  // RL: a served model if there is one, else the test fixture (a 64-8-1 network).
  let models = await p.evaluate(() => window.rdwPage.models().filter(([, k]) => k === 1).map(([n]) => n));
  if (models.length === 0) {
    await p.setInputFiles('#onnx', FIXTURE_ONNX);
    await p.waitForSelector('#messages .ok');
    models = ['tiny-curvature.onnx'];
  }
  const m = models.includes('rl-curvature') ? 'rl-curvature' : models[0];
  // The first call warms tract and the wasm tiers up; the second is the figure.
  const us = await p.evaluate(async (m) => { const rdw = await import('./pkg/rdw_web.js'); rdw.timeDecision(m, 3000); return rdw.timeDecision(m, 20000); }, m);
  report(`one RL decision (60 rays + forward), ${m}`, `${us.toFixed(1)} us (target <= 50 us)`);
  await p.selectOption('#part-curvature', `rl:${m}`);
  await p.evaluate(() => window.rdwPage.clearBench());
  await p.click('#bench');
  await p.waitForFunction(() => window.rdwPage.lastBench, null, { timeout: 900000 });
  const r = await p.evaluate(() => window.rdwPage.lastBench);
  report(`benchmark worker, ${km} km of (ACTG, T2F, RL:${m})`, `${r.seconds.toFixed(2)} s, ${r.results[0].summary.resets} resets (target <= 60 s for 100 km)`);
  await p.close();
}
await ctx.close();
await server.close();
