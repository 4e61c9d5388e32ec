// Page weight at first paint: every response the page loads until it is ready and has drawn
// (plus one second), each gzipped at level 9 as a static host would serve it. What loads
// later (the code editor, models, walks, the leaderboard, the training worker) is not
// counted. Usage: node tests/e2e/measure-weight.mjs (after `cargo xtask web`).
import { gzipSync } from 'node:zlib';
import { serve, browser, open, sleep } from './harness.mjs';

const server = await serve();
const ctx = await browser();
const seen = [];
ctx.on('response', async (r) => {
  try { seen.push([new URL(r.url()).pathname, await r.body()]); } catch { /* redirects, aborted */ }
});
try {
  await open(ctx, server.url, []);
  await sleep(1000);
  let raw = 0, gz = 0;
  const rows = seen.map(([p, b]) => [p, b.length, gzipSync(b, { level: 9 }).length]).sort((a, b) => b[2] - a[2]);
  for (const [, r, g] of rows) { raw += r; gz += g; }
  console.log(`first paint: ${rows.length} files, ${(raw / 1e6).toFixed(2)} MB raw, ${(gz / 1e6).toFixed(2)} MB gzip (target <= 4 MB gzip)`);
  for (const [p, r, g] of rows.slice(0, 8)) console.log(`  ${p}: ${(g / 1e3).toFixed(0)} kB gzip (${(r / 1e3).toFixed(0)} kB raw)`);
} finally {
  await ctx.close();
  await server.close();
}
