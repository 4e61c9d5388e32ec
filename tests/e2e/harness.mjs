// Shared set-up of the end-to-end tests: a static server for the built page (out/www) and
// Debian's chromium driven by playwright-core (nothing is downloaded).
import { createServer } from 'node:http';
import { readFile, mkdir, mkdtemp } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { join, extname, resolve, dirname } from 'node:path';
import { tmpdir, homedir } from 'node:os';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
export const WWW = resolve(process.env.RDW_WWW || join(here, '../../out/www'));
/** The native `rdw` the page's numbers are compared with: `$RDW_BIN` (`cargo xtask test` sets
 * it), else the release build in the build folder. */
export const rdwBin = () => process.env.RDW_BIN || join(process.env.CARGO_TARGET_DIR || join(homedir(), '.cache/rdw-target'), 'release/rdw');
export const SHOTS = resolve(process.env.RDW_SCREENSHOTS || join(here, '../../artifacts/screenshots'));
export const FIXTURE_ONNX = join(here, '../../crates/web/tests/fixtures/tiny-curvature.onnx');
export const CHROMIUM = process.env.RDW_CHROMIUM || '/usr/bin/chromium';
export const CHROME_ARGS = [
  '--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--enable-unsafe-webgpu',
  '--disable-background-networking', '--disable-component-update', '--no-first-run', '--disable-dev-shm-usage',
  ...(process.env.RDW_CHROME_ARGS || '').split(' ').filter(Boolean),
];

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm', '.json': 'application/json', '.csv': 'text/plain', '.md': 'text/plain' };

/** Serves WWW on 127.0.0.1 at a free port; resolves to { url, close }. */
export async function serve() {
  if (!existsSync(join(WWW, 'pkg/rdw_web.js'))) throw new Error(`${WWW} holds no built page: run \`cargo xtask web\` first`);
  const server = createServer(async (req, res) => {
    let p = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (p.endsWith('/')) p += 'index.html';
    if (p.split('/').includes('..')) { res.writeHead(400).end(); return; }
    try {
      const body = await readFile(join(WWW, p));
      res.writeHead(200, { 'Content-Type': TYPES[extname(p)] || 'application/octet-stream', 'Cache-Control': 'no-cache' }).end(body);
    } catch { res.writeHead(404).end('not found'); }
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  return { url: `http://127.0.0.1:${server.address().port}/`, close: () => new Promise((ok) => server.close(ok)) };
}

/** A fresh browser profile and context. */
export async function browser() {
  const base = process.env.RDW_CHROME_PROFILE || tmpdir();
  await mkdir(base, { recursive: true });
  const dir = await mkdtemp(join(base, 'rdw-e2e-'));
  return chromium.launchPersistentContext(dir, { executablePath: CHROMIUM, headless: true, args: CHROME_ARGS, viewport: { width: 1400, height: 1000 } });
}

/** Opens the page and records console errors and page errors in `errors`. */
export async function open(ctx, url, errors) {
  const page = await ctx.newPage();
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`page: ${e.message}`));
  await page.goto(url);
  await page.waitForFunction(() => window.rdwPage && window.rdwPage.isReady, null, { timeout: 30000 });
  return page;
}

export async function shot(page, name) {
  await mkdir(SHOTS, { recursive: true });
  await page.screenshot({ path: join(SHOTS, `${name}.png`), fullPage: true });
}

// The page is read through its test API only (`window.rdwPage`, documented in www/page-api.js).
export const stats = (page) => page.evaluate(() => window.rdwPage.stats());
export const scenario = (page) => page.evaluate(() => window.rdwPage.scenario());
export const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));

/** Waits until lane `lane` has walked more than `steps` steps (the walk goes on). */
export async function walksOn(page, steps, lane = 0) {
  await page.waitForFunction(([n, i]) => window.rdwPage.stats()[i].steps > n, [steps, lane], { timeout: 20000 });
  return (await stats(page))[lane];
}
