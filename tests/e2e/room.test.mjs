// End-to-end tests of the room editor: an L-shaped room with a pillar drawn by mouse, exported
// as a room file and walked by the `rdw` binary with the page's numbers, and a polygon
// obstacle the same way; refused shapes keep
// the previous room, say why, and the walk goes on.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { serve, browser, open, shot, stats, scenario, walksOn, rdwBin } from './harness.mjs';

const RDW = rdwBin();
const L = [[-5, -5], [5, -5], [5, 0], [0, 0], [0, 5], [-5, 5]];
const PILLAR = { x: 2.5, z: -2.5, width: 1, depth: 1 };

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

/** Fixed obstacles as the editor writes them (the scenario also holds `size: null`). */
const rects = (list) => list.map(({ x, z, width, depth }) => ({ x, z, width, depth }));
const editor = (page) => page.evaluate(() => window.rdwPage.roomEditor());
/** The page pixel of room point (x, z) in the editor's canvas. */
async function at(page, x, z) {
  const box = await page.locator('#room-canvas').boundingBox();
  const p = await page.evaluate(([a, b]) => window.rdwPage.roomPoint(a, b), [x, z]);
  return { x: box.x + p.x, y: box.y + p.y };
}
async function click(page, x, z, opts) { const p = await at(page, x, z); await page.mouse.click(p.x, p.y, opts); }
async function drag(page, from, to) {
  const a = await at(page, ...from), b = await at(page, ...to);
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  for (let i = 1; i <= 5; i++) await page.mouse.move(a.x + ((b.x - a.x) * i) / 5, a.y + ((b.y - a.y) * i) / 5);
  await page.mouse.up();
}

/** Opens the editor and draws the L with its pillar by mouse. */
async function drawL(page) {
  await page.click('#room-edit');
  assert.equal((await editor(page)).open, true);
  await page.click('#room-new');
  assert.equal((await editor(page)).closed, false);
  // Off-grid by a little: the corners snap to 0.05 m.
  for (const [x, z] of L) await click(page, x + 0.012, z - 0.011);
  await click(page, ...L[0]);
  let e = await editor(page);
  assert.equal(e.closed, true, `the outline closes: ${e.problem}`);
  assert.deepEqual(e.polygon, L);
  await drag(page, [2, -3], [3, -2]);
  e = await editor(page);
  assert.deepEqual(e.obstacles, [PILLAR], e.problem ?? '');
  // The walk is in the drawn room now.
  const s = await scenario(page);
  assert.equal(s.room.shape, 'polygon');
  assert.deepEqual(s.room.polygon, L);
  assert.deepEqual(rects(s.obstacles.fixed), [PILLAR]);
}

test('an L-shaped room with a pillar, drawn by mouse and exported, walks in `rdw eval` as in the page', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await drawL(page);
  await shot(page, '20-room-editor');
  // A seed set in the page; the room file carries only the room, so the CLI gets it as a flag.
  await page.fill('#seed', '7');
  await page.dispatchEvent('#seed', 'change');
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#room-export')]);
  const file = join(mkdtempSync(join(tmpdir(), 'rdw-room-')), 'room.toml');
  await dl.saveAs(file);
  const text = readFileSync(file, 'utf8');
  assert.match(text, /shape = "polygon"/);
  assert.match(text, /\[\[obstacles\.fixed\]\]/);
  const N = 20000;
  const cli = JSON.parse(execFileSync(RDW, ['eval', '--room-file', file, '--steps', String(N), '--seed', '7', '--json'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }));
  // The same walk in the page: paused, from the start, N steps.
  if (await page.evaluate(() => window.rdwPage.playing)) await page.click('#play');
  await page.click('#restart');
  const mine = await page.evaluate((n) => { window.rdwPage.step(n); return window.rdwPage.stats()[0]; }, N);
  assert.equal(mine.steps, N);
  assert.ok(cli.resets > 10, `the L makes resets (${cli.resets})`);
  assert.equal(mine.resets, cli.resets, 'resets');
  assert.ok(Math.abs(mine.physical_m - cli.physical_m) < 1e-6 * cli.physical_m, `physical ${mine.physical_m} vs ${cli.physical_m}`);
  assert.ok(Math.abs(mine.virtual_m - cli.virtual_m) < 1e-6 * cli.virtual_m, `virtual ${mine.virtual_m} vs ${cli.virtual_m}`);
  // The exported file read back into the page is the same room.
  await page.setInputFiles('#room-import', file);
  await page.waitForFunction(() => window.rdwPage.messages().some((m) => m.startsWith('room from room.toml')));
  assert.deepEqual((await scenario(page)).room.polygon, L);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a polygon obstacle drawn by mouse walks in `rdw eval` as in the page; a crossed one is refused', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await drawL(page);
  // A triangular counter, its corners clicked; the first corner again closes it.
  await page.click('#room-poly');
  for (const [x, z] of [[-4, -4], [-2, -4], [-4, -2]]) await click(page, x + 0.01, z - 0.01);
  assert.equal((await editor(page)).drawing.length, 3);
  await click(page, -4, -4);
  let e = await editor(page);
  assert.equal(e.drawing, null, e.problem ?? '');
  assert.equal(e.obstacles.length, 2, e.problem ?? '');
  assert.deepEqual(e.obstacles[1], { x: -3, z: -3, width: 2, depth: 2, polygon: [[-1, -1], [1, -1], [-1, 1]] });
  const fixed = (await scenario(page)).obstacles.fixed;
  assert.deepEqual(fixed[1].polygon, [[-1, -1], [1, -1], [-1, 1]]);
  await shot(page, '30-polygon-obstacle');
  // A polygon whose edges cross is refused in place, with the reason; the room stays.
  await page.click('#room-poly');
  for (const [x, z] of [[-4, 2], [-2, 4], [-2, 2], [-4, 4]]) await click(page, x, z);
  await page.keyboard.press('Enter');
  e = await editor(page);
  assert.match(e.problem, /polygon obstacle refused: .*self-intersecting/);
  assert.equal(e.obstacles.length, 2);
  assert.equal((await scenario(page)).obstacles.fixed.length, 2);
  // Exported and walked by the CLI: the page's numbers.
  await page.fill('#seed', '7');
  await page.dispatchEvent('#seed', 'change');
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#room-export')]);
  const file = join(mkdtempSync(join(tmpdir(), 'rdw-room-')), 'room.toml');
  await dl.saveAs(file);
  assert.match(readFileSync(file, 'utf8'), /polygon = \[\[-1\.0, -1\.0\]/);
  const N = 20000;
  const cli = JSON.parse(execFileSync(RDW, ['eval', '--room-file', file, '--steps', String(N), '--seed', '7', '--json'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }));
  if (await page.evaluate(() => window.rdwPage.playing)) await page.click('#play');
  await page.click('#restart');
  const mine = await page.evaluate((n) => { window.rdwPage.step(n); return window.rdwPage.stats()[0]; }, N);
  assert.ok(cli.resets > 10, `resets ${cli.resets}`);
  assert.equal(mine.resets, cli.resets, 'resets');
  assert.ok(Math.abs(mine.physical_m - cli.physical_m) < 1e-6 * cli.physical_m, `physical ${mine.physical_m} vs ${cli.physical_m}`);
  // The physical view fills the triangle (obstacle grey), not its box's empty corner.
  await page.click('#room-close');
  const [inTri, outTri] = await page.evaluate(() => [window.rdwPage.physicalPixel(-3.5, -3.5), window.rdwPage.physicalPixel(-2.3, -2.3)]);
  assert.ok(inTri[0] < 200 && Math.abs(inTri[0] - inTri[2]) < 30, `inside ${inTri}`);
  assert.ok(outTri[0] > 200 || Math.abs(outTri[0] - outTri[2]) > 30, `outside ${outTri}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('refused shapes keep the previous room and say why; undo, redo, insert and delete a corner', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await drawL(page);
  // Corner 3 (5, 0) dragged across the L's inner edge: edge 1 crosses edge 3.
  const before = (await stats(page))[0].steps;
  await drag(page, [5, 0], [-2, 3]);
  let e = await editor(page);
  assert.deepEqual(e.polygon, L, 'the outline stays');
  assert.match(e.problem, /self-intersecting/);
  assert.match(await page.textContent('#room-problem'), /moving corner 3 refused: room.polygon: is self-intersecting: edge 1 crosses edge 3/);
  assert.ok((await page.evaluate(() => window.rdwPage.messages()))[0].includes('self-intersecting'));
  assert.deepEqual((await scenario(page)).room.polygon, L);
  await shot(page, '21-room-refused');
  await walksOn(page, before + 50);
  // The pillar moved into the L's missing quarter: outside the room.
  await drag(page, [2.5, -2.5], [2.5, 2.5]);
  e = await editor(page);
  assert.deepEqual(e.obstacles, [PILLAR]);
  assert.match(e.problem, /obstacles.fixed\[0\].*not fully inside the room/);
  // A room too small to walk in.
  await page.click('#room-new');
  for (const [x, z] of [[0, 0], [0.1, 0], [0.1, 0.1]]) await click(page, x + 2, z + 2);
  await page.keyboard.press('Enter');
  e = await editor(page);
  assert.equal(e.closed, false, 'the tiny outline is refused');
  assert.match(e.problem, /zero area|no room to walk|start/);
  assert.deepEqual((await scenario(page)).room.polygon, L, 'the walk keeps the L');
  for (let i = 0; i < 4; i++) await page.keyboard.press('Control+Z'); // the three corners and the new outline
  e = await editor(page);
  assert.deepEqual([e.closed, e.polygon, e.obstacles], [true, L, [PILLAR]]);
  // Undo takes the pillar away, redo brings it back.
  await page.keyboard.press('Control+Z');
  assert.deepEqual((await editor(page)).obstacles, []);
  assert.deepEqual((await scenario(page)).obstacles.fixed, []);
  await page.keyboard.press('Control+Shift+Z');
  assert.deepEqual(rects((await scenario(page)).obstacles.fixed), [PILLAR]);
  // A double-click on the bottom edge adds a corner there; a right-click deletes it.
  await click(page, 0, -5, { clickCount: 2 });
  e = await editor(page);
  assert.equal(e.polygon.length, 7, JSON.stringify(e.polygon));
  assert.deepEqual(e.polygon[1], [0, -5]);
  assert.equal((await scenario(page)).room.polygon.length, 7);
  await click(page, 0, -5, { button: 'right' });
  assert.deepEqual((await editor(page)).polygon, L);
  // Deleting corners down to two is refused by the core.
  await click(page, 0, 5, { button: 'right' });
  await click(page, 0, 0, { button: 'right' });
  await click(page, -5, 5, { button: 'right' });
  e = await editor(page);
  assert.equal(e.polygon.length, 3);
  await click(page, 5, -5, { button: 'right' });
  e = await editor(page);
  assert.equal(e.polygon.length, 3);
  assert.match(e.problem, /at least 3 vertices/);
  const after = (await stats(page))[0];
  await walksOn(page, after.steps + 50);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the virtual layout is drawn the same way and walks in `rdw eval --virtual FILE` as in the page', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.click('#room-edit');
  await page.selectOption('#room-target', 'virtual');
  let e = await editor(page);
  assert.deepEqual([e.target, e.closed, e.polygon], ['virtual', false, []], 'the open plane: an outline to draw');
  // A 14 x 10 m hall (the empty view spans 15 m) with a 4 x 1 m wall piece in it.
  const hall = [[-7, -5], [7, -5], [7, 5], [-7, 5]];
  for (const [x, z] of hall) await click(page, x, z);
  await click(page, ...hall[0]);
  e = await editor(page);
  assert.equal(e.closed, true, e.problem ?? '');
  await drag(page, [-2, 1.5], [2, 2.5]);
  e = await editor(page);
  assert.deepEqual(e.polygon, hall, e.problem ?? '');
  assert.deepEqual(e.obstacles, [{ x: 0, z: 2, width: 4, depth: 1 }]);
  const s = await scenario(page);
  assert.deepEqual(s.virtual.room.polygon, hall);
  assert.equal(s.path, 'random');
  assert.ok((await page.evaluate(() => window.rdwPage.virtualLayout())).nodes > 0, 'the layout has a roadmap');
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#room-export')]);
  const file = join(mkdtempSync(join(tmpdir(), 'rdw-virtual-')), 'virtual.toml');
  await dl.saveAs(file);
  const N = 10000;
  const cli = JSON.parse(execFileSync(RDW, ['eval', '--virtual', file, '--steps', String(N), '--json'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }));
  if (await page.evaluate(() => window.rdwPage.playing)) await page.click('#play');
  await page.click('#restart');
  const mine = await page.evaluate((n) => { window.rdwPage.step(n); return window.rdwPage.stats()[0]; }, N);
  assert.ok(cli.resets > 0 && cli.virtual_m > 500, `resets ${cli.resets}, ${cli.virtual_m} m`);
  assert.equal(mine.resets, cli.resets, 'resets');
  assert.ok(Math.abs(mine.virtual_m - cli.virtual_m) < 1e-6 * cli.virtual_m, `virtual ${mine.virtual_m} vs ${cli.virtual_m}`);
  await shot(page, '27-virtual-layout-editor');
  assert.deepEqual(errors, []);
  await page.close();
});
