// End-to-end test of crowds on the page (issue 25): four users placed by mouse in the room
// editor and a moving obstacle's path drawn by mouse walk N steps; the counters by cause the
// page shows are compared with the native `rdw eval` on the room file the page exports (the
// real check); wrong inputs are refused with a message naming the field, and the walk goes on.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { serve, browser, open, shot, stats, scenario, rdwBin } from './harness.mjs';

const RDW = rdwBin();
/** The starts placed by mouse (press, then drag 1 m toward the heading): the 15 m room's
 * corners, facing its centre. */
const STARTS = [
  { x: -4, z: -4, heading: 45, to: [-3, -3] },
  { x: 4, z: -4, heading: 135, to: [3, -3] },
  { x: 4, z: 4, heading: -135, to: [3, 3] },
  { x: -4, z: 4, heading: -45, to: [-3, 3] },
];
const PATH = [[-3, 2], [3, 2], [3, -1]];
const N = 5000;
const CAUSES = ['wall', 'obstacle', 'user', 'sync'];

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

const messages = (page) => page.evaluate(() => window.rdwPage.messages());
async function at(page, x, z) {
  const box = await page.locator('#room-canvas').boundingBox();
  const p = await page.evaluate(([a, b]) => window.rdwPage.roomPoint(a, b), [x, z]);
  return { x: box.x + p.x, y: box.y + p.y };
}
async function click(page, x, z) { const p = await at(page, x, z); await page.mouse.click(p.x, p.y); }
async function drag(page, from, to) {
  const a = await at(page, ...from), b = await at(page, ...to);
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  for (let i = 1; i <= 4; i++) await page.mouse.move(a.x + ((b.x - a.x) * i) / 4, a.y + ((b.y - a.y) * i) / 4);
  await page.mouse.up();
}
async function setInput(page, id, value) {
  await page.fill(id, String(value));
  await page.dispatchEvent(id, 'change');
}
const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));

test('four users and a moving obstacle drawn by mouse walk as `rdw eval` walks the exported room file', async (t) => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await setInput(page, '#seed', 7);
  await setInput(page, '#users', 4);
  let s = await scenario(page);
  assert.equal(s.crowd.count, 4);
  assert.equal((await stats(page)).length, 4, 'a counter per user');
  // A count out of 1-8 is refused, naming the field; the crowd stays.
  await setInput(page, '#users', 9);
  assert.match((await messages(page))[0], /crowd\.count: 1 to 8 users, got 9/);
  assert.equal((await scenario(page)).crowd.count, 4);

  // The starts, placed by mouse: press at the start, drag toward the heading.
  await page.click('#room-edit');
  await page.click('#room-users');
  for (const u of STARTS) await drag(page, [u.x, u.z], u.to);
  s = await scenario(page);
  assert.deepEqual(s.users, STARTS.map(({ x, z, heading }) => ({ x, z, heading })), (await messages(page)).join(' | '));

  // A moving obstacle: its waypoints clicked, then "finish path".
  await page.click('#room-moving');
  for (const [x, z] of PATH) await click(page, x, z);
  assert.deepEqual(await page.evaluate(() => window.rdwPage.crowdTool()), { kind: 'moving', points: 3 });
  await page.click('#room-moving-done');
  s = await scenario(page);
  assert.equal(s.obstacles.moving.length, 1, (await messages(page)).join(' | '));
  assert.deepEqual(s.obstacles.moving[0].path, PATH);
  assert.equal(s.obstacles.moving[0].radius, 0.3);
  // A second one whose path leaves the room: refused, naming its field; the first stays.
  await page.click('#room-moving');
  for (const [x, z] of [[0, 6], [8.5, 6]]) await click(page, x, z);
  await page.keyboard.press('Enter');
  assert.match((await messages(page))[0], /obstacles\.moving\[1\]/);
  assert.match(await page.textContent('#room-problem'), /moving obstacle refused: .*obstacles\.moving\[1\]/);
  assert.equal((await scenario(page)).obstacles.moving.length, 1);
  await shot(page, '40-crowd-editor');

  // The walk: paused, from the start, N steps (cycles: each user one step).
  if (await page.evaluate(() => window.rdwPage.playing)) await page.click('#play');
  await page.click('#restart');
  const start = (await page.evaluate(() => window.rdwPage.crowd())).movers[0].pos;
  assert.deepEqual(start, PATH[0], 'the obstacle starts at its first waypoint');
  await page.evaluate((n) => window.rdwPage.step(n), N);
  await page.waitForFunction((n) => window.rdwPage.crowdCauses()?.cycles === n, N, { timeout: 20000 });
  const shown = await page.evaluate(() => window.rdwPage.crowdCauses());
  const crowd = await page.evaluate(() => window.rdwPage.crowd());
  const users = await stats(page);
  assert.equal(users.length, 4);
  for (const u of users) assert.equal(u.steps, N);
  assert.ok(shown.resets > 10, `resets ${shown.resets}`);
  assert.ok(shown.user > 0, `users reset at each other (${JSON.stringify(shown)})`);
  assert.ok(CAUSES.reduce((a, k) => a + shown[k], 0) <= shown.resets);
  assert.equal(shown.resets, users.reduce((a, u) => a + u.resets, 0), 'the crowd\'s resets are its users\'');
  assert.notDeepEqual(crowd.movers[0].pos, start, 'the obstacle moved');
  assert.match(await page.textContent('#crowd-causes'), new RegExp(`wall ${shown.wall} · obstacle ${shown.obstacle} · user ${shown.user} · sync ${shown.sync}`));
  // The physical view draws each user in its colour where it is.
  const colours = await page.evaluate(() => window.rdwPage.laneColours());
  for (const [i, u] of users.entries()) {
    const px = await page.evaluate(([x, z]) => window.rdwPage.physicalPixel(x, z), u.pos);
    const want = hex(colours[i]);
    assert.ok(want.every((c, k) => Math.abs(c - px[k]) < 40), `user ${i + 1} at ${u.pos}: ${px} is not ${want}`);
  }
  // The virtual view follows the chosen user.
  await page.selectOption('#crowd-user', '2');
  const v = await page.evaluate((p) => window.rdwPage.virtualPixel(p[0], p[1]), users[2].virt_pos);
  assert.ok(v[0] < 60 && v[1] < 60 && v[2] < 60, `user 3's virtual dot: ${v}`);
  await shot(page, '41-crowd-walk');

  // The room file the page exports carries the users, the crowd and the moving obstacle.
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('#room-export')]);
  const file = join(mkdtempSync(join(tmpdir(), 'rdw-crowd-')), 'room.toml');
  await dl.saveAs(file);
  const text = readFileSync(file, 'utf8');
  for (const k of [/\[\[users\]\]/, /\[crowd\]/, /\[\[obstacles\.moving\]\]/]) assert.match(text, k);
  assert.deepEqual(errors, []);

  // The native CLI on the same file: the real check of the page's counters.
  const run = spawnSync(RDW, ['eval', '--room-file', file, '--steps', String(N), '--seed', '7', '--json'], { encoding: 'utf8' });
  let cli = null;
  try { cli = JSON.parse(run.stdout); } catch { /* no JSON: see below */ }
  if (!cli || !('crowd' in cli)) {
    // Only the CLI that predates the crowd path of `rdw eval` may print no crowd (it refuses
    // a crowd scenario); anything else is a failure.
    assert.ok(run.status === 0 || /walk as a crowd/.test(run.stderr), `rdw eval failed: ${run.status} ${run.stderr}`);
    t.skip(`${RDW} prints no "crowd" key (its rdw eval has no crowd path yet: ${run.stderr.trim() || 'no crowd in its JSON'}); the page's counters were not compared with the CLI`);
    await page.close();
    return;
  }
  for (const k of CAUSES) assert.equal(shown[k], cli.crowd.by_cause[k], `resets by ${k}: page ${shown[k]}, rdw eval ${cli.crowd.by_cause[k]}`);
  assert.equal(shown.resets, cli.crowd.resets, 'resets');
  assert.equal(cli.users.length, 4);
  users.forEach((u, i) => {
    assert.equal(u.resets, cli.users[i].resets, `user ${i + 1}'s resets`);
    assert.ok(Math.abs(u.virtual_m - cli.users[i].virtual_m) < 1e-6 * cli.users[i].virtual_m, `user ${i + 1}'s virtual metres`);
  });
  assert.ok(Math.abs(crowd.summary.resets_cv - cli.crowd.resets_cv) < 1e-9, `fairness CV ${crowd.summary.resets_cv} vs ${cli.crowd.resets_cv}`);
  await page.close();
});

test('a crowd link walks; a broken user start in it is named and removed, the rest walks on', async () => {
  const errors = [];
  const link = { users: [{ x: -3, z: -3, heading: 45 }, { x: 3, z: 3, heading: -135 }, { x: 40, z: 0 }], obstacles: { moving: [{ path: [[-3, 1], [3, 1]], radius: 0.4 }] } };
  const page = await open(ctx, `${server.url}#s=${encodeURIComponent(JSON.stringify(link))}`, errors);
  const said = await messages(page);
  assert.ok(said.some((m) => /^link: users\[2\]/.test(m)), said.join(' | '));
  const s = await scenario(page);
  assert.equal(s.users.length, 2);
  assert.equal(s.obstacles.moving.length, 1);
  assert.equal(await page.inputValue('#users'), '2');
  const a = (await stats(page))[1].steps;
  await page.waitForFunction((n) => window.rdwPage.stats()[1].steps > n + 50, a, { timeout: 20000 });
  // Race mode walks one user: refused with a message, the crowd walks on.
  await page.click('#race');
  await page.waitForFunction(() => window.rdwPage.messages().some((m) => m.startsWith('race:')));
  assert.equal((await stats(page)).length, 2);
  assert.equal(await page.evaluate(() => window.rdwPage.race), false);
  assert.deepEqual(errors, []);
  await page.close();
});
