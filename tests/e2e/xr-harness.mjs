// The VR tests' emulated headset: Meta's WebXR runtime (npm `iwer`, a Quest 3) injected into
// the page before its scripts (the shipped page never carries it), and a scripted person.
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { existsSync } from 'node:fs';
import { WWW } from './harness.mjs';

const require = createRequire(import.meta.url);
export const IWER = join(dirname(require.resolve('iwer/package.json')), 'build/iwer.min.js');

/** Without the training worker's module (`cargo xtask run` builds it after the page) its
 * fetch fails; that is no error of the VR mode. */
const trainBuilt = () => existsSync(join(WWW, 'pkg-train/rdw_train_web_bg.wasm'));

/** The page's errors as a test counts them: a failed load is counted by its address
 * (`openXr`'s responses), and the training module's only when it is built. */
export const pageErrors = (errors) => errors.filter((e) => !/Failed to load resource/.test(e) || trainBuilt());

/** Injects the emulated headset into `page` before its scripts: iwer's Quest 3 as
 * `window.__xrDevice`, with iwer 2.5's offset reference spaces mended. */
export async function installHeadset(page) {
  await page.addInitScript({ path: IWER });
  await page.addInitScript(() => {
    const w = /** @type {any} */ (window);
    const d = new w.IWER.XRDevice(w.IWER.metaQuest3);
    d.installRuntime({ forceInstall: true });
    w.__xrDevice = d;
    // iwer 2.5 keeps getOffsetReferenceSpace's XRRigidTransform as if it were its matrix
    // (mat4.clone of the object), so the offset is lost: given its matrix, it holds.
    const offset = w.XRReferenceSpace.prototype.getOffsetReferenceSpace;
    w.XRReferenceSpace.prototype.getOffsetReferenceSpace = function (t) { return offset.call(this, t && t.matrix ? t.matrix : t); };
  });
}

/**
 * Opens the page on scenario `s` with the emulated headset (`window.__xrDevice`), in a small
 * window (the emulator's layer is the window's size: software rendering keeps up); errors
 * go to `errors`.
 */
export async function openXr(ctx, url, s, errors) {
  const page = await ctx.newPage();
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  page.on('response', (r) => { if (r.status() >= 400 && (trainBuilt() || !r.url().includes('/pkg-train/'))) errors.push(`HTTP ${r.status()} ${r.url()}`); });
  await page.setViewportSize({ width: 640, height: 400 });
  await installHeadset(page);
  await page.goto(`${url}#s=${encodeURIComponent(JSON.stringify(s))}`);
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 60000 });
  await page.waitForSelector('#xr-enter:not([hidden])', { timeout: 10000 });
  return page;
}

/**
 * The scripted person, installed in the page as `window.rdwXrHook` and run after each XR
 * frame: walks legs of up to 5 m (`walk` m in all) at 1 m/s, `dt` s a frame, turning 90
 * degrees on the spot between legs (left, right, ...), and at a reset prompt stops and turns
 * 180 degrees (2 degrees a frame) the way the prompt says, then walks on. The pose it sets
 * is the next frame's.
 */
export function person({ walk, dt }) {
  const dev = /** @type {any} */ (window).__xrDevice;
  const legs = [];
  for (let left = walk, i = 0; left > 1e-9; i++) {
    const d = Math.min(5, left);
    legs.push(['walk', d]);
    left -= d;
    if (left > 1e-9) legs.push(['turn', (i % 2 ? -1 : 1) * Math.PI / 2]);
  }
  let leg = 0, rest = legs[0][1], x = 0, z = 0, ry = 0;
  let resetTurn = null; // radians still to turn of the scripted 180
  const rec = [];
  const hook = {
    rec, done: false, extraTurnFrames: 0, walked: 0,
    time: (k) => k * dt,
    after(last) {
      const f = last.frame;
      rec.push({
        t: last.t, head: last.head, virt: f.virt_pos, heading: f.virt_heading, reset: f.reset, turn: f.reset_turn,
        gc: f.gains.curvature, viewer: last.viewer, panel: last.panel, boundary: last.boundary, decision: f.decision,
      });
      if (hook.done) return;
      if (resetTurn === null && f.reset === 'due') resetTurn = Math.sign(f.reset_turn || 1) * Math.PI;
      if (resetTurn !== null) {
        const s = Math.sign(resetTurn) * Math.min(Math.PI / 90, Math.abs(resetTurn));
        ry += s;
        resetTurn -= s;
        if (Math.abs(resetTurn) < 1e-12) resetTurn = null;
      } else if (f.reset === 'turning') {
        // The scripted turn is over and the reset not: on toward its target (counted).
        ry += Math.sign(f.reset_turn) * Math.PI / 90;
        hook.extraTurnFrames++;
      } else if (leg < legs.length) {
        const [kind, amount] = legs[leg];
        if (kind === 'walk') {
          const d = Math.min(dt, rest);
          x += -Math.sin(ry) * d;
          z += -Math.cos(ry) * d;
          rest -= d;
          hook.walked += d;
        } else {
          const s = Math.sign(amount) * Math.min(Math.PI / 180, rest);
          ry += s;
          rest -= Math.abs(s);
        }
        if (rest < 1e-9) {
          leg++;
          if (leg < legs.length) rest = Math.abs(legs[leg][1]);
          else hook.done = true;
        }
      }
      dev.position.set(x, 1.6, z);
      dev.quaternion.set(0, Math.sin(ry / 2), 0, Math.cos(ry / 2));
    },
  };
  /** @type {any} */ (window).rdwXrHook = hook;
}

/** Median and 95th percentile of a list of numbers. */
export function quantiles(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  return { n: s.length, median: q(0.5), p95: q(0.95) };
}
