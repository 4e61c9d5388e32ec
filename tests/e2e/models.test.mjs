// End-to-end: the page says which room each bundled model was trained for (its card) and
// lists the models trained for the room on screen first, then the one trained over generated
// rooms (the default learned controller for any other room).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { serve, browser, open } from './harness.mjs';

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

const rlOptions = (page) => page.$$eval('#part-curvature option', (os) => os.filter((o) => o.value.startsWith('rl:')).map((o) => [o.value, o.title]));

test('model menus name the training room and put the models of the room on screen first', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  let opts = await rlOptions(page);
  assert.ok(opts.length >= 4, JSON.stringify(opts));
  const obs3 = opts.find(([v]) => v === 'rl:rl-curvature-obs3');
  assert.match(obs3[1], /trained for rect 15 x 15 m, 3 random obstacle\(s\)/);
  // The paper's empty 15 x 15 m room on screen: the model trained for exactly it comes first,
  // then those trained in the same room with obstacles.
  assert.equal(opts[0][0], 'rl:rl-curvature');
  assert.match(opts[0][1], /trained for rect 15 x 15 m(;|$)/);
  // In the L room the model trained for it (`train --room-file rooms/L-15.toml`) comes first.
  await page.selectOption('#room-shape', 'L');
  await page.waitForFunction(() => window.rdwPage.scenario().room.shape === 'L');
  opts = await rlOptions(page);
  assert.equal(opts[0][0], 'rl:rl-curvature-L');
  assert.match(opts[0][1], /trained for L 15 m(;|$)/);
  // In a room no model was trained for (the cross), the model trained over generated rooms
  // (issue 28) is the first learned controller.
  await page.selectOption('#room-shape', 'cross');
  await page.waitForFunction(() => window.rdwPage.scenario().room.shape === 'cross');
  opts = await rlOptions(page);
  assert.equal(opts[0][0], 'rl:rl-general');
  assert.match(opts[0][1], /trained for generated rooms/);
  // In the user-study room (8 x 8 m, two fixed obstacles) the model trained for it, obstacles
  // and all, comes first; the others keep their plain order.
  await page.selectOption('#room-shape', 'user-study');
  await page.waitForFunction(() => window.rdwPage.scenario().room.width === 8);
  opts = await rlOptions(page);
  assert.equal(opts[0][0], 'rl:rl-curvature-user-study');
  assert.match(opts[0][1], /trained for rect 8 x 8 m, 2 fixed obstacle\(s\)(;|$)/);
  // The model trained over generated rooms (issue 28) comes right after the room's own.
  assert.equal(opts[1][0], 'rl:rl-general');
  const rest = opts.slice(2).map(([v]) => v);
  assert.deepEqual(rest, [...rest].sort());
  assert.deepEqual(errors, []);
  await page.close();
});
