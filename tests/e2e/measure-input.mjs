// Measures how fast the page handles input while "your controller" (the S2C template) races
// the lanes, a 2000 km benchmark and "rank for my room" run in workers (issue 12: input
// handled within 100 ms): 40 key presses (the speed keys, which the page handles), each
// event's delay from its time stamp to the page's handler (`performance.now() -
// event.timeStamp` in a capturing listener). Prints the median, the 95th percentile and the
// worst. Usage: node tests/e2e/measure-input.mjs, after `cargo xtask web`.
import { serve, browser, sleep } from './harness.mjs';

const server = await serve();
const ctx = await browser();
const p = await ctx.newPage();
const errors = [];
p.on('pageerror', (e) => errors.push(e.message));
await p.goto(server.url);
await p.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 60000 });
await p.selectOption('#js-template', '0');
await p.click('#js-run');
await p.waitForFunction(() => window.rdwPage.userController().running, null, { timeout: 20000 });
await p.fill('#bench-km', '2000');
await p.click('#bench');
const rank = p.evaluate(() => window.rdwPage.rankForRoom({ rows: null, paths: ['random'] }).then(() => 'done', (e) => String(e)));
rank.catch(() => {});
await sleep(1000);
await p.evaluate(() => { window.__lat = []; document.addEventListener('keydown', (e) => window.__lat.push(performance.now() - e.timeStamp), true); });
const busy = await p.evaluate(() => ({ yourControllerRuns: window.rdwPage.userController().running, benchmarkDoneBeforePresses: Boolean(window.rdwPage.lastBench) }));
for (let i = 0; i < 40; i++) {
  await p.keyboard.press(i % 2 ? 'ArrowUp' : 'ArrowDown');
  await sleep(150);
}
const lat = (await p.evaluate(() => window.__lat)).sort((a, b) => a - b);
const q = (f) => lat[Math.min(lat.length - 1, Math.floor(f * lat.length))];
console.log(`input delay with your controller, a benchmark and rank for my room running (${JSON.stringify(busy)}): median ${q(0.5).toFixed(1)} ms, 95th percentile ${q(0.95).toFixed(1)} ms, worst ${lat[lat.length - 1].toFixed(1)} ms over ${lat.length} key presses (goal 100 ms)${errors.length ? `; page errors: ${errors.join(' | ')}` : ''}`);
await ctx.close();
await server.close();

