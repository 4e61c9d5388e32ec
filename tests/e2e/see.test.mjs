// End-to-end tests of "see why": the reset heat map (every reset counted where it happened,
// drawn in the physical view instead of dots), and the perceptual threshold bands on the gain
// plots with each lane's share of steps beyond the chosen set.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { serve, browser, open, shot, stats, sleep } from './harness.mjs';

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

test('the heat map counts every reset where it happened and shows the busiest cell warm', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.click('#play'); // paused: the test walks
  await page.evaluate(() => window.rdwPage.step(20000));
  const [s] = await stats(page);
  const h = await page.evaluate(() => window.rdwPage.heatMap(0));
  assert.equal(h.counts.reduce((a, b) => a + b, 0), s.resets, 'every reset is in the heat map');
  assert.ok(s.resets > 20, `${s.resets} resets`);
  const k = h.counts.indexOf(h.max);
  const at = [h.lo[0] + ((k % h.nx) + 0.5) * h.cell, h.lo[1] + (Math.floor(k / h.nx) + 0.5) * h.cell];
  const off = await page.evaluate(([x, z]) => window.rdwPage.physicalPixel(x, z), at);
  await page.check('#heat');
  const on = await page.evaluate(([x, z]) => window.rdwPage.physicalPixel(x, z), at);
  // The busiest cell is dark red: much more red than green or blue.
  assert.ok(on[0] > 120 && on[0] > on[1] + 60 && on[0] > on[2] + 60, `heat colour ${on} at ${at}`);
  assert.notDeepEqual(on, off, 'the heat map changes the view');
  await page.click('#play');
  await sleep(400);
  await shot(page, '22-heat-map');
  assert.deepEqual(errors, []);
  await page.close();
});

test('threshold bands: S2C is beyond both curvature thresholds, a walk without curvature gain is not', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.click('#play');
  await page.evaluate(() => window.rdwPage.step(20000));
  const sets = await page.$$eval('#thresholds option', (o) => o.map((x) => x.value));
  assert.deepEqual(sets, ['steinicke-2010', 'grechkin-2016']);
  const b = Object.fromEntries((await page.evaluate(() => window.rdwPage.beyond(0))).map((x) => [x.name, x]));
  const st = b['steinicke-2010'], gr = b['grechkin-2016'];
  assert.equal(st.steps, (await stats(page))[0].steps, 'every step is counted');
  // S2C's clamp (7.5 m) is beyond both; Grechkin's 11.6 m radius lets more steps through.
  assert.ok(st.curvature > 0.5, `S2C beyond Steinicke: ${st.curvature}`);
  assert.ok(gr.curvature > 0.3 && gr.curvature <= st.curvature, `S2C beyond Grechkin: ${gr.curvature}`);
  assert.equal(st.translation, 0, 'the step clamps g_T to Steinicke\'s range');
  await page.evaluate(() => window.rdwPage.step(1));
  await sleep(100);
  assert.match(await page.textContent('#beyond-curvature'), new RegExp(`Steinicke et al. 2010's curvature threshold.*${(100 * st.curvature).toFixed(0)}\\.\\d %`));
  // The band: g_C = 0.06 per metre is beyond Steinicke's 1/22 but within Grechkin's 1/11.6.
  const bandAt = (g) => page.evaluate((gc) => {
    const c = document.getElementById('plot-curvature');
    const y = Math.round(c.height - 4 - ((gc + 0.14) / 0.28) * (c.height - 8));
    const d = c.getContext('2d').getImageData(0, y, c.width, 1).data;
    let band = 0;
    for (let x = 0; x < c.width; x++) if (d[4 * x] === 0xdf && d[4 * x + 1] === 0xf0 && d[4 * x + 2] === 0xdf) band++;
    return band / c.width;
  }, g);
  assert.ok(await bandAt(0.02) > 0.5, 'g_C = 0.02 lies in Steinicke\'s band');
  assert.ok(await bandAt(0.06) < 0.05, 'g_C = 0.06 lies beyond Steinicke\'s band');
  await page.selectOption('#thresholds', 'grechkin-2016');
  await page.evaluate(() => window.rdwPage.step(1));
  await sleep(100);
  assert.ok(await bandAt(0.06) > 0.5, 'g_C = 0.06 lies in Grechkin\'s band');
  assert.match(await page.textContent('#beyond-translation'), /Grechkin et al. 2016 gives no translation threshold/);
  await page.selectOption('#thresholds', 'steinicke-2010');
  await page.click('#play');
  await sleep(400);
  await shot(page, '23-threshold-bands');
  // No curvature gain: never beyond the curvature thresholds.
  await page.selectOption('#part-curvature', 'none');
  await page.click('#play');
  await page.click('#restart');
  await page.evaluate(() => window.rdwPage.step(5000));
  const none = (await page.evaluate(() => window.rdwPage.beyond(0)))[0];
  assert.equal(none.curvature, 0, JSON.stringify(none));
  assert.deepEqual(errors, []);
  await page.close();
});
