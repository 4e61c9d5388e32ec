// Measures the page's own work per animation frame (step, draw, counters, plots; Performance
// API) in race mode with 4 lanes, 10,000-point trails and the reset heat map on, and prints
// the median and the 95th percentile (the budget: 8 ms at the 95th percentile) of
// the 12 s after a 2 s warm-up, and of the whole 14 s.
// Usage: node tests/e2e/measure-frame.mjs [--steps N] [--no-heat] [--renderer auto|2d|webgl]
// (N steps per frame, default 10), after
// `cargo xtask web`.
import { serve, browser, sleep } from './harness.mjs';

const at = process.argv.indexOf('--steps');
const steps = at > 0 ? Number(process.argv[at + 1]) : 10;
const heat = !process.argv.includes('--no-heat');
const r = process.argv.indexOf('--renderer');
const renderer = r > 0 ? process.argv[r + 1] : 'auto';
const server = await serve();
const ctx = await browser();
const p = await ctx.newPage();
await p.goto(`${server.url}?renderer=${renderer}`);
await p.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 60000 });
await p.selectOption('#race-n', '4');
await p.check('#race');
await p.waitForFunction(() => window.rdwPage.race && window.rdwPage.stats().length === 4);
if (heat) await p.check('#heat');
await p.evaluate((n) => { const s = document.getElementById('speed'); s.value = String(Math.log10(n)); s.dispatchEvent(new Event('input')); }, steps);
// Trails full: 10,000 points each.
await p.evaluate(() => window.rdwPage.step(10500));
// The first 2 s after that jump (the first drawings of full trails, the JIT) are the warm-up:
// reported apart, the steady state after it.
await sleep(2000);
const warm = (await p.evaluate(() => window.rdwPage.frameWork())).length;
await sleep(12000);
const all = await p.evaluate(() => window.rdwPage.frameWork());
// The page keeps its last 600 frames: below that the warm-up's are the first `warm`; at
// 600 (over 43 fps) the oldest are gone, and the last 12 of the 14 s are 6/7 of them.
const w = (all.length < 600 ? all.slice(warm) : all.slice(-Math.round((600 * 12) / 14))).sort((a, b) => a - b);
const withWarm = [...all].sort((a, b) => a - b);
const q = (f, v = w) => v[Math.min(v.length - 1, Math.floor(f * v.length))];
const parts = (await p.evaluate(() => window.rdwPage.frameParts())).slice(-w.length);
const med = (k) => { const v = parts.map((x) => x[k]).sort((a, b) => a - b); return v[v.length >> 1].toFixed(2); };
const backend = await p.textContent('#backend');
console.log(`page work per frame, race 4 lanes, 10,000-point trails, heat map ${heat ? 'on' : 'off'}, ${steps} steps/frame, ${backend}: median ${q(0.5).toFixed(2)} ms, 95th percentile ${q(0.95).toFixed(2)} ms over ${w.length} frames after a 2 s warm-up (budget 8 ms); medians of its parts: step ${med(0)}, views ${med(1)}, counters and plots ${med(2)} ms; with the warm-up: median ${q(0.5, withWarm).toFixed(2)}, 95th percentile ${q(0.95, withWarm).toFixed(2)} ms over ${withWarm.length} frames`);
await ctx.close();
await server.close();
