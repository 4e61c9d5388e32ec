// One RL decision in wasm, in headless chromium, in one run: the page's observation (60 rays)
// and the forward pass of models/rl-curvature.onnx timed apart over the same 20,000 poses, as
// `rl:` runs it (rdw_policy::mlp) and in tract, and onnxruntime-web (wasm backend, one thread)
// on exactly those observations, same model, same browser. A measurement, not a test: onnxruntime-web is fetched only for it
// (`npm install --no-save onnxruntime-web` in tests/e2e; without it that row is skipped).
// Usage: node tests/e2e/measure-decision.mjs [--n 20000] (after `cargo xtask web`).
import { existsSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { serve, browser, open } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const n = Number(process.argv[process.argv.indexOf('--n') + 1]) || 20000;
const ORT = join(here, 'node_modules/onnxruntime-web/dist');
const model = await readFile(join(here, '../../models/rl-curvature.onnx'));

const server = await serve();
const ctx = await browser();
const errors = [];
try {
  const p = await open(ctx, server.url, errors);
  if (existsSync(ORT)) {
    await p.route('**/ort/**', (route) => {
      const file = join(ORT, new URL(route.request().url()).pathname.split('/ort/')[1]);
      const type = file.endsWith('.wasm') ? 'application/wasm' : 'text/javascript';
      return readFile(file).then((body) => route.fulfill({ body, contentType: type }), () => route.fulfill({ status: 404 }));
    });
  }
  const r = await p.evaluate(async ({ bytes, n, ort }) => {
    const rdw = await import('./pkg/rdw_web.js');
    rdw.addModel('bench-curvature', new Uint8Array(bytes));
    rdw.timeDecisionParts('bench-curvature', 3000); // warm the wasm tiers up
    rdw.timeDecisionParts('bench-curvature', 3000, true);
    const ours = rdw.timeDecisionParts('bench-curvature', n);
    const tract = rdw.timeDecisionParts('bench-curvature', n, true);
    const whole = rdw.timeDecision('bench-curvature', n);
    const wholeTract = rdw.timeDecision('bench-curvature', n, true);
    const out = { observe_us: ours.observe_us, forward_us: ours.forward_us, engine: ours.engine, tract_us: tract.forward_us, decision_us: whole, decision_tract_us: wholeTract };
    if (ort) {
      const m = await import('/ort/ort.wasm.min.mjs');
      m.env.wasm.numThreads = 1;
      m.env.wasm.wasmPaths = '/ort/';
      const s = await m.InferenceSession.create(new Uint8Array(bytes), { executionProviders: ['wasm'] });
      const obs = ours.observations;
      const run = async (k) => {
        const feeds = { obs_0: new m.Tensor('float32', obs.subarray(k * 64, k * 64 + 64), [1, 64]) };
        return (await s.run(feeds, ['deterministic_continuous_actions'])).deterministic_continuous_actions.data[0];
      };
      for (let k = 0; k < 3000; k++) await run(k % n);
      const t = performance.now();
      let acc = 0;
      for (let k = 0; k < n; k++) acc += await run(k);
      out.ort_forward_us = Number.isFinite(acc) ? (performance.now() - t) * 1000 / n : NaN;
      out.ort_version = m.env.versions?.web ?? '';
    }
    return out;
  }, { bytes: [...model], n, ort: existsSync(ORT) });
  console.log(`headless chromium, models/rl-curvature.onnx, ${n} poses of the default scenario`);
  console.log(`  observe (60 rays), wasm:        ${r.observe_us.toFixed(2)} us (goal: whole decision <= 15 us)`);
  console.log(`  forward pass, rl: (${r.engine}):   ${r.forward_us.toFixed(2)} us`);
  console.log(`  forward pass, tract in wasm:    ${r.tract_us.toFixed(2)} us`);
  console.log(`  whole decision, rl: (${r.engine}): ${r.decision_us.toFixed(2)} us`);
  console.log(`  whole decision, tract:          ${r.decision_tract_us.toFixed(2)} us`);
  if (r.ort_forward_us !== undefined) {
    console.log(`  forward pass, onnxruntime-web ${r.ort_version} (wasm, 1 thread): ${r.ort_forward_us.toFixed(2)} us`);
    console.log(`  rl: (${r.engine}) vs onnxruntime-web: ${(r.ort_forward_us / r.forward_us).toFixed(2)}x faster (goal >= 3x); tract ${(r.ort_forward_us / r.tract_us).toFixed(2)}x`);
  } else {
    console.log('  onnxruntime-web: not installed (npm install --no-save onnxruntime-web in tests/e2e)');
  }
  if (errors.length) console.log(`page errors: ${errors.join('; ')}`);
} finally {
  await ctx.close();
  await server.close();
}
