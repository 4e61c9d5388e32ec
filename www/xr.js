// @ts-check
// The VR mode (imported when "enter VR" is pressed): the page's scenario walked by a person in
// a headset. Each XR frame reads the head in the floor space, steps the driven core
// (`rdw.XrSession`, the core's `Session`), and draws the virtual world from
// `room.getOffsetReferenceSpace(new XRRigidTransform(...))`, made afresh from the core's world
// transform. The room is the browser's `boundsGeometry` (bounded-floor) where it gives one;
// otherwise the page's room, aligned by standing on its start mark facing its arrow when VR
// begins. Resets prompt in the headset; the page's views show the live user (xr-view.js),
// and other tabs follow through a BroadcastChannel.
import * as rdw from './pkg/rdw_web.js';
import { st, edit } from './state.js';
import { say, errText } from './messages.js';
import { download } from './download.js';
import { XrRenderer } from './xr-gl.js';
import { showLive, endLive } from './xr-view.js';
import { CHANNEL } from './xr-button.js';
import { $ } from './dom.js';

/**
 * The VR session's state (`st.xr`, and `window.rdwXr` for the tests).
 * @typedef {object} XrState
 * @property {any} session XRSession
 * @property {rdw.XrSession} core
 * @property {any} base the floor space (bounded-floor or local-floor)
 * @property {any} room the room's space: the base seen in the room's frame
 * @property {'bounded-floor' | 'local-floor'} spaceType
 * @property {'bounds' | 'start-mark'} alignedBy
 * @property {number} frames
 * @property {number | null} t0
 * @property {any} last the last frame: `{t, head: [x, z, yaw], frame, viewer: {position, orientation}}`
 * @property {boolean} resync a reference-space reset is to be taken up
 * @property {string | null} error the first error of the walk, if any
 * @property {number[]} stepMs the driven step's time (ms) of each frame (the last 10,000)
 * @property {number[]} drawMs the render's time (ms) of each frame (the last 10,000)
 * @property {boolean} ended
 */

/** Room yaw (CCW from +x seen from above) of a WebXR orientation (its forward, -z, about y). */
export function yawOf(q) {
  // forward = q (0, 0, -1)
  const fx = -2 * (q.x * q.z + q.w * q.y), fz = -(1 - 2 * (q.x * q.x + q.y * q.y));
  // WebXR (x, -z) is the room's (x, z).
  return Math.atan2(-fz, fx);
}

/**
 * A WebXR bounds polygon ({x, z} points in the floor space) as a counter-clockwise room
 * outline in the room's frame (x, -z); today's browsers report a rectangle.
 * @returns {[number, number][]}
 */
export function roomOfBounds(points) {
  const pts = [...points].map((p) => /** @type {[number, number]} */ ([p.x, -p.z]));
  let area = 0;
  for (let i = 0; i < pts.length; i++) { const a = pts[i], b = pts[(i + 1) % pts.length]; area += a[0] * b[1] - b[0] * a[1]; }
  return area < 0 ? pts.reverse() : pts;
}

const rigid = (o) => new /** @type {any} */ (window).XRRigidTransform({ x: o[0], y: o[1], z: o[2] }, { x: o[3], y: o[4], z: o[5], w: o[6] });
const keep = (list, v) => { list.push(v); if (list.length > 10000) list.shift(); };

/** The scenario with the browser's bounds as its room, if it gives them (else null). */
function boundsRoom(base) {
  const g = base.boundsGeometry;
  if (!g || g.length < 3) return null;
  return roomOfBounds(g);
}

/** The prompt's lines while a reset is due or turning. */
function resetLines(f) {
  const turn = f.reset_turn ?? 0;
  const way = turn >= 0 ? 'to your left' : 'to your right';
  return [`stop, and turn on the spot ${turn >= 0 ? '⟲' : '⟳'}`, `${way}: ${Math.abs(turn * 180 / Math.PI).toFixed(0)}° to go`];
}

/**
 * Runs a granted immersive-vr session to its end.
 * @param {any} session XRSession
 */
export async function run(session) {
  const canvas = document.createElement('canvas');
  const gl = /** @type {WebGL2RenderingContext} */ (canvas.getContext('webgl2', { xrCompatible: true, antialias: true }));
  if (!gl) throw new Error('no WebGL2 for the headset');
  const XRWebGLLayer = /** @type {any} */ (window).XRWebGLLayer;
  await session.updateRenderState({ baseLayer: new XRWebGLLayer(session, gl) });
  /** @type {'bounded-floor' | 'local-floor'} */
  let spaceType = 'bounded-floor';
  let base;
  try { base = await session.requestReferenceSpace('bounded-floor'); } catch (_) { spaceType = 'local-floor'; base = await session.requestReferenceSpace('local-floor'); }
  const bounds = spaceType === 'bounded-floor' ? boundsRoom(base) : null;
  let fromBounds = false;
  if (bounds) {
    // The browser's own room replaces the page's (its obstacles stay if they fit).
    fromBounds = edit((pg) => pg.setOutline(false, bounds, JSON.parse(pg.scenarioJson()).obstacles.fixed), { what: 'the headset\'s room' });
    if (!fromBounds) say('VR: the headset\'s room does not walk; using the page\'s room, aligned by the start mark', 'error');
  }
  st.playing = false; // the page's simulated lanes wait; the views show the person
  const core = st.user.running && st.user.code ? await userSession(st.user.code) : new rdw.XrSession(st.pg.scenarioJson(), undefined, undefined, undefined);
  /** @type {XrState} */
  const xr = {
    session, core, base, room: null, spaceType, alignedBy: fromBounds ? 'bounds' : 'start-mark', frames: 0, t0: null, last: null,
    resync: false, error: null, stepMs: [], drawMs: [], ended: false,
  };
  st.xr = xr;
  const renderer = new XrRenderer(gl, core.room(), core.layout());
  const channel = typeof BroadcastChannel === 'function' ? new BroadcastChannel(CHANNEL) : null;
  base.addEventListener('reset', () => { xr.resync = true; });
  wireLogButtons(core);
  $('xr-status').textContent = `in VR (${spaceType}, room ${xr.alignedBy === 'bounds' ? 'from the headset\'s bounds' : 'aligned at the start mark'})`;
  session.addEventListener('end', () => {
    xr.ended = true;
    vrWorker?.terminate();
    vrWorker = null;
    channel?.close();
    endLive();
    $('xr-status').textContent = `VR ended after ${xr.frames} frames; the logs stay until the next session`;
  });

  /**
   * The room's space: the base seen so that the head, at `pos`/`yaw` in the base, is at room
   * pose `at` ([x, z, heading]): the start mark when VR begins, the last pose after a reset
   * of the base (a recenter moves the origin, not the person).
   */
  const align = (pos, yaw, at) => {
    // room = R(rot) local + (tx, tz), local being WebXR's (x, -z).
    const rot = at[2] - yaw, c = Math.cos(rot), s = Math.sin(rot);
    const lx = pos.x, lz = -pos.z;
    const tx = at[0] - (c * lx - s * lz), tz = at[1] - (s * lx + c * lz);
    xr.room = base.getOffsetReferenceSpace(rigid(rdw.XrSession.offsetOf(rot, tx, tz)));
  };

  const onFrame = (time, frame) => {
    if (xr.ended) return;
    session.requestAnimationFrame(onFrame);
    try {
      const hook = /** @type {any} */ (window).rdwXrHook;
      if (!xr.room || xr.resync) {
        const p0 = frame.getViewerPose(base);
        if (!p0) return; // tracking not yet there
        const at = xr.resync && xr.last ? xr.last.head : null;
        if (at) align(p0.transform.position, yawOf(p0.transform.orientation), at);
        else if (xr.alignedBy === 'bounds') xr.room = base;
        else align(p0.transform.position, yawOf(p0.transform.orientation), core.start());
      }
      const head = frame.getViewerPose(xr.room);
      if (!head) return; // tracking lost: the core waits (a gap over 5 s needs a resync)
      xr.t0 ??= time;
      // The test's clock (its scripted 1/90 s per frame), else the frame's own time.
      const t = hook?.time ? hook.time(xr.frames) : (time - xr.t0) / 1000;
      const hp = head.transform.position, yaw = yawOf(head.transform.orientation);
      const s0 = performance.now();
      if (xr.resync) { core.resync(t, hp.x, -hp.z, yaw); xr.resync = false; }
      const f = core.update(t, hp.x, -hp.z, yaw);
      keep(xr.stepMs, performance.now() - s0);
      // Built afresh each frame: the room's space seen through the core's world transform.
      const virt = xr.room.getOffsetReferenceSpace(rigid(core.webxrOffset()));
      const pose = frame.getViewerPose(virt);
      if (!pose) return;
      const tr = f.transform;
      const counts = core.counts();
      const resetting = f.reset === 'due' || f.reset === 'turning';
      renderer.setPanel(resetting
        ? { warn: true, text: resetLines(f) }
        : { warn: false, text: [`${counts.virtual_m.toFixed(1)} m walked`, `resets ${counts.resets}`] });
      const d0 = performance.now();
      // A measurement may ask for the GPU's work to be inside the render's time.
      renderer.finish = Boolean(hook?.finish);
      renderer.draw(frame.session.renderState.baseLayer, pose, {
        rotation: tr.rotation, tx: tr.translation[0], tz: tr.translation[1], head: [hp.x, -hp.z], virt: f.virt_pos, target: core.target(),
      });
      keep(xr.drawMs, performance.now() - d0);
      const vp = pose.transform.position, vq = pose.transform.orientation;
      xr.last = {
        t, head: [hp.x, -hp.z, yaw], frame: f, counts, boundary: renderer.boundaryShown, panel: renderer.panelText,
        viewer: { position: [vp.x, vp.y, vp.z], orientation: [vq.x, vq.y, vq.z, vq.w] },
      };
      xr.frames++;
      showLive(xr.last);
      if (channel && xr.frames % 9 === 0) channel.postMessage(xr.last);
      hook?.after?.(xr.last);
    } catch (e) {
      // Never uncaught, never stopping the walk: said once, the next frame tries again.
      const m = errText(e);
      if (xr.error !== m) { xr.error = m; say(`VR frame: ${m}`, 'error'); }
    }
  };
  session.requestAnimationFrame(onFrame);
}

/** "Your controller"'s worker of the VR session, ended with it. @type {Worker | null} */
let vrWorker = null;

/**
 * A session walked by "your controller": its code answers in a worker of its own, so each
 * decision posts its context there and applies the last answer (one decision late).
 * @param {string} code
 */
async function userSession(code) {
  const probe = new rdw.XrSession(st.pg.scenarioJson(), undefined, undefined, undefined);
  const room = probe.room();
  probe.free();
  const xs = room.polygon.map((p) => p[0]), zs = room.polygon.map((p) => p[1]);
  const bounds = [[Math.min(...xs), Math.min(...zs)], [Math.max(...xs), Math.max(...zs)]];
  const ctxRoom = { polygon: room.polygon, obstacles: room.obstacles, bounds, centre: [(bounds[0][0] + bounds[1][0]) / 2, (bounds[0][1] + bounds[1][1]) / 2] };
  const worker = new Worker('user-worker.js', { type: 'module' });
  vrWorker = worker;
  /** @type {boolean[]} */
  const has = await new Promise((ok, fail) => {
    worker.onmessage = (e) => (e.data.has ? ok(e.data.has) : fail(new Error(`your controller: ${e.data.error}`)));
    worker.onerror = () => fail(new Error('your controller: its worker did not start'));
    worker.postMessage({ vr: { code, room: ctxRoom } });
  });
  let core = null;
  let said = null;
  worker.onmessage = (e) => {
    try {
      if (e.data.answer) core.answer(e.data.answer[0], e.data.answer[1]);
      else if (e.data.error && e.data.error !== said) { said = e.data.error; say(`your controller (VR): ${said}`, 'error'); }
    } catch (err) { say(`your controller (VR): ${errText(err)}`, 'error'); }
  };
  const post = (kind, state) => worker.postMessage({ decide: [kind, state] });
  core = new rdw.XrSession(st.pg.scenarioJson(), post, new Uint8Array(has.map((h) => (h ? 1 : 0))), /\brays\b/.test(code));
  return core;
}

/** The log buttons read the session (the last one's, after it ended). */
function wireLogButtons(core) {
  const safe = (f) => () => { try { f(); } catch (e) { say(`log: ${errText(e)}`, 'error'); } };
  const stamp = () => new Date().toISOString().replace(/[:.]/g, '-').slice(0, 19);
  $('xr-log-csv').onclick = safe(() => download(`rdw-session-${stamp()}.csv`, core.logCsv(), 'text/csv'));
  $('xr-log-json').onclick = safe(() => download(`rdw-session-${stamp()}.json`, core.logJson(), 'application/json'));
  $('xr-track').onclick = safe(() => download(`user_virtual_positions-${stamp()}.csv`, core.virtualTrack(), 'text/csv'));
  for (const id of ['xr-log-csv', 'xr-log-json', 'xr-track']) $(id).disabled = false;
}
