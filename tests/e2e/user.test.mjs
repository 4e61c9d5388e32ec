// End-to-end tests of "your controller": JavaScript typed into the page runs in a worker;
// an endless loop, a syntax error, an exception and a NaN are each reported (with the line and
// column where the code has them) while the page keeps walking; gains out of range are clamped
// and counted; the S2C template agrees with the built-in S2C; code from a link runs only
// after a click; "rank for my room" ranks it as a row of its own.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { serve, browser, open, shot, stats, scenario, walksOn, rdwBin } from './harness.mjs';

const RDW = rdwBin();

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

const user = (page) => page.evaluate(() => window.rdwPage.userController());
/** Types `code` into the editor and presses run; resolves when it runs or stopped. */
async function run(page, code) {
  await page.fill('#js-code', code);
  await page.click('#js-run');
  await page.waitForFunction(() => { const u = window.rdwPage.userController(); return u.failed || (u.running && u.stats && u.stats.steps > 0); }, null, { timeout: 20000 });
  return user(page);
}
/** Waits until "your controller" stopped; resolves to its reason. */
async function stopped(page) {
  await page.waitForFunction(() => window.rdwPage.userController().failed, null, { timeout: 20000 });
  return (await user(page)).failed;
}

test('an endless loop, a syntax error, an exception and a NaN are each reported while the page walks on', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  // A working controller first: its lane walks.
  let u = await run(page, 'function curvatureGain(ctx) {\n  return 0.05;\n}\n');
  assert.equal(u.failed, null);
  await page.waitForFunction(() => window.rdwPage.userController().stats.steps > 200);
  await shot(page, '24-your-controller');
  // An endless loop: the page stops the worker.
  let t = performance.now();
  u = await run(page, 'function curvatureGain(ctx) {\n  while (true) {}\n}\n');
  const loop = await stopped(page);
  assert.match(loop, /no answer in \d+ ms.*endless loop/);
  assert.ok(performance.now() - t < 10000);
  let s = (await stats(page))[0].steps;
  await walksOn(page, s + 100);
  // The page answers: a click still pauses it.
  t = performance.now();
  await page.click('#play');
  assert.ok(performance.now() - t < 1000, 'the page stays responsive');
  assert.equal(await page.evaluate(() => window.rdwPage.playing), false);
  await page.click('#play');
  // A syntax error, with its line and column.
  await run(page, 'function curvatureGain(ctx) {\n  return 0.1 +;\n}\n');
  assert.match(await stopped(page), /SyntaxError.*\(line 2, column \d+\)/);
  assert.match(await page.textContent('#js-status'), /stopped: .*SyntaxError/);
  // An exception at run time, with its line and column.
  await run(page, 'function curvatureGain(ctx) {\n  return ctx.nothing.x;\n}\n');
  assert.match(await stopped(page), /curvatureGain: TypeError: .*\(line 2, column 22\)/);
  // A NaN gain.
  await run(page, '// NaN\nfunction translationGain(ctx) {\n  return NaN;\n}\n');
  assert.match(await stopped(page), /translationGain returned NaN, not a finite number \(line 2\)/);
  // A slow call: over the 20 ms limit.
  await run(page, 'function curvatureGain(ctx) {\n  const t = performance.now();\n  while (performance.now() - t < 40) {}\n  return 0;\n}\n');
  assert.match(await stopped(page), /curvatureGain took \d+ ms, more than the limit of 20 ms/);
  s = (await stats(page))[0].steps;
  await walksOn(page, s + 100);
  const messages = await page.evaluate(() => window.rdwPage.messages());
  assert.ok(messages.some((m) => m.startsWith('your controller:')), messages.join('\n'));
  assert.deepEqual(errors, []);
  await page.close();
});

test('gains out of range are clamped and counted', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await run(page, 'function translationGain(ctx) { return 2; }\nfunction curvatureGain(ctx) { return ctx.step % 2 ? 1 / 7.5 : -1; }\n');
  await page.waitForFunction(() => window.rdwPage.userController().stats.steps > 100);
  const u = await user(page);
  assert.equal(u.failed, null);
  const n = u.stats.steps;
  // Every translation gain is clamped; half the curvature gains (1/7.5 is allowed).
  assert.ok(u.stats.clamped[0] >= n - 1, JSON.stringify(u.stats));
  assert.ok(Math.abs(u.stats.clamped[1] - u.stats.clamped[0] / 2) <= 2, JSON.stringify(u.stats));
  assert.match(await page.textContent('#js-status'), /clamped g_T \d+, g_C \d+/);
  assert.deepEqual(errors, []);
  await page.close();
});

// S2C's walks in f64 (JS) and f32 (Rust) stay close: the same seed is compared. APF's part
// after a while (its turn flips side at the gradient, so rounding picks another side), so its
// JS walk is compared with the mean of the Rust walks of seeds 1 to 6 (their SD: 1.1 %).
for (const [name, template, flags, seeds] of [
  ['S2C', '0', ['--translation', 'none', '--reset', 't2f', '--curvature', 's2c'], [1]],
  ['APF', '1', ['--controller', 'thomas-apf'], [1, 2, 3, 4, 5, 6]],
]) {
  test(`the ${name} template in JavaScript agrees with the built-in ${name} within 2 % over 100 km`, async () => {
    const errors = [];
    const page = await open(ctx, server.url, errors);
    await page.selectOption('#js-template', template);
    const code = await page.inputValue('#js-code');
    assert.match(code, name === 'S2C' ? /Steer-to-centre/ : /potential field/);
    const KM = 100;
    const js = await page.evaluate(([c, km]) => window.rdwPage.benchUserCode(c, km), [code, KM]);
    const runs = seeds.map((seed) => JSON.parse(execFileSync(RDW, ['eval', ...flags, '--distance', String(KM), '--seed', String(seed), '--json'], { encoding: 'utf8' })).resets);
    const rust = { resets: runs.reduce((a, b) => a + b, 0) / runs.length };
    const rel = Math.abs(js.summary.resets - rust.resets) / rust.resets;
    console.log(`${name} ${KM} km: JS ${js.summary.resets} resets in ${js.seconds.toFixed(2)} s, Rust ${rust.resets.toFixed(1)} (seeds ${seeds.join(', ')}: ${runs.join(', ')}), ${(100 * rel).toFixed(2)} % apart`);
    assert.ok(rust.resets > 100);
    assert.ok(rel < 0.02, `JS ${js.summary.resets} vs Rust ${rust.resets} resets`);
    assert.deepEqual(errors, []);
    await page.close();
  });
}

test('race: the S2C template in JavaScript races the Rust S2C step for step, as a counter and plot line of the race', async () => {
  const errors = [];
  let page = await open(ctx, server.url, errors);
  // Lane 1 the Rust S2C as the template's comparison (no translation gain, T2F), lane 2 S2C
  // with ACTG; the link opens the race.
  const s = await scenario(page);
  s.controller = { translation: 'none', reset: 't2f', curvature: 's2c' };
  const race = [s.controller, { translation: 'actg', reset: 't2f', curvature: 's2c' }];
  await page.close();
  page = await open(ctx, `${server.url}#s=${encodeURIComponent(JSON.stringify(s))}&race=${encodeURIComponent(JSON.stringify(race))}`, errors);
  assert.equal(await page.evaluate(() => window.rdwPage.race), true);
  // Paused, so the race is compared at one step exactly (the JS walk is f64 and parts from
  // the f32 one after a while; at a fixed step both are deterministic).
  await page.click('#play');
  assert.equal(await page.evaluate(() => window.rdwPage.playing), false);
  await page.selectOption('#js-template', '0');
  await page.click('#js-run');
  await page.waitForFunction(() => window.rdwPage.userController().running, null, { timeout: 20000 });
  await page.waitForSelector('#counter-user');
  // Every lane started again with your controller's; the lanes walk, and paused, it catches up.
  const N = 20000;
  await page.evaluate((n) => window.rdwPage.step(n), N);
  await page.waitForFunction((n) => window.rdwPage.userController().stats.steps === n, N, { timeout: 30000 });
  await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
  const at = () => page.evaluate(() => [...document.querySelectorAll('#counters .counter')].map((d) => [d.id, Number(d.dataset.steps), Number(d.dataset.resets)]));
  const c = await at();
  console.log(`race at ${c[0][1]} steps: ${c.map(([id, n, r]) => `${id} ${r} resets`).join(', ')}`);
  assert.deepEqual(c.map((x) => x[0]), ['counter-0', 'counter-1', 'counter-user']);
  assert.deepEqual(c.map((x) => x[1]), [N, N, N], 'every lane, yours too, at the same step');
  const [rust, js] = [c[0][2], c[2][2]];
  assert.ok(rust > 50, `${rust} resets`);
  assert.ok(Math.abs(js - rust) <= Math.max(5, 0.1 * rust), `JS S2C ${js} resets against the Rust S2C's ${rust}`);
  assert.match(await page.textContent('#counter-user'), /your controller \(JavaScript\)/);
  assert.match(await page.innerHTML('#beyond-curvature'), /rgb\(120, ?60, ?200\)/);
  await shot(page, '29-race-your-controller');
  // An endless loop does not stop the race: the lanes walk on once it is stopped.
  await page.click('#play');
  await run(page, 'function curvatureGain(ctx) {\n  if (ctx.step > 200) { for (;;) {} }\n  return 0;\n}\n');
  assert.match(await stopped(page), /no answer/);
  const before = (await stats(page))[0].steps;
  await walksOn(page, before + 500);
  assert.deepEqual(errors, []);
  await page.close();
});

test('code from a link is shown and runs only after a click', async () => {
  const errors = [];
  const code = 'function curvatureGain(ctx) {\n  return -0.04; // from a link\n}\n';
  const b64 = Buffer.from(code, 'utf8').toString('base64');
  const page = await open(ctx, `${server.url}#js=${encodeURIComponent(b64)}`, errors);
  assert.equal(await page.inputValue('#js-code'), code);
  assert.match(await page.textContent('#js-status'), /code from the link/);
  await page.waitForTimeout(500);
  assert.equal((await user(page)).running, false, 'not run before the click');
  await page.click('#js-run');
  await page.waitForFunction(() => window.rdwPage.userController().running);
  // Kept in the browser and in the link.
  assert.equal(await page.evaluate(() => localStorage.getItem('rdw.userCode')), code);
  assert.ok((await page.evaluate(() => location.hash)).includes('js='));
  assert.deepEqual(errors, []);
  await page.close();
});

test('the code editor (CodeMirror 6) loads only when first opened and marks the error line', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  const loaded = () => page.evaluate(() => performance.getEntriesByType('resource').some((r) => r.name.endsWith('/code-editor.js')));
  assert.equal(await loaded(), false, 'not part of the first paint');
  await page.click('#js-editor');
  await page.waitForSelector('#js-editor-view .cm-content');
  assert.equal(await loaded(), true);
  assert.equal(await page.isHidden('#js-code'), true);
  await page.click('#js-editor-view .cm-content');
  await page.keyboard.press('Control+A');
  await page.keyboard.press('Delete');
  const code = 'function curvatureGain(ctx) {\n  return 0.1 +;\n}\n';
  await page.keyboard.insertText(code);
  assert.equal(await page.inputValue('#js-code'), code, 'the text box follows the editor');
  await page.click('#js-run');
  assert.match(await stopped(page), /SyntaxError.*\(line 2, column \d+\)/);
  await page.waitForSelector('#js-editor-view .cm-lintRange-error');
  await shot(page, '25-code-editor');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the benchmark runs "your controller" too, in its own worker, as its own row', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.selectOption('#js-template', '0');
  assert.equal((await run(page, await page.inputValue('#js-code'))).failed, null);
  await page.fill('#bench-km', '2');
  await page.click('#bench');
  await page.waitForFunction(() => window.rdwPage.lastBench && window.rdwPage.lastUserBench, null, { timeout: 60000 });
  const u = await page.evaluate(() => window.rdwPage.lastUserBench);
  assert.equal(u.error, null);
  assert.ok(u.summary.physical_m >= 2000 && u.summary.resets > 10, JSON.stringify(u));
  const rows = await page.$$eval('#bench-table tbody tr', (trs) => trs.map((r) => r.cells[0].textContent));
  assert.ok(rows.includes('your controller (JS)'), rows.join(' | '));
  assert.deepEqual(errors, []);
  await page.close();
});

test('"rank for my room" ranks your controller as a row of its own, on the same runs as every other row', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  // (NONE, 2TO1-PAPER, NONE) in JavaScript, the 180-degree turn: the suite's row `none` is
  // (NONE, 2TO1, NONE), whose storm-free 2:1 (rdw-2027.3) turns otherwise only where the line
  // back is short, and f64 here against f32 there lets the walks part after a while; so the
  // reset counts agree within 5 % (2470 against 2388 measured), not exactly.
  const code = 'function resetHeading(ctx) {\n  return ctx.phys.heading + Math.PI;\n}\n';
  assert.equal((await run(page, code)).failed, null);
  const r = await page.evaluate(() => window.rdwPage.rankForRoom({ rows: ['none', 'your-controller'], paths: ['random'] }));
  const of = (name) => r.runs.filter((x) => x.controller === name);
  const [mine, none] = [of('your-controller'), of('none')];
  assert.equal(mine.length, 15);
  assert.equal(none.length, 15);
  for (const m of mine) {
    const n = none.find((x) => x.replicate === m.replicate && x.cell === m.cell);
    assert.ok(n, `${m.replicate} walked by both`);
    assert.equal(m.seed, n.seed);
  }
  const sum = (runs) => runs.reduce((s, x) => s + x.metrics.resets, 0);
  console.log(`rank for my room, your controller (2:1 in JS): ${sum(mine)} resets over 15 runs, the row none ${sum(none)}`);
  assert.ok(sum(none) > 100 && Math.abs(sum(mine) - sum(none)) <= 0.05 * sum(none), `${sum(mine)} vs ${sum(none)}`);
  assert.ok(r.overall.some((o) => o.controller === 'your-controller' && o.group === 'user'));
  const names = await page.$$eval('#board-overall tbody tr', (trs) => trs.map((t) => t.textContent));
  assert.ok(names.some((t) => t.includes('your-controller')), names.join(' | '));
  await shot(page, '28-rank-your-controller');
  // An endless loop in your controller stops the ranking with the reason; the page walks on.
  // Paused, the lane on screen starts but walks no step, so only the rank's runs reach it.
  await page.click('#play');
  assert.equal(await page.evaluate(() => window.rdwPage.playing), false);
  await page.fill('#js-code', 'function curvatureGain(ctx) {\n  if (ctx.step > 500) { for (;;) {} }\n  return 0;\n}\n');
  await page.click('#js-run');
  await page.waitForFunction(() => window.rdwPage.userController().running);
  const err = await page.evaluate(() => window.rdwPage.rankForRoom({ rows: ['your-controller'], paths: ['random'] }).then(() => null, (e) => String(e.message || e)));
  assert.match(err, /your-controller: .*no answer/);
  await page.click('#play');
  const before = (await stats(page))[0].steps;
  await walksOn(page, before + 50);
  assert.deepEqual(errors, []);
  await page.close();
});
