// End-to-end: the committed 90 Hz head track (tests/data/head-track.csv) through the page's
// driven session (`XrSession`, the VR mode's core) in the room it was walked in, imported as
// a room file: with the heuristic and with Messinger's APF the page's log replays bit for bit
// in the native core (`rdw replay-session`); with an RL model (our MLP loops compiled to
// wasm32) every frame equals the native `rdw session` log of the same track and model, and
// the page's log replays natively too.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile, writeFile, mkdtemp } from 'node:fs/promises';
import { spawnSync } from 'node:child_process';
import { join, dirname } from 'node:path';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { serve, browser, open, rdwBin } from './harness.mjs';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '../..');
const TRACK = join(ROOT, 'tests/data/head-track.csv');
const ROOM = join(ROOT, 'rooms/user-study.toml');

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

/** The page's session fed the track: its JSON log. */
async function pageLog(page, scenario, poses) {
  return page.evaluate(async ({ scenario, poses }) => {
    const rdw = await import('./pkg/rdw_web.js');
    const s = new rdw.XrSession(scenario, undefined, undefined, undefined);
    try {
      for (const [t, x, z, yaw] of poses) s.update(t, x, z, yaw);
      return s.logJson();
    } finally { s.free(); }
  }, { scenario: JSON.stringify(scenario), poses });
}

test('the head track through the page gives the native core\'s gains and resets', async (t) => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  await page.setInputFiles('#room-import', ROOM);
  await page.waitForFunction(() => window.rdwPage.scenario().reset_buffer === 0.5);
  const base = await page.evaluate(() => window.rdwPage.scenario());
  const poses = (await readFile(TRACK, 'utf8')).trim().split('\n').slice(1).map((l) => l.split(',').map(Number));
  const dir = await mkdtemp(join(tmpdir(), 'rdw-track-'));
  for (const [name, controller] of [
    ['heuristic', { translation: 'actg', reset: 't2f', curvature: 's2c' }],
    ['messinger-apf', { translation: 'none', reset: 'apf', curvature: 'apf-messinger' }],
  ]) {
    const text = await pageLog(page, { ...base, controller }, poses);
    const file = join(dir, `${name}.json`);
    await writeFile(file, text);
    const r = spawnSync(rdwBin(), ['replay-session', file], { encoding: 'utf8' });
    t.diagnostic(`${name}: ${r.stdout.trim()}`);
    assert.equal(r.status, 0, r.stderr);
    assert.match(r.stdout, new RegExp(`all ${poses.length} frames replay exactly`));
  }
  // An RL model: the page's registry names it rl:rl-curvature, the CLI by its file; the
  // frames (gains, resets, transforms) must be the same numbers.
  const text = await pageLog(page, { ...base, controller: { translation: 'actg', reset: 't2f', curvature: 'rl:rl-curvature' } }, poses);
  const native = join(dir, 'native-rl.json');
  const r = spawnSync(rdwBin(), ['session', '--track', TRACK, '--room-file', ROOM, '--curvature', 'rl:models/rl-curvature.onnx', '--out', native], { encoding: 'utf8', cwd: ROOT });
  assert.equal(r.status, 0, r.stderr);
  const frames = (log) => JSON.parse(log).rows.map((row) => JSON.stringify(row.frame));
  const [a, b] = [frames(text), frames(await readFile(native, 'utf8'))];
  assert.equal(a.length, poses.length);
  const first = a.findIndex((f, i) => f !== b[i]);
  t.diagnostic(`rl-curvature in wasm32 against native: ${first < 0 ? 'every frame the same' : `frame ${first} differs`}`);
  assert.equal(first, -1, `frame ${first}: page ${a[first]} native ${b[first]}`);
  // The page's own log names the model as the page does (rl:rl-curvature): the native core
  // reads it as models/rl-curvature.onnx and replays it.
  const pageRl = join(dir, 'page-rl.json');
  await writeFile(pageRl, text);
  const rr = spawnSync(rdwBin(), ['replay-session', pageRl], { encoding: 'utf8', cwd: ROOT });
  t.diagnostic(`rl-curvature: ${rr.stdout.trim()}`);
  assert.equal(rr.status, 0, rr.stderr);
  assert.deepEqual(errors, []);
  await page.close();
});
