// End-to-end: the page as a WebXR app with an emulated headset (xr-harness.mjs: npm `iwer`,
// injected by the test, never shipped). The emulated head walks a scripted physical path
// (20 m of straight lines and turns, 1/90 s of walking per XR frame, a person who stops and
// turns 180 degrees on the spot when prompted), and the test checks: (a) the viewer pose the
// page renders with is the core's virtual pose at every frame; (b) constant curvature 1/7.5
// per m injects 7.64 degrees per metre; (c) the reset prompt comes before the buffer is
// crossed, and the 2:1 reset is complete after the 180-degree turn with the virtual heading
// unchanged; (d) the downloaded session log replays to the same frames.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { serve, browser, open, shot, rdwBin } from './harness.mjs';
import { person, openXr, pageErrors, installHeadset } from './xr-harness.mjs';

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

const WALK_M = 20, DT = 1 / 90, BUFFER = 0.5;

const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));
/** Room yaw of a WebXR orientation [x, y, z, w] (xr.js `yawOf`, written again). */
const yawOf = ([qx, qy, qz, qw]) => {
  const fx = -2 * (qx * qz + qw * qy), fz = -(1 - 2 * (qx * qx + qy * qy));
  return Math.atan2(-fz, fx);
};
function wallDistance(p, poly) {
  let d = Infinity;
  for (let i = 0; i < poly.length; i++) {
    const a = poly[i], b = poly[(i + 1) % poly.length], dx = b[0] - a[0], dz = b[1] - a[1];
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dz) / (dx * dx + dz * dz)));
    d = Math.min(d, Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dz));
  }
  return d;
}

test('without a WebXR runtime the page shows no "enter VR"', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  assert.equal(await page.$eval('#xr-enter', (b) => /** @type {HTMLButtonElement} */ (b).hidden), true);
  assert.deepEqual(pageErrors(errors), []);
  await page.close();
});

test('an emulated headset walks 20 m: the rendered pose is the core\'s, curvature, 2:1 resets, a log that replays', async (t) => {
  const errors = [];
  // An 8 x 8 m room, buffer 0.5 m, constant curvature 1/7.5 per m and 2:1 resets.
  const probe = await open(ctx, server.url, errors);
  const s = await probe.evaluate(() => window.rdwPage.scenario());
  await probe.close();
  s.room = { ...s.room, shape: 'square', size: 8, width: 8, depth: 8 };
  s.reset_buffer = BUFFER;
  s.controller = { translation: 'none', reset: '2to1', curvature: 'constant' };
  const page = await openXr(ctx, server.url, s, errors);
  await page.evaluate(person, { walk: WALK_M, dt: DT });
  await page.click('#xr-enter');
  await page.waitForFunction(() => window.rdwXrHook.done || (window.rdwPage.xr()?.error ?? null), null, { timeout: 300000, polling: 500 });
  const xr = await page.evaluate(() => {
    const x = window.rdwPage.xr();
    return { spaceType: x.spaceType, alignedBy: x.alignedBy, error: x.error, frames: x.frames, room: x.core.room(), buffer: x.core.resetBuffer(), counts: x.core.counts() };
  });
  assert.equal(xr.error, null);
  const rec = await page.evaluate(() => window.rdwXrHook.rec);
  t.diagnostic(`iwer: reference space ${xr.spaceType}, room ${xr.alignedBy}; ${xr.frames} XR frames, ${xr.counts.resets} resets, ${xr.counts.physical_m.toFixed(2)} m physical`);
  // iwer grants bounded-floor but gives no boundsGeometry: the page's room, aligned at the start mark.
  assert.equal(xr.alignedBy, 'start-mark');
  await shot(page, 'xr-walk');

  // (a) Every frame: the viewer pose in the offset space is the core's virtual pose.
  let worstPos = 0, worstDeg = 0;
  for (const r of rec) {
    const [vx, , vz] = r.viewer.position;
    worstPos = Math.max(worstPos, Math.abs(vx - r.virt[0]), Math.abs(-vz - r.virt[1]));
    worstDeg = Math.max(worstDeg, Math.abs(wrap(yawOf(r.viewer.orientation) - r.heading)) * 180 / Math.PI);
  }
  t.diagnostic(`(a) over ${rec.length} frames: worst ${(worstPos * 1000).toFixed(4)} mm, ${worstDeg.toFixed(5)} deg`);
  assert.ok(rec.length > WALK_M / DT, `${rec.length} frames`);
  assert.ok(worstPos < 1e-3 && worstDeg < 0.05, `${worstPos} m, ${worstDeg} deg`);

  // (b) Walking, outside resets: the world turns g_C per metre, 1/7.5 rad = 7.64 deg.
  let turned = 0, metres = 0;
  for (let i = 1; i < rec.length; i++) {
    const a = rec[i - 1], b = rec[i];
    if (a.reset !== 'none' || b.reset !== 'none') continue;
    metres += Math.hypot(b.head[0] - a.head[0], b.head[1] - a.head[1]);
    turned += Math.abs(wrap((b.heading - b.head[2]) - (a.heading - a.head[2])));
  }
  const perM = turned / metres * 180 / Math.PI;
  t.diagnostic(`(b) ${perM.toFixed(4)} deg per metre over ${metres.toFixed(2)} m walked`);
  assert.ok(metres > 15, `${metres} m`);
  assert.ok(Math.abs(perM - 180 / Math.PI / 7.5) < 0.01, `${perM} deg/m`);

  // (c) Every reset: the prompt before the buffer, then 2:1 done by the end of the 180 with
  // the virtual heading it began at.
  const dues = rec.map((r, i) => [r, i]).filter(([r]) => r.reset === 'due');
  assert.ok(dues.length >= 1, 'the walk met a wall');
  for (const [due, i] of dues) {
    const d = wallDistance([due.head[0], due.head[1]], xr.room.polygon);
    assert.ok(d > xr.buffer, `prompt at ${d} m from the wall, buffer ${xr.buffer}`);
    assert.match(due.panel, /stop, and turn on the spot/);
    const doneAt = rec.findIndex((r, k) => k > i && r.reset === 'done');
    assert.ok(doneAt > i, 'the reset completes');
    const done = rec[doneAt];
    const physTurn = Math.abs(wrap(done.head[2] - due.head[2])) * 180 / Math.PI;
    t.diagnostic(`(c) prompt ${(d - xr.buffer).toFixed(3)} m before the buffer; done ${doneAt - i} frames later, ${physTurn.toFixed(1)} deg turned; virtual heading ${due.heading} -> ${done.heading}`);
    assert.ok(doneAt - i <= 91, `done ${doneAt - i} frames after the prompt (the 180 takes 90)`);
    assert.ok(physTurn > 175, `${physTurn} deg`);
    assert.ok(Math.abs(wrap(done.heading - due.heading)) < 1e-5, `${due.heading} -> ${done.heading}`);
    // Half way through the person's turn the view has turned a half circle (2:1).
    const viewTurn = Math.abs(wrap(rec[i + 45].heading - due.heading)) * 180 / Math.PI;
    assert.ok(viewTurn > 170, `view turned ${viewTurn} deg at the person's 90`);
  }
  assert.equal(await page.evaluate(() => window.rdwXrHook.extraTurnFrames), 0);

  // The boundary shows only within 0.5 m of a wall (this walk's resets keep 0.6 m; the
  // next test walks closer).
  const dist = (r) => wallDistance([r.head[0], r.head[1]], xr.room.polygon);
  assert.ok(rec.every((r) => (dist(r) < 0.499) === (r.boundary > 0)), 'the boundary shows exactly within 0.5 m');

  // The experimenter's view: the live counter on the page.
  assert.match(await page.textContent('#xr-live'), /headset: resets \d+/);

  // (d) The session ends (the emulator's canvas leaves the page); the logs through the
  // page's buttons; the JSON one replays in a fresh session.
  await page.evaluate(() => window.rdwPage.xr().session.end());
  await page.waitForFunction(() => window.rdwPage.xr().ended);
  const grab = async (id) => {
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click(id)]);
    const path = await dl.path();
    return { name: dl.suggestedFilename(), text: await readFile(path, 'utf8'), path };
  };
  const json = await grab('#xr-log-json');
  const csv = await grab('#xr-log-csv');
  const track = await grab('#xr-track');
  assert.match(csv.text, /^# rdw-session\/1\n/);
  assert.ok(track.text.trim().split('\n').length > (WALK_M / 0.1) * 0.9, 'a point per decision');
  const replay = await page.evaluate(async ({ text, scenario }) => {
    const rdw = await import('./pkg/rdw_web.js');
    const log = JSON.parse(text);
    const fresh = new rdw.XrSession(scenario, undefined, undefined, undefined);
    let frames = 0, resets = 0;
    for (const [i, r] of log.rows.entries()) {
      if (r.event === 'resync') fresh.resync(r.t, r.x, r.z, r.yaw);
      else if (r.event === 'target') fresh.setTarget(r.x ?? undefined, r.z ?? undefined);
      else {
        const f = fresh.update(r.t, r.x, r.z, r.yaw);
        if (JSON.stringify(f) !== JSON.stringify(r.frame)) return { first: i, logged: r.frame, replayed: f };
        frames++;
        if (f.reset === 'due') resets++;
      }
    }
    fresh.free();
    return { frames, resets };
  }, { text: json.text, scenario: JSON.stringify(s) });
  t.diagnostic(`(d) replayed ${replay.frames} frames, ${replay.resets} resets: ${replay.first === undefined ? 'the same' : JSON.stringify(replay)}`);
  assert.equal(replay.first, undefined, JSON.stringify(replay));
  // The log holds every frame up to the session's end, the walk's and the few after it.
  const end = await page.evaluate(() => ({ frames: window.rdwPage.xr().frames, resets: window.rdwPage.xr().core.counts().resets }));
  assert.ok(replay.frames >= rec.length && replay.frames === end.frames, `${replay.frames} replayed, ${rec.length} walked, ${end.frames} in all`);
  assert.equal(replay.resets, end.resets);
  assert.equal(replay.resets, dues.length);
  // The native core too: `rdw replay-session` (RDW_BIN, which `cargo xtask test` builds).
  const r = spawnSync(rdwBin(), ['replay-session', json.path], { encoding: 'utf8' });
  t.diagnostic(`native replay: exit ${r.status} ${r.stdout.trim()}`);
  assert.equal(r.status, 0, r.stderr);
  assert.deepEqual(pageErrors(errors), []);
  await page.close();
});

test('a headset\'s bounds become the room, and its recenter re-anchors without a jump', async (t) => {
  const errors = [];
  const probe = await open(ctx, server.url, errors);
  const s = await probe.evaluate(() => window.rdwPage.scenario());
  await probe.close();
  s.reset_buffer = 0.3;
  const page = await ctx.newPage();
  await page.setViewportSize({ width: 640, height: 400 });
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  // iwer gives bounded-floor no boundsGeometry: this one reports a 6 x 5 m rectangle,
  // clockwise seen from above as WebXR's (x, z) go, the way a browser may.
  await installHeadset(page);
  await page.addInitScript(() => {
    const w = /** @type {any} */ (window);
    const orig = w.XRSession.prototype.requestReferenceSpace;
    w.XRSession.prototype.requestReferenceSpace = async function (type) {
      const space = await orig.call(this, type);
      if (type === 'bounded-floor') {
        const pts = [[-3, -2.5], [3, -2.5], [3, 2.5], [-3, 2.5]].map(([x, z]) => ({ x, y: 0, z, w: 1 }));
        Object.defineProperty(space, 'boundsGeometry', { value: pts });
      }
      return space;
    };
  });
  await page.goto(`${server.url}#s=${encodeURIComponent(JSON.stringify(s))}`);
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 60000 });
  await page.waitForSelector('#xr-enter:not([hidden])');
  await page.evaluate(() => {
    const w = /** @type {any} */ (window), dev = w.__xrDevice;
    // Walks along the device's own x from wherever it is (a recenter moves it).
    w.rdwXrHook = {
      rec: [], time: (k) => k / 90,
      after(last) { this.rec.push({ t: last.t, head: last.head, virt: last.frame.virt_pos, heading: last.frame.virt_heading }); dev.position.set(dev.position.x + 0.5 / 90, 1.6, dev.position.z); },
    };
  });
  // A second tab of the page follows the session through its BroadcastChannel.
  const follower = await open(ctx, server.url, errors);
  await page.bringToFront(); // the emulator's frames follow the visible tab's animation frames
  await page.click('#xr-enter');
  await page.waitForFunction(() => (window.rdwPage.xr()?.frames ?? 0) > 60);
  await follower.waitForFunction(() => !document.getElementById('xr-live').hidden, null, { timeout: 20000 });
  assert.match(await follower.textContent('#xr-live'), /headset: resets \d+ · .* walked [\d.]+ m physical/);
  await follower.close();
  const room = await page.evaluate(() => ({ polygon: window.rdwPage.scenario().room.polygon, alignedBy: window.rdwPage.xr().alignedBy }));
  assert.equal(room.alignedBy, 'bounds');
  // The room's frame is WebXR's (x, -z), counter-clockwise.
  const poly = room.polygon;
  let area = 0;
  for (let i = 0; i < poly.length; i++) area += poly[i][0] * poly[(i + 1) % poly.length][1] - poly[(i + 1) % poly.length][0] * poly[i][1];
  assert.ok(area > 0, JSON.stringify(poly));
  assert.ok(Math.abs(area / 2 - 30) < 1e-3, `${area / 2} m2`);
  // The head is where WebXR says it is, in the room's frame.
  const h = await page.evaluate(() => { const l = window.rdwPage.xr().last; return { head: l.head, p: window.__xrDevice.position }; });
  assert.ok(Math.abs(h.head[1]) < 1e-6, JSON.stringify(h));
  // Recenter: the floor space's origin moves to the head; the virtual pose does not jump.
  const before = await page.evaluate(() => window.rdwXrHook.rec.length);
  await page.evaluate(() => window.__xrDevice.recenter());
  await page.waitForFunction((n) => window.rdwXrHook.rec.length > n + 30, before);
  const rec = await page.evaluate(() => window.rdwXrHook.rec);
  let jump = 0;
  for (let i = before; i < rec.length; i++) jump = Math.max(jump, Math.hypot(rec[i].virt[0] - rec[i - 1].virt[0], rec[i].virt[1] - rec[i - 1].virt[1]));
  t.diagnostic(`largest virtual step across the recenter: ${(jump * 1000).toFixed(2)} mm (a frame walks 5.6 mm)`);
  assert.ok(jump < 0.01, `${jump} m`);
  // Walking on toward the wall at x = 3 (buffer 0.3 m): the boundary fades in within 0.5 m.
  await page.waitForFunction(() => window.rdwPage.xr().last.boundary > 0, null, { timeout: 60000 });
  const near = await page.evaluate(() => window.rdwPage.xr().last);
  const d = wallDistance([near.head[0], near.head[1]], poly);
  t.diagnostic(`boundary first shown at ${d.toFixed(3)} m from the wall, alpha ${near.boundary.toFixed(3)}`);
  assert.ok(d < 0.5 && d > 0.45, `${d} m`);
  assert.ok(Math.abs(near.boundary - (1 - d / 0.5)) < 1e-3, `${near.boundary}`);
  const log = JSON.parse(await page.evaluate(() => window.rdwPage.xr().core.logJson()));
  assert.ok(log.rows.some((r) => r.event === 'resync'), 'the log keeps the resync');
  await page.evaluate(() => window.rdwPage.xr().session.end());
  await page.waitForFunction(() => window.rdwPage.xr().ended);
  assert.match(await page.textContent('#xr-status'), /VR ended/);
  assert.deepEqual(pageErrors(errors), []);
  await page.close();
});
