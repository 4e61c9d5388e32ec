// End-to-end tests of the benchmark suite in the page: the leaderboard view, and "rank for my
// room" in workers giving the CLI's numbers for a room that is a suite cell.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { serve, browser, open, shot, scenario, sleep, walksOn, stats, rdwBin } from './harness.mjs';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const RDW = rdwBin();

let server, ctx;
before(async () => { server = await serve(); ctx = await browser(); });
after(async () => { await ctx?.close(); await server?.close(); });

const cells = (page, id) => page.$$eval(`${id} tbody tr`, (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));

test('the leaderboard view shows the committed run, sorts by a column and filters by room family', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  assert.equal(await page.isHidden('#board'), true);
  await page.click('#show-board');
  await page.waitForSelector('#board-overall tbody tr');
  const board = await page.evaluate(() => window.rdwPage.leaderboard());
  let rows = await cells(page, '#board-overall');
  assert.equal(rows.length, board.overall.length);
  assert.equal(rows.length, 20, 'every row of the suite');
  // By mean rank first, as in docs/LEADERBOARD.md.
  assert.deepEqual(rows.map((r) => r[0]), board.overall.map((o) => o.controller));
  assert.match(rows[0][2], /^\d+\.\d\d \[\d+\.\d\d, \d+\.\d\d\]$/, 'mean rank with its interval');
  // rdw-2027.3: resets per virtual 100 m, then per physical 100 m.
  assert.deepEqual((await page.$$eval('#board-overall th', (ths) => ths.map((t) => t.dataset.key))).slice(3, 5), ['resets', 'physical']);
  // Sorting by resets per 100 m, then the other way.
  await page.click('#board-overall th[data-key="resets"]');
  rows = await cells(page, '#board-overall');
  const r100 = rows.map((r) => Number(r[3]));
  assert.deepEqual(r100, [...r100].sort((a, b) => a - b));
  await page.click('#board-overall th[data-key="resets"]');
  rows = await cells(page, '#board-overall');
  assert.deepEqual(rows.map((r) => Number(r[3])), [...r100].sort((a, b) => b - a));
  // One family: its own table and only its cells.
  await page.selectOption('#board-family', 'square');
  rows = await cells(page, '#board-overall');
  assert.deepEqual(new Set(rows.map((r) => r[0])), new Set(board.families.square.map((o) => o.controller)));
  const opts = await page.$$eval('#board-cell option', (os) => os.map((o) => o.value));
  assert.deepEqual(opts, board.cells.filter((c) => c.family === 'square').map((c) => c.id));
  await page.selectOption('#board-cell', 'sq10/random/b0.2');
  const cellRows = await cells(page, '#board-cells');
  assert.equal(cellRows.length, 20);
  const s2c = cellRows.find((r) => r[0] === 's2c-2to1');
  assert.equal(s2c[4], 'baseline');
  const m = board.cell_stats.find((s) => s.cell === 'sq10/random/b0.2' && s.controller === 's2c-2to1').metrics;
  const text = (x) => `${x.mean.toFixed(3)} [${x.lo.toFixed(3)}, ${x.hi.toFixed(3)}]`;
  assert.equal(s2c[2], text(m.resets_per_100m_virtual));
  assert.equal(s2c[3], text(m.resets_per_100m));
  assert.equal(s2c[5], m.reset_storms.mean.toFixed(2));
  await shot(page, '16-leaderboard');
  await walksOn(page, (await stats(page))[0].steps + 20);
  assert.deepEqual(errors, []);
  await page.close();
});

test('rank for my room: the workers give the CLI\'s runs of the same suite cell (heuristics bit-identical, RL within 3 %)', async () => {
  const errors = [];
  const page = await open(ctx, server.url, errors);
  // The suite's sq10 room: 10 x 10 m, no obstacles, buffer 0.2 m.
  await page.selectOption('#room-shape', 'square');
  await page.fill('#room-size', '10');
  await page.dispatchEvent('#room-size', 'change');
  await page.click('#clear-obstacles');
  await page.fill('#buffer', '0.2');
  await page.dispatchEvent('#buffer', 'change');
  const s = await scenario(page);
  assert.equal(s.room.width, 10);
  assert.equal(s.reset_buffer, 0.2);
  assert.equal(s.obstacles.fixed.length, 0);
  assert.equal(s.obstacles.random, 0);
  const rows = ['s2c-2to1', 'heuristic', 'arc', 'rl-curvature'];
  const t = Date.now();
  const mine = await page.evaluate((rows) => window.rdwPage.rankForRoom({ rows, paths: ['random'] }), rows);
  const pageSeconds = (Date.now() - t) / 1000;
  assert.equal(mine.runs.length, rows.length * 15);
  assert.equal(mine.overall.length, rows.length);
  // The board shows it.
  assert.match(await page.textContent('#board-title'), /Rank for my room/);
  assert.equal((await cells(page, '#board-overall')).length, rows.length);
  await shot(page, '17-rank-my-room');
  // The CLI on the same cell.
  const out = mkdtempSync(join(tmpdir(), 'rdw-rank-'));
  execFileSync(RDW, ['suite', 'run', '--suite', 'suites/rdw-2027.3.toml', '--cells', 'sq10/random/b0.2', '--controllers', rows.join(','), '--out', out], { cwd: ROOT, stdio: ['ignore', 'ignore', 'inherit'] });
  const cli = JSON.parse(readFileSync(join(out, 'results.json'), 'utf8'));
  assert.equal(cli.runs.length, mine.runs.length);
  const total = { page: 0, cli: 0 };
  for (const c of cli.runs) {
    const p = mine.runs.find((r) => r.controller === c.controller && r.replicate === c.replicate);
    assert.ok(p, `${c.controller} ${c.replicate} in the page`);
    assert.equal(p.seed, c.seed);
    if (c.controller === 'rl-curvature') {
      total.page += p.metrics.resets; total.cli += c.metrics.resets;
    } else {
      assert.deepEqual(p.metrics, c.metrics, `${c.controller} ${c.replicate}: bit-identical`);
    }
  }
  const rel = Math.abs(total.page - total.cli) / total.cli;
  console.log(`rank for my room: ${mine.runs.length} runs in ${pageSeconds.toFixed(1)} s; rl-curvature resets page ${total.page}, CLI ${total.cli} (${(100 * rel).toFixed(2)} %)`);
  assert.ok(rel <= 0.03, `RL resets within 3 %: page ${total.page}, CLI ${total.cli}`);
  // The same statistics for the heuristic rows (their runs are identical): the same mean;
  // the bootstrap draws are seeded by the cell's id (my-room/... here, sq10/... in the CLI), so
  // the intervals agree up to resampling noise.
  for (const name of ['heuristic', 'arc']) {
    const a = mine.cell_stats.find((x) => x.controller === name).metrics.resets_per_100m;
    const b = cli.cell_stats.find((x) => x.controller === name).metrics.resets_per_100m;
    assert.equal(a.mean, b.mean, `${name}: mean`);
    assert.ok(Math.abs(a.lo - b.lo) < 0.01 * b.mean && Math.abs(a.hi - b.hi) < 0.01 * b.mean, `${name}: intervals ${JSON.stringify([a, b])}`);
  }
  // The button: a full ranking over the suite's five generated paths starts in workers (every
  // row x (4 paths x 15 seeds + the long walk's 10)) and cancels; the walk goes on.
  await page.selectOption('#rank-paths', 'all');
  await page.click('#rank-room');
  await page.waitForFunction(() => / \/ \d+ runs/.test(document.getElementById('rank-status').textContent));
  const planned = Number((await page.textContent('#rank-status')).match(/ \/ (\d+) runs/)[1]);
  assert.equal(planned, 20 * (4 * 15 + 10), 'every row on the five generated paths');
  await page.click('#rank-room');
  await page.waitForFunction(() => document.getElementById('rank-status').textContent === 'cancelled');
  await walksOn(page, (await stats(page))[0].steps + 20);
  assert.deepEqual(errors, []);
  await page.close();
});
