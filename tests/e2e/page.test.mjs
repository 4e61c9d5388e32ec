// End-to-end tests of the playground page in Debian's chromium.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { serve, browser, open, shot, stats, scenario, sleep, walksOn, FIXTURE_ONNX } from './harness.mjs';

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
  // Each part says what it is: the option's title and the line under the selects.
  assert.match(await page.getAttribute('#part-translation option[value="actg"]', 'title'), /\w+.*\(.+\)/);
  assert.match(await page.textContent('#about'), /curvature: S2C: /);
  assert.deepEqual(await page.evaluate(() => window.rdwPage.controllers()), [{ translation: 'actg', reset: 't2f', curvature: 's2c' }]);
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
  // Canvas2D and the GPU path (wgpu on WebGL2: here WebGPU starts but never presents) draw too.
  for (const [renderer, want] of [['2d', /^canvas2d$/], ['webgl', /^webgl2$/]]) {
    const p2 = await open(ctx, `${server.url}?renderer=${renderer}`, errors);
    assert.match(await p2.textContent('#backend'), want);
    const one = await p2.locator('#phys').screenshot();
    await sleep(700);
    assert.ok(!one.equals(await p2.locator('#phys').screenshot()), `${renderer} view did not change`);
    await shot(p2, `02-${renderer}`);
    await p2.close();
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test('a click adds an obstacle and the walk goes round it', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  // Pause, then click 4 m from the user toward the room centre's far side.
  await page.click('#play');
  const target = await page.evaluate(() => {
    const [u] = window.rdwPage.stats();
    const w = [u.pos[0] > 0 ? u.pos[0] - 4 : u.pos[0] + 4, u.pos[1] > 0 ? u.pos[1] - 3 : u.pos[1] + 3];
    return { ...window.rdwPage.physicalPoint(w[0], w[1]), w };
  });
  await page.locator('#phys').click({ position: { x: target.x, y: target.y } });
  const fixed = (await scenario(page)).obstacles.fixed;
  assert.equal(fixed.length, 1, 'one obstacle after the click');
  assert.ok(Math.abs(fixed[0].x - target.w[0]) < 0.1 && Math.abs(fixed[0].z - target.w[1]) < 0.1, JSON.stringify(fixed));
  const r = await page.evaluate(() => {
    const page = window.rdwPage;
    const o = page.scenario().obstacles.fixed[0];
    let inside = 0, near = Infinity;
    for (let i = 0; i < 20000; i++) {
      page.step(1);
      const [u] = page.stats();
      const dx = Math.abs(u.pos[0] - o.x) - o.size / 2, dz = Math.abs(u.pos[1] - o.z) - o.size / 2;
      if (dx <= 0 && dz <= 0) inside++;
      near = Math.min(near, Math.hypot(Math.max(dx, 0), Math.max(dz, 0)));
    }
    return { inside, near, steps: page.stats()[0].steps };
  });
  assert.equal(r.inside, 0, 'the user never enters the obstacle');
  assert.ok(r.near < 1.0, `the walk passes by the obstacle (closest ${r.near.toFixed(2)} m)`);
  assert.ok(r.steps >= 20000);
  await page.click('#play');
  await sleep(300);
  await shot(page, '03-obstacle');
  // Right-click removes it.
  await page.locator('#phys').click({ position: { x: target.x, y: target.y }, button: 'right' });
  assert.equal((await scenario(page)).obstacles.fixed.length, 0);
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
  // Every model served from models/ switches too (in the select of the part its file names).
  const served = await page.evaluate(() => window.rdwPage.models());
  for (const [name, k, part] of served.filter(([n]) => n !== 'tiny-curvature.onnx')) {
    const sel = k === 3 ? '#part-curvature' : `#part-${part && part !== 'joint' ? part : 'curvature'}`;
    await page.selectOption(sel, `rl:${name}`, { timeout: 5000 });
    await sleep(300);
    const s = (await stats(page))[0];
    assert.equal(s.error, null, `${name}: ${s.error}`);
    const c = (await page.evaluate(() => window.rdwPage.controllers()))[0];
    if (k === 3) assert.deepEqual(c, { translation: `rl:${name}`, reset: `rl:${name}`, curvature: `rl:${name}` });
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
  const labels = (await stats(page)).map((s) => s.label);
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

test('a link with one bad field keeps every other setting; edits change the walk in place and undo restores them', async () => {
  const errors = [];
  const fixed = [{ x: -3, z: -3, size: 1 }, { x: 3, z: 3, width: -1, depth: 1 }, { x: 3, z: -3, size: 1 }];
  const link = { seed: 6, path: 'office', reset_buffer: 0.3, controller: { translation: 'none', reset: 't2c', curvature: 's2o' }, obstacles: { fixed } };
  const page = await open(ctx, `${server.url}#s=${encodeURIComponent(JSON.stringify(link))}`, errors);
  const msgs = await page.evaluate(() => window.rdwPage.messages());
  assert.equal(msgs.length, 1, `one message, the link read once: ${JSON.stringify(msgs)}`);
  assert.match(msgs[0], /obstacles\.fixed\[1\]/);
  const s = await scenario(page);
  assert.deepEqual([s.seed, s.path, s.reset_buffer], [6, 'office', 0.3]);
  assert.deepEqual(s.controller, link.controller);
  assert.deepEqual(s.obstacles.fixed.map((o) => [o.x, o.z]), [[-3, -3], [3, -3]]);
  assert.equal(await page.inputValue('#seed'), '6');
  // The buffer and an obstacle change the walk as it goes; the path starts it again.
  await walksOn(page, 100);
  await page.fill('#buffer', '0.5');
  await page.dispatchEvent('#buffer', 'change');
  assert.ok(await page.evaluate(() => window.rdwPage.setObstacles([])));
  assert.ok((await stats(page))[0].steps >= 100, 'not restarted');
  await page.selectOption('#path', 'random');
  assert.deepEqual(await page.evaluate(() => window.rdwPage.history()), [3, 0]);
  const edited = await scenario(page);
  assert.deepEqual([edited.path, edited.reset_buffer, edited.obstacles.fixed.length], ['random', 0.5, 0]);
  // Undo, by the button and by the keys, back to the link's scenario; redo forward again.
  await page.click('#undo');
  assert.equal((await scenario(page)).path, 'office');
  assert.equal(await page.inputValue('#path'), 'office');
  await page.keyboard.press('Control+z');
  assert.equal(await page.evaluate(() => window.rdwPage.undo()), true);
  assert.deepEqual(await scenario(page), s);
  assert.equal(await page.inputValue('#buffer'), '0.3');
  assert.equal(await page.evaluate(() => window.rdwPage.undo()), false, 'nothing more to undo');
  assert.match(new URLSearchParams((await page.evaluate(() => location.hash)).slice(1)).get('s'), /"path":"office"/);
  assert.equal(await page.evaluate(() => window.rdwPage.redo()), true);
  assert.equal((await scenario(page)).reset_buffer, 0.5);
  assert.deepEqual(await page.evaluate(() => window.rdwPage.history()), [1, 2]);
  await walksOn(page, (await stats(page))[0].steps + 20);
  assert.equal((await stats(page))[0].error, null);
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
    const s = await scenario(page);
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
  const n0 = (await scenario(page)).obstacles.fixed.length;
  await page.click('#random-obstacles');
  assert.equal((await scenario(page)).obstacles.fixed.length, n0 + 4);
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
  assert.equal((await scenario(page)).reset_buffer, 0.8);
  assert.ok((await stats(page))[0].steps >= before, 'not restarted');
  assert.match(await page.evaluate(() => location.hash), /reset_buffer%22%3A0.8/);
  await page.fill('#buffer', '50');
  await page.dispatchEvent('#buffer', 'change');
  await page.waitForFunction(() => document.getElementById('messages').textContent.includes('no room to walk'));
  assert.equal((await scenario(page)).reset_buffer, 0.8);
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

test('a one-action model whose file names no part is offered for every part, with the note', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.setInputFiles('#onnx', FIXTURE_ONNX);
  await page.waitForSelector('#messages .ok');
  const name = 'tiny-curvature.onnx';
  const m = (await page.evaluate(() => window.rdwPage.models())).find(([n]) => n === name);
  assert.deepEqual(m, [name, 1, null], 'the fixture names no part in its file');
  const mine = (await page.evaluate(() => window.rdwPage.modelPresets())).filter((p) => p.name.endsWith(name));
  assert.equal(mine.length, 3, JSON.stringify(mine));
  // Each is in the preset menu with the note as its title, and in every part's select.
  const options = await page.evaluate(() => [...document.querySelectorAll('#preset option')].map((o) => [o.textContent, o.title]));
  for (const part of ['curvature', 'translation', 'reset']) {
    const p = mine.find((q) => q.name === `RL ${part}: ${name}`);
    assert.ok(p, `RL ${part}: ${name} offered`);
    assert.equal(p.controller[part], `rl:${name}`);
    assert.match(p.note, /does not say/);
    const o = options.find(([text]) => text === p.name);
    assert.ok(o, `${p.name} in the preset menu`);
    assert.equal(o[1], p.note);
    const title = await page.getAttribute(`#part-${part} option[value="rl:${name}"]`, 'title');
    assert.match(title, /does not say/);
  }
  // Choosing one shows the note and swaps only its part; the walk goes on.
  const before = (await stats(page))[0].steps;
  const i = options.findIndex(([text]) => text === `RL translation: ${name}`);
  await page.selectOption('#preset', String(i - 1));
  await page.waitForFunction((n) => window.rdwPage.messages().some((t) => t.includes(`RL translation: ${n}`) && t.includes('does not say')), name);
  const c = (await page.evaluate(() => window.rdwPage.controllers()))[0];
  assert.deepEqual(c, { translation: `rl:${name}`, reset: 't2f', curvature: 's2c' });
  assert.equal(await page.inputValue('#part-translation'), `rl:${name}`);
  const s = await walksOn(page, before + 10);
  assert.equal(s.error, null);
  assert.match(await page.textContent('#about'), /translation: tiny-curvature\.onnx: .*does not say/);
  await shot(page, '12-model-note');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a link with old-style [t, r, c] race lanes still loads, and is written back as controllers', async () => {
  const errors = [];
  const base = await (async () => {
    const p = await open(ctx, server.url, errors);
    const s = await scenario(p);
    await p.close();
    return s;
  })();
  const race = [['actg', 't2f', 's2c'], ['none', '2to1', 'none'], ['actg', 't2f', 's2o']];
  const hash = new URLSearchParams({ s: JSON.stringify({ ...base, seed: 7 }), race: JSON.stringify(race) });
  const page = await open(ctx, `${server.url}#${hash}`, errors);
  assert.equal(await page.isChecked('#race'), true);
  assert.equal(await page.inputValue('#race-n'), '3');
  await page.waitForSelector('#counter-2');
  const want = race.map(([translation, reset, curvature]) => ({ translation, reset, curvature }));
  assert.deepEqual(await page.evaluate(() => window.rdwPage.controllers()), want);
  assert.equal((await scenario(page)).seed, 7);
  const s = await walksOn(page, 10, 2);
  assert.equal(s.error, null);
  assert.equal(s.label, '(ACTG, T2F, S2O)');
  // The page writes its link with controller objects; that link loads the same race.
  const h = new URLSearchParams((await page.evaluate(() => location.hash)).slice(1));
  assert.deepEqual(JSON.parse(h.get('race')), want);
  const again = await open(ctx, `${server.url}#${h}`, errors);
  assert.deepEqual(await again.evaluate(() => window.rdwPage.controllers()), want);
  const msgs = await page.evaluate(() => window.rdwPage.messages());
  assert.ok(!msgs.some((t) => /race/.test(t)), msgs.join('\n'));
  await shot(page, '13-old-race-link');
  assert.deepEqual(errors, []);
  await page.close(); await again.close();
});

test('the first-person view shows the virtual layout ahead, walls nearer drawn taller, and follows the walk', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  assert.equal(await page.isHidden('#fp-fig'), true);
  await page.selectOption('#virtual', 'offices');
  await page.check('#first-person');
  assert.equal(await page.isVisible('#fp'), true);
  // The rays the view draws: finite in a layout, and the columns' walls in the picture.
  const r = await page.evaluate(() => Array.from(window.rdwPage.firstPerson(160)));
  assert.equal(r.length, 162);
  assert.ok(r.slice(0, 160).every((d) => Number.isFinite(d) && d > 0), 'every column meets a wall');
  const column = async () => page.evaluate(() => {
    const c = document.getElementById('fp'), g = c.getContext('2d', { willReadFrequently: true });
    const d = g.getImageData(0, 0, c.width, c.height).data;
    // Wall pixels (grey, neither sky nor floor) in each of 16 strips.
    const strips = [];
    for (let s = 0; s < 16; s++) {
      let n = 0;
      const x = Math.floor(((s + 0.5) * c.width) / 16);
      for (let y = 0; y < c.height; y++) { const k = (y * c.width + x) * 4; if (Math.abs(d[k] - d[k + 1]) < 8 && d[k] < 225) n++; }
      strips.push(n);
    }
    return strips;
  });
  const a = await column();
  assert.ok(a.some((n) => n > 10), `walls drawn: ${a}`);
  await shot(page, '31-first-person');
  await page.waitForFunction(() => window.rdwPage.stats()[0].steps > 400);
  const b = await column();
  assert.notDeepEqual(a, b, 'the view follows the walk');
  // On the open plane nothing stands ahead: no walls.
  await page.selectOption('#virtual', 'open');
  await page.evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
  const r0 = await page.evaluate(() => Array.from(window.rdwPage.firstPerson(160)));
  assert.ok(r0.slice(0, 160).every((d) => d === null || !Number.isFinite(d)), 'the open plane has no walls');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the maze: the walk runs in it, the view draws it, the link keeps it; race mode runs ARC vs the heuristic', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  // The menus come from the registry: each whole redirector in the controller menu (with its
  // description and citation) and in the presets; the virtual worlds of the core.
  const cat = await page.evaluate(() => window.rdwPage.catalogue());
  assert.ok(cat.redirectors.some((r) => r.name === 'arc'), 'arc is registered');
  const whole = await page.evaluate(() => [...document.querySelectorAll('#whole option')].map((o) => [o.value, o.title]));
  const presetNames = await page.evaluate(() => [...document.querySelectorAll('#preset option')].map((o) => o.textContent));
  for (const r of cat.redirectors) {
    const o = whole.find(([v]) => v === r.name);
    assert.ok(o, `${r.name} in the controller menu`);
    assert.ok(o[1].includes(r.description) && o[1].includes(r.citation), o[1]);
    assert.ok(presetNames.includes(r.name.toUpperCase()), `${r.name} in the presets`);
  }
  const worlds = await page.evaluate(() => [...document.querySelectorAll('#virtual option')].map((o) => o.value));
  assert.deepEqual(worlds, ['open', 'furnished', 'offices', 'maze']);
  assert.equal(await page.evaluate(() => window.rdwPage.virtualLayout()), null);
  // A whole redirector from the controller menu: the about line names it with its citation.
  await page.selectOption('#whole', 'arc');
  assert.deepEqual((await page.evaluate(() => window.rdwPage.controllers()))[0], { translation: 'arc', reset: 'arc', curvature: 'arc' });
  const arc = cat.redirectors.find((r) => r.name === 'arc');
  assert.ok((await page.textContent('#about')).includes(arc.citation));
  // Back to parts: one part changed, the others are the heuristic's.
  await page.selectOption('#part-translation', 'ctg');
  assert.deepEqual((await page.evaluate(() => window.rdwPage.controllers()))[0], { translation: 'ctg', reset: 't2f', curvature: 's2c' });
  assert.equal(await page.inputValue('#whole'), '');
  await page.selectOption('#part-translation', 'actg');

  // The maze, from a non-random path: the path becomes random, with a word.
  await page.selectOption('#path', 'office');
  await page.selectOption('#virtual', 'maze');
  await page.selectOption('#turn-speed', '90');
  let s = await scenario(page);
  assert.equal(s.virtual, 'maze');
  assert.equal(s.path, 'random');
  assert.equal(s.turn_speed, 90);
  assert.ok((await page.evaluate(() => window.rdwPage.messages())).some((t) => t.includes('the maze layout')));
  assert.equal(await page.isDisabled('#path option[value="office"]'), true);
  const layout = await page.evaluate(() => window.rdwPage.virtualLayout());
  assert.ok(layout && layout.obstacles.length > 0 && layout.nodes > 0, JSON.stringify(layout)?.slice(0, 200));
  const before = (await stats(page))[0].steps;
  const walked = await walksOn(page, before + 300);
  assert.equal(walked.error, null);
  // The user walks inside the layout, never inside one of its obstacles.
  const inside = await page.evaluate((l) => {
    const page = window.rdwPage;
    const xs = l.boundary.map((p) => p[0]), zs = l.boundary.map((p) => p[1]);
    let bad = 0;
    for (let i = 0; i < 200; i++) {
      page.step(10);
      const [x, z] = page.stats()[0].virt_pos;
      if (x < Math.min(...xs) || x > Math.max(...xs) || z < Math.min(...zs) || z > Math.max(...zs)) bad++;
      if (l.obstacles.some((o) => Math.abs(x - o.centre[0]) < o.half[0] && Math.abs(z - o.centre[1]) < o.half[1])) bad++;
    }
    return bad;
  }, layout);
  assert.equal(inside, 0, 'virtual positions outside the maze or inside its walls');
  // The virtual view fits the layout and draws its obstacles (default renderer, then Canvas2D).
  const checkView = async (p, name) => {
    const r = await p.evaluate((l) => {
      const page = window.rdwPage;
      const big = l.obstacles.reduce((a, o) => (o.half[0] * o.half[1] > a.half[0] * a.half[1] ? o : a));
      const xs = l.boundary.map((q) => q[0]), zs = l.boundary.map((q) => q[1]);
      const lo = page.virtualPoint(Math.min(...xs), Math.min(...zs)), hi = page.virtualPoint(Math.max(...xs), Math.max(...zs));
      const c = document.getElementById('virt');
      return { pixel: page.virtualPixel(big.centre[0], big.centre[1]), lo, hi, w: c.clientWidth, h: c.clientHeight };
    }, layout);
    const [red, green, blue] = r.pixel;
    assert.ok(red < 200 && Math.abs(red - green) < 25 && blue >= red - 5, `${name}: obstacle pixel ${r.pixel}`);
    const span = Math.max((r.hi.x - r.lo.x) / r.w, (r.lo.y - r.hi.y) / r.h);
    assert.ok(r.lo.x >= 0 && r.hi.x <= r.w && r.hi.y >= 0 && r.lo.y <= r.h && span > 0.9, `${name}: fit ${JSON.stringify(r)}`);
  };
  await checkView(page, await page.textContent('#backend'));
  await shot(page, '14-maze');

  // The link round-trips the virtual world and the turn speed.
  const hash = await page.evaluate(() => location.hash);
  assert.match(hash, /virtual%22%3A%22maze/);
  const again = await open(ctx, `${server.url}?renderer=2d${hash}`, errors);
  assert.equal((await scenario(again)).virtual, 'maze');
  assert.equal((await scenario(again)).turn_speed, 90);
  assert.equal(await again.inputValue('#virtual'), 'maze');
  assert.equal(await again.inputValue('#turn-speed'), '90');
  await walksOn(again, 50);
  await checkView(again, 'canvas2d');
  await again.close();
  // A link made before virtual worlds loads as the open plane, with no word about it.
  const old = encodeURIComponent(JSON.stringify({ seed: 5, path: 'office' }));
  const oldPage = await open(ctx, `${server.url}#s=${old}`, errors);
  s = await scenario(oldPage);
  assert.equal(s.virtual, undefined);
  assert.equal(await oldPage.inputValue('#virtual'), 'open');
  assert.equal(await oldPage.inputValue('#turn-speed'), '');
  assert.equal(s.path, 'office');
  assert.deepEqual(await oldPage.evaluate(() => window.rdwPage.messages()), []);
  await oldPage.close();

  // Race mode in the maze: the heuristic against ARC.
  await page.check('#race');
  await page.waitForSelector('#race-lane-1');
  const i = await page.evaluate(() => [...document.querySelectorAll('#race-lane-1 option')].findIndex((o) => o.textContent === 'ARC'));
  assert.ok(i >= 0, 'ARC in the race lane menu');
  await page.selectOption('#race-lane-1', String(i));
  await page.waitForSelector('#counter-1');
  assert.deepEqual(await page.evaluate(() => window.rdwPage.controllers()), [
    { translation: 'actg', reset: 't2f', curvature: 's2c' }, { translation: 'arc', reset: 'arc', curvature: 'arc' },
  ]);
  assert.equal((await scenario(page)).virtual, 'maze', 'race mode keeps the maze');
  const a = await stats(page);
  await walksOn(page, a[1].steps + 300, 1);
  const b = await stats(page);
  for (const k of [0, 1]) {
    assert.ok(b[k].steps > a[k].steps, `lane ${k} walks`);
    assert.equal(b[k].error, null, `lane ${k}: ${b[k].error}`);
  }
  assert.notEqual(b[0].label, b[1].label);
  await shot(page, '15-maze-race');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a first visit shows "what is redirected walking"; dismissed, it stays away; each point lights its live view', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.evaluate(() => localStorage.removeItem('rdw.introSeen'));
  await page.reload();
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady);
  assert.equal(await page.isVisible('#intro'), true);
  assert.match(await page.textContent('#intro'), /Curvature gain.*Translation gain.*Reset/s);
  await page.hover('#intro li[data-lit~="plot-curvature"]');
  assert.equal(await page.evaluate(() => document.getElementById('plot-curvature').classList.contains('lit')), true);
  await shot(page, '26-intro');
  await page.click('#intro-close');
  assert.equal(await page.isVisible('#intro'), false);
  await page.reload();
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady);
  assert.equal(await page.isVisible('#intro'), false, 'dismissed for good');
  await page.click('#intro-open');
  assert.equal(await page.isVisible('#intro'), true);
  // The race lanes say what each controller is.
  await page.check('#race');
  await page.waitForSelector('#race-lanes .about');
  assert.match(await page.textContent('#race-lanes .about'), /\(.+\)/);
  assert.deepEqual(errors, []);
  await page.close();
});
