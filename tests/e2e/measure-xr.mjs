// The VR mode's frame cost with an emulated headset (xr-harness.mjs, npm `iwer`): the driven
// step (`XrSession.update`, the controller's decisions included; "your controller" posts its
// context to its worker) and, measured apart, the render of both eyes (WebGL2, software-
// rendered by SwiftShader here; CPU time of the calls, and once with gl.finish so that the
// GPU's work is inside it, in a 1832 x 960 layer), over a scripted walk (20 m, or
// RDW_XR_WALK_M) of 1/90 s frames on the paper's 15 x 15 m room. performance.now() counts
// in 0.1 ms steps here (no cross-origin isolation). Usage: node tests/e2e/measure-xr.mjs
// (after `cargo xtask web`).
import { serve, browser, open } from './harness.mjs';
import { person, openXr, quantiles, pageErrors } from './xr-harness.mjs';

const WALK_M = Number(process.env.RDW_XR_WALK_M || 20);
const server = await serve();
const ctx = await browser();
const ms = (v) => `${v.toFixed(3)} ms`;

async function measure(label, controller, code = null, { size = null, finish = false, walk = WALK_M } = {}) {
  const errors = [];
  const probe = await open(ctx, server.url, errors);
  const s = await probe.evaluate(() => window.rdwPage.scenario());
  await probe.close();
  if (controller) s.controller = controller;
  const page = await openXr(ctx, server.url, s, errors);
  if (code) {
    await page.fill('#js-code', code);
    await page.click('#js-run');
    await page.waitForFunction(() => window.rdwPage.userController().running, null, { timeout: 30000 });
  }
  if (size) await page.setViewportSize({ width: size[0], height: size[1] });
  await page.evaluate(person, { walk, dt: 1 / 90 });
  if (finish) await page.evaluate(() => { window.rdwXrHook.finish = true; });
  await page.click('#xr-enter');
  await page.waitForFunction(() => window.rdwXrHook.done || (window.rdwPage.xr()?.error ?? null), null, { timeout: 600000, polling: 500 });
  const r = await page.evaluate(() => {
    const x = window.rdwPage.xr();
    return { step: x.stepMs, draw: x.drawMs, error: x.error, late: x.core.isLate(), counts: x.core.counts(), size: [x.session.renderState.baseLayer.framebufferWidth, x.session.renderState.baseLayer.framebufferHeight] };
  });
  await page.close();
  if (r.error || pageErrors(errors).length) throw new Error(`${label}: ${r.error ?? pageErrors(errors).join('; ')}`);
  const st = quantiles(r.step), dr = quantiles(r.draw);
  console.log(`${label}${r.late ? ' (one decision late, in its worker)' : ''}: step median ${ms(st.median)}, p95 ${ms(st.p95)} over ${st.n} frames (${r.counts.resets} resets); render median ${ms(dr.median)}, p95 ${ms(dr.p95)} (${r.size[0]} x ${r.size[1]} px, both eyes)`);
}

try {
  const s2c = await (async () => {
    const errors = [];
    const p = await open(ctx, server.url, errors);
    const code = await p.evaluate(async () => (await import('./user-templates.js')).TEMPLATES.find((t) => /s2c|centre|center/i.test(t.name))?.code ?? null);
    await p.close();
    return code;
  })();
  await measure('heuristic (the default scenario\'s controller)', null);
  await measure('RL curvature (rl:rl-curvature, ACTG and T2F)', { translation: 'actg', reset: 't2f', curvature: 'rl:rl-curvature' });
  await measure('the render with the GPU work (gl.finish), heuristic', null, null, { size: [1832, 960], finish: true, walk: 5 });
  if (s2c) await measure('your controller (the S2C template, JavaScript)', null, s2c);
  else console.log('your controller: no S2C template found in user-templates.js');
} finally {
  await ctx.close();
  await server.close();
}
