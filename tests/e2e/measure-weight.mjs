// Page weight at first paint: every response the page has loaded when it draws its first
// frame, each gzipped at level 9 as a static host would serve it. What loads after it (the
// bundled models and the recorded walk, the code editor, the leaderboard, the training
// worker) is listed apart. Usage: node tests/e2e/measure-weight.mjs (after `cargo xtask web`).
import { gzipSync } from 'node:zlib';
import { serve, browser, sleep } from './harness.mjs';

const server = await serve();
const ctx = await browser();
const seen = [];
ctx.on('response', async (r) => {
  try { seen.push([new URL(r.url()).pathname, await r.body()]); } catch { /* redirects, aborted */ }
});
try {
  const page = await ctx.newPage();
  await page.goto(server.url);
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.firstDrawMs !== null, null, { timeout: 60000 });
  const first = seen.length;
  await page.waitForFunction(() => window.rdwPage.isReady, null, { timeout: 60000 });
  await sleep(500);
  const later = seen.slice(first).reduce((a, [, b]) => a + gzipSync(b, { level: 9 }).length, 0);
  console.log(`after the first frame: ${seen.length - first} files, ${(later / 1e6).toFixed(2)} MB gzip`);
  let raw = 0, gz = 0;
  const rows = seen.slice(0, first).map(([p, b]) => [p, b.length, gzipSync(b, { level: 9 }).length]).sort((a, b) => b[2] - a[2]);
  for (const [, r, g] of rows) { raw += r; gz += g; }
  console.log(`first paint: ${rows.length} files, ${(raw / 1e6).toFixed(2)} MB raw, ${(gz / 1e6).toFixed(2)} MB gzip (target <= 4 MB gzip)`);
  for (const [p, r, g] of rows.slice(0, 8)) console.log(`  ${p}: ${(g / 1e3).toFixed(0)} kB gzip (${(r / 1e3).toFixed(0)} kB raw)`);
} finally {
  await ctx.close();
  await server.close();
}
