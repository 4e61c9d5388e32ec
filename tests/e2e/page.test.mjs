// End-to-end tests of the playground page in Debian's chromium.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { serve, browser, open, shot, stats, sleep, walksOn, FIXTURE_ONNX } from './harness.mjs';

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

test('the page loads with no console errors and walks', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  const a = (await stats(page))[0].steps;
  await walksOn(page, a);
  const backend = await page.textContent('#backend');
  assert.match(backend, /webgpu|webgl2|canvas2d/);
  await shot(page, `01-loaded-${backend}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('both views draw: their pixels change over time', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  for (const id of ['#phys', '#virt']) {
    const one = await page.locator(id).screenshot();
    await sleep(700);
    const two = await page.locator(id).screenshot();
    assert.ok(!one.equals(two), `${id} did not change`);
  }
  // The Canvas2D backend draws too.
  const p2 = await open(ctx, `${server.url}?renderer=2d`, errors);
  assert.equal(await p2.textContent('#backend'), 'canvas2d');
  const one = await p2.locator('#phys').screenshot();
  await sleep(700);
  assert.ok(!one.equals(await p2.locator('#phys').screenshot()), 'canvas2d view did not change');
  await shot(p2, '02-canvas2d');
  assert.deepEqual(errors, []);
  await page.close(); await p2.close();
});

test('a click adds an obstacle and the walk goes round it', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  // Pause, then click 4 m from the user toward the room centre's far side.
  await page.click('#play');
  const target = await page.evaluate(() => {
    const st = window.rdwPage;
    const [u] = st.pg.stats();
    const w = [u.pos[0] > 0 ? u.pos[0] - 4 : u.pos[0] + 4, u.pos[1] > 0 ? u.pos[1] - 3 : u.pos[1] + 3];
    const o = st.phys.toWorld(0, 0), k = st.phys.metresPerPixel();
    const c = document.getElementById('phys');
    const css = c.clientWidth / c.width;
    return { x: ((w[0] - o[0]) / k) * css, y: ((o[1] - w[1]) / k) * css, w };
  });
  await page.locator('#phys').click({ position: { x: target.x, y: target.y } });
  const fixed = await page.evaluate(() => window.rdwPage.scenario.obstacles.fixed);
  assert.equal(fixed.length, 1, 'one obstacle after the click');
  assert.ok(Math.abs(fixed[0].x - target.w[0]) < 0.1 && Math.abs(fixed[0].z - target.w[1]) < 0.1, JSON.stringify(fixed));
  const r = await page.evaluate(() => {
    const st = window.rdwPage;
    const o = st.scenario.obstacles.fixed[0];
    let inside = 0, near = Infinity;
    for (let i = 0; i < 20000; i++) {
      st.pg.step(1);
      const [u] = st.pg.stats();
      const dx = Math.abs(u.pos[0] - o.x) - o.size / 2, dz = Math.abs(u.pos[1] - o.z) - o.size / 2;
      if (dx <= 0 && dz <= 0) inside++;
      near = Math.min(near, Math.hypot(Math.max(dx, 0), Math.max(dz, 0)));
    }
    return { inside, near, steps: st.pg.stats()[0].steps };
  });
  assert.equal(r.inside, 0, 'the user never enters the obstacle');
  assert.ok(r.near < 1.0, `the walk passes by the obstacle (closest ${r.near.toFixed(2)} m)`);
  assert.ok(r.steps >= 20000);
  await page.click('#play');
  await sleep(300);
  await shot(page, '03-obstacle');
  // Right-click removes it.
  await page.locator('#phys').click({ position: { x: target.x, y: target.y }, button: 'right' });
  assert.equal((await page.evaluate(() => window.rdwPage.scenario.obstacles.fixed)).length, 0);
  assert.deepEqual(errors, []);
  await page.close();
});

test('switching to an RL controller changes the label and keeps walking', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.setInputFiles('#onnx', FIXTURE_ONNX);
  await page.waitForSelector('#messages .ok');
  const before = (await stats(page))[0];
  await page.selectOption('#part-curvature', 'rl:tiny-curvature.onnx');
  // The label the page shows (drawn with the next frame).
  await page.waitForFunction(() => document.getElementById('label').textContent.includes('RL:TINY'));
  assert.match(await page.textContent('#label'), /RL:TINY-CURVATURE\.ONNX/);
  assert.match((await stats(page))[0].label, /RL:TINY-CURVATURE\.ONNX/);
  const after = await walksOn(page, before.steps + 10);
  assert.equal(after.error, null);
  // Every model served from models/ switches too.
  const served = await page.evaluate(() => window.rdwPage.models.map(([n, k]) => [n, k]));
  for (const [name, k] of served.filter(([n]) => n !== 'tiny-curvature.onnx')) {
    const part = k === 3 ? ['#part-translation', '#part-reset', '#part-curvature'] : ['#part-curvature'];
    for (const p of part) await page.selectOption(p, `rl:${name}`).catch(() => {});
    await sleep(300);
    const s = (await stats(page))[0];
    assert.equal(s.error, null, `${name}: ${s.error}`);
  }
  await shot(page, '04-rl-controller');
  assert.deepEqual(errors, []);
  await page.close();
});

test('race mode shows two counters that both move', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.check('#race');
  await page.waitForSelector('#counter-1');
  await page.evaluate(() => { const s = document.getElementById('speed'); s.value = '2.7'; s.dispatchEvent(new Event('input')); });
  const read = () => page.evaluate(() => [0, 1].map((i) => { const d = document.getElementById(`counter-${i}`); return [Number(d.dataset.steps), Number(d.dataset.resets)]; }));
  await sleep(300);
  const a = await read();
  await sleep(2500);
  const b = await read();
  for (const i of [0, 1]) {
    assert.ok(b[i][0] > a[i][0], `counter ${i} steps ${a[i][0]} -> ${b[i][0]}`);
    assert.ok(b[i][1] > 0, `counter ${i} has resets`);
  }
  const labels = await page.evaluate(() => window.rdwPage.pg.stats().map((s) => s.label));
  assert.notEqual(labels[0], labels[1]);
  await shot(page, '05-race');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a bad file shows the error and the walk goes on', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  const good = await readFile(FIXTURE_ONNX);
  for (const [name, buffer] of [['broken.onnx', Buffer.from('this is not a model')], ['half.onnx', good.subarray(0, good.length >> 1)]]) {
    const a = (await stats(page))[0].steps;
    await page.setInputFiles('#onnx', { name, mimeType: 'application/octet-stream', buffer });
    await page.waitForFunction((n) => [...document.querySelectorAll('#messages .error')].some((d) => d.textContent.includes(n)), name);
    await walksOn(page, a);
  }
  await shot(page, '06-bad-file');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a broken scenario in the URL names the part and keeps the rest', async () => {
  const errors = [];
  const s = encodeURIComponent(JSON.stringify({ room: { shape: 'hexagon' }, seed: 4, path: 'office', obstacles: { fixed: [{ x: 50, z: 0, size: 2 }] } }));
  const page = await open(ctx, `${server.url}#s=${s}`, errors);
  const msgs = await page.textContent('#messages');
  assert.match(msgs, /room\.shape/);
  assert.match(msgs, /obstacles\.fixed\[0\]/);
  assert.equal(await page.inputValue('#seed'), '4');
  assert.equal(await page.inputValue('#path'), 'office');
  await sleep(300);
  assert.ok((await stats(page))[0].steps > 0);
  await shot(page, '07-broken-url');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the benchmark runs in a worker and fills the table', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.fill('#bench-km', '2');
  await page.click('#bench');
  await page.waitForSelector('#bench-table tbody tr', { timeout: 60000 });
  const row = await page.textContent('#bench-table tbody tr');
  assert.match(row, /ACTG, T2F, S2C/);
  await shot(page, '08-benchmark');
  assert.deepEqual(errors, []);
  await page.close();
});

test('room presets, the recorded walk and random obstacles', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  for (const shape of ['L', 'T', 'cross', 'user-study', 'square']) {
    await page.selectOption('#room-shape', shape);
    await sleep(300);
    const s = await page.evaluate(() => window.rdwPage.scenario);
    if (shape === 'user-study') {
      assert.equal(s.room.width, 8);
      assert.equal(s.obstacles.fixed.length, 2);
      assert.equal(s.reset_buffer, 0.5);
    } else {
      assert.equal(s.room.shape, shape === 'square' ? 'rect' : shape);
    }
    assert.ok((await stats(page))[0].steps > 0, `${shape}: walking`);
    if (shape === 'L') await shot(page, '09-room-L');
  }
  await page.fill('#random-n', '4');
  const n0 = (await page.evaluate(() => window.rdwPage.scenario.obstacles.fixed.length));
  await page.click('#random-obstacles');
  assert.equal(await page.evaluate(() => window.rdwPage.scenario.obstacles.fixed.length), n0 + 4);
  await page.selectOption('#path', 'replay:openrdw-props-searching-user0-1');
  const s = await walksOn(page, 20);
  assert.equal(s.error, null);
  assert.match(await page.evaluate(() => location.hash), /replay%3Aopenrdw/);
  // A room too small for the buffer is named and replaced by the default room.
  await page.fill('#room-size', '0.5');
  await page.dispatchEvent('#room-size', 'change');
  await page.waitForFunction(() => document.getElementById('messages').textContent.includes('no room to walk'));
  assert.ok((await stats(page))[0].steps >= 0);
  await shot(page, '10-presets');
  assert.deepEqual(errors, []);
  await page.close();
});

test('changing the reset buffer keeps the walk going; an impossible one is refused', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await walksOn(page, 200);
  const before = (await stats(page))[0].steps;
  await page.fill('#buffer', '0.8');
  await page.dispatchEvent('#buffer', 'change');
  assert.equal(await page.evaluate(() => window.rdwPage.scenario.reset_buffer), 0.8);
  assert.ok((await stats(page))[0].steps >= before, 'not restarted');
  assert.match(await page.evaluate(() => location.hash), /reset_buffer%22%3A0.8/);
  await page.fill('#buffer', '50');
  await page.dispatchEvent('#buffer', 'change');
  await page.waitForFunction(() => document.getElementById('messages').textContent.includes('no room to walk'));
  assert.equal(await page.evaluate(() => window.rdwPage.scenario.reset_buffer), 0.8);
  assert.equal(await page.inputValue('#buffer'), '0.8');
  await walksOn(page, (await stats(page))[0].steps + 50);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the trace exports as CSV and the results as JSON', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await sleep(500);
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#export-trace')]);
  const text = await readFile(await csv.path(), 'utf8');
  assert.match(text.split('\n')[0], /^step,phys_x,phys_z/);
  assert.ok(text.split('\n').length > 3, 'trace rows');
  const [json] = await Promise.all([page.waitForEvent('download'), page.click('#export-results')]);
  const r = JSON.parse(await readFile(await json.path(), 'utf8'));
  assert.equal(r.lanes[0][0], '(ACTG, T2F, S2C)');
  assert.ok(r.scenario.room);
  assert.deepEqual(errors, []);
  await page.close();
});
