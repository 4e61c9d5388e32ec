// @ts-check
// "Your controller": a controller written in JavaScript in the page, run in a Web Worker
// (user-worker.js) that walks its own lane of the scenario on screen. The page never runs
// the code on its thread: it checks the syntax in a throw-away worker (for the line and
// column), starts the lane's worker, sends it the steps of each frame and terminates it when
// an answer does not come in time (an endless loop). The code is kept in localStorage and,
// once run, in the link; code that arrives in a link is shown and runs only after a click.
import { st, scenario, onChange, restart } from './state.js';
import { say, errText } from './messages.js';
import { $ } from './dom.js';
import { TEMPLATES } from './user-templates.js';
import { CALL_LIMIT_MS } from './user-limits.js';
import { USER_COLOUR } from './readout.js';
import { cornersOf } from './room-editor.js';

/** Extra time (ms) a batch may take beyond CALL_LIMIT_MS per call before the worker is stopped. */
const SLACK_MS = 500;
const STORE = 'rdw.userCode';
const TRAIL = 3000;
/** The longest (ms) the page's lanes wait for a batch of "your controller" before walking on:
 * a frame or two for a normal batch, while an endless loop never stops the walk. */
const HOLD_MS = 250;

const U = () => st.user;

/** Why the code does not parse (`message (line L, column C)`), or null; in a throw-away worker. */
export function checkSyntax(code) {
  const url = URL.createObjectURL(new Blob([`${code}\n;postMessage(0);`], { type: 'text/javascript' }));
  const w = new Worker(url);
  return new Promise((ok) => {
    const end = (r) => { clearTimeout(t); w.terminate(); URL.revokeObjectURL(url); ok(r); };
    const t = setTimeout(() => end(`the code did not finish loading in ${SLACK_MS * 2} ms (an endless loop outside the functions?)`), SLACK_MS * 2);
    w.onmessage = () => end(null);
    w.onerror = (e) => { e.preventDefault(); end(`${String(e.message).replace(/^Uncaught /, '')} (line ${e.lineno}, column ${e.colno})`); };
  });
}

/**
 * A worker of the user's code, with its watchdog: `ask(message, limitMs)` resolves to the
 * answer, `stop()` ends it.
 * @typedef {import('./user-worker.js').UserRequest} UserRequest
 * @typedef {import('./user-worker.js').UserReply} UserReply
 * @typedef {{w: Worker, waiting: any, dead: boolean, ask: (msg: UserRequest, limit: number) => Promise<UserReply>, stop: () => void}} CodeWorker
 */
/** @returns {CodeWorker} */
function codeWorker(onLate) {
  const w = new Worker('user-worker.js', { type: 'module' });
  const me = /** @type {CodeWorker} */ ({ w, waiting: null, dead: false });
  me.ask = (msg, limit) => new Promise((ok, fail) => {
    if (me.dead) { fail(new Error('stopped')); return; }
    const late = () => {
      me.dead = true;
      w.terminate();
      const m = `stopped: no answer in ${limit} ms (a call that never returns: an endless loop?)`;
      onLate?.(m);
      fail(new Error(m));
    };
    me.waiting = { ok, fail, timer: setTimeout(late, limit), limit, late };
    w.postMessage(msg);
  });
  w.onmessage = (e) => {
    const m = e.data, q = me.waiting;
    if (!q) return;
    if (m.progress !== undefined && !m.done) { clearTimeout(q.timer); q.timer = setTimeout(q.late, q.limit); return; }
    clearTimeout(q.timer);
    me.waiting = null;
    if (m.error) q.fail(new Error(m.error)); else q.ok(m);
  };
  w.onerror = (e) => { e.preventDefault(); const q = me.waiting; if (q) { clearTimeout(q.timer); me.waiting = null; q.fail(new Error(e.message || 'the worker failed')); } };
  me.stop = () => { me.dead = true; if (me.waiting) clearTimeout(me.waiting.timer); w.terminate(); };
  return me;
}

/** The CodeMirror editor once opened (`code-editor.js`, bundled at build time), or null. */
let editor = null;

/** Puts `code` into the editor (the text box and CodeMirror when open). */
function setCode(code) {
  $('js-code').value = code;
  U().code = code;
  editor?.set(code);
  save();
}

/** Opens the code editor: loads CodeMirror the first time (it is not part of the first paint). */
export async function openCodeEditor() {
  if (editor) { editor.focus(); return true; }
  try {
    // Bundled beside the page by `cargo xtask web` (esbuild), not a file of www/: a name, so
    // the type check does not read the bundle.
    const bundle = './code-editor.js';
    const m = await import(bundle);
    const box = $('js-code');
    const host = document.createElement('div');
    host.id = 'js-editor-view';
    box.after(host);
    editor = m.makeEditor(host, box.value, (text) => { box.value = text; U().code = text; save(); });
    box.hidden = true;
    $('js-editor').hidden = true;
    editor.focus();
    return true;
  } catch (e) {
    say(`code editor: ${errText(e)}; the plain text box stays`, 'error');
    return false;
  }
}

function fail(message) {
  const u = U();
  const at = /line (\d+)(?:, column (\d+))?/.exec(message);
  if (editor && at) editor.showError(Number(at[1]), Number(at[2] ?? 1), message);
  u.failed = message;
  u.running = false;
  u.worker?.stop();
  u.worker = null;
  say(`your controller: ${message}`, 'error');
  show();
}

/** Starts the user's lane with the code in the editor (after a syntax check). */
export async function runCode() {
  const u = U();
  const code = $('js-code').value;
  u.code = code;
  stopCode(true);
  u.failed = null;
  editor?.clearError();
  u.fromLink = false;
  u.inLink = true;
  save();
  const bad = await checkSyntax(code);
  if (bad) { fail(bad); return false; }
  const w = codeWorker(fail);
  u.worker = w;
  try {
    const r = await w.ask({ start: { scenario: JSON.stringify(scenario()), code, trail: TRAIL } }, SLACK_MS * 4);
    if (u.worker !== w) return false;
    u.room = r.room;
    u.stats = r.stats;
    u.trail = null;
    u.gains = null;
    u.beyond = null;
    u.running = true;
    // A race: every lane from the walk's start, together.
    restart({ announce: false });
    $('user-fig').hidden = false;
    say('your controller races the page\'s lanes in its own lane (right; its counter is the last)', 'ok');
    show();
    return true;
  } catch (e) {
    if (u.worker === w) fail(errText(e));
    return false;
  }
}

/** Stops the user's lane. */
export function stopCode(quiet = false) {
  const u = U();
  u.worker?.stop();
  u.worker = null;
  u.running = false;
  u.busy = false;
  if (!quiet) show();
}

/** The most steps of one batch of "your controller", and the steps after which its worker
 * says it is alive (the watchdog's unit: 500 ms + 20 ms x 3 x 50 = 3.5 s). */
const MAX_BATCH = 20000;
const CHUNK = 50;

/**
 * Each frame: the lane walks to the page's lanes' step (one batch at a time, also while
 * paused, so a paused race lines up).
 */
export function tickUser() {
  const u = U();
  if (!u.running || u.busy || !u.worker || !u.stats) return;
  const w = u.worker, n = Math.min(MAX_BATCH, Number(st.pg.steps()) - u.stats.steps);
  if (n <= 0) return;
  u.busy = true;
  u.sentAt = performance.now();
  w.ask({ step: n, chunk: CHUNK, trail: true }, SLACK_MS + CALL_LIMIT_MS * 3 * CHUNK).then((r) => {
    if (u.worker !== w) return;
    u.busy = false;
    u.stats = r.stats;
    u.trail = r.trail;
    u.gains = r.gains;
    u.beyond = r.beyond;
    st.dirty = true; // its counter and plot line, also while paused
    if (r.stats.error) fail(r.stats.error);
    else show();
  }, (e) => { if (u.worker === w) fail(errText(e)); });
}

/**
 * Whether the page's lanes wait this frame: "your controller" runs and has not yet walked as
 * many steps as they have, and its batch is out for less than HOLD_MS (so the lanes race step
 * for step, at most one batch apart; a controller slower than that falls behind instead of
 * stopping the walk).
 */
export function holdsPage() {
  const u = U();
  return Boolean(u.running && u.worker && u.stats && u.stats.steps < Number(st.pg.steps())
    && (!u.busy || performance.now() - u.sentAt < HOLD_MS));
}

/** One walk of `code` to its stop rule in the code worker `w`: `start` as user-worker.js takes it. */
async function walkToStop(w, start) {
  await w.ask({ start }, SLACK_MS * 4);
  const r = await w.ask({ bench: { batch: 200, run: start.run } }, SLACK_MS * 4);
  if (r.stats.error) throw new Error(r.stats.error);
  return r;
}

/**
 * Walks `code` to `km` kilometres in a worker of its own (the scenario on screen); resolves
 * to `{summary, stats, seconds}`, rejects with the reason it stopped.
 */
let benching = null;
/** Stops a benchmark of the user's code in progress. */
export function stopBenchCode() { benching?.stop(); benching = null; }
export async function benchCode(code, km) {
  const bad = await checkSyntax(code);
  if (bad) throw new Error(bad);
  const w = codeWorker();
  benching = w;
  try {
    const r = await walkToStop(w, { scenario: JSON.stringify(scenario()), code, trail: 0, km });
    return { summary: r.summary, stats: r.stats, seconds: r.seconds };
  } finally {
    w.stop();
    if (benching === w) benching = null;
  }
}

/**
 * "Rank for my room": walks each of `runs` (`{job, scenario}`, the suite's runs of the row
 * "your-controller") with `code` in one worker of its own, calling `each(job, metrics)` after
 * every run; rejects with the reason it stopped. `stopRankCode` ends it.
 */
let ranking = null;
export function stopRankCode() { ranking?.stop(); ranking = null; }
export async function rankCode(code, runs, each) {
  const bad = await checkSyntax(code);
  if (bad) throw new Error(bad);
  const w = codeWorker();
  ranking = w;
  try {
    for (const r of runs) {
      const a = await walkToStop(w, { scenario: r.scenario, code, trail: 0, run: true });
      each(r.job, a.metrics);
    }
  } finally {
    w.stop();
    if (ranking === w) ranking = null;
  }
}

// ---------- drawing ----------

/** The status line and the lane's view. */
function show() {
  const u = U(), s = u.stats;
  const el = $('js-status');
  if (u.failed) { el.className = 'err'; el.textContent = `stopped: ${u.failed}`; }
  else if (u.running && s) {
    el.className = 'hint';
    const c = s.clamped;
    el.textContent = `running: ${s.steps} steps, ${s.resets} resets (${s.resets_per_100m.toFixed(2)} / 100 m)${c.some(Boolean) ? ` · clamped g_T ${c[0]}, g_C ${c[1]}, g_R ${c[2]}` : ''}`;
  } else { el.className = 'hint'; el.textContent = u.fromLink ? 'code from the link: read it, then press run to run it' : 'not running'; }
  drawLane();
}

function drawLane() {
  const u = U(), c = $('user-view');
  if (!u.room || $('user-fig').hidden) return;
  const g = c.getContext('2d');
  const [lo, hi] = u.room.bounds;
  const k = Math.min((c.width - 16) / (hi[0] - lo[0]), (c.height - 16) / (hi[1] - lo[1]));
  const px = (x, z) => [c.width / 2 + (x - (lo[0] + hi[0]) / 2) * k, c.height / 2 - (z - (lo[1] + hi[1]) / 2) * k];
  g.fillStyle = '#fafaf6'; g.fillRect(0, 0, c.width, c.height);
  g.strokeStyle = '#223'; g.lineWidth = 2; g.beginPath();
  u.room.polygon.forEach((p, i) => { const [a, b] = px(...p); if (i) g.lineTo(a, b); else g.moveTo(a, b); });
  g.closePath(); g.stroke(); g.lineWidth = 1;
  g.fillStyle = 'rgba(90,90,100,.8)';
  for (const o of u.room.obstacles) {
    g.beginPath();
    cornersOf(o).forEach((p, i) => { const [a, b] = px(...p); if (i) g.lineTo(a, b); else g.moveTo(a, b); });
    g.closePath(); g.fill();
  }
  const t = u.trail?.trail;
  if (t && t.length >= 4) {
    g.strokeStyle = USER_COLOUR; g.globalAlpha = 0.7; g.beginPath();
    for (let i = 0; i < t.length; i += 2) { const [a, b] = px(t[i], t[i + 1]); if (i) g.lineTo(a, b); else g.moveTo(a, b); }
    g.stroke();
    g.globalAlpha = 1;
    g.fillStyle = '#c22';
    const r = u.trail.resets;
    for (let i = 0; i < r.length; i += 2) { const [a, b] = px(r[i], r[i + 1]); g.fillRect(a - 2, b - 2, 4, 4); }
  }
  if (u.stats) { const [a, b] = px(...u.stats.pos); g.fillStyle = '#000'; g.beginPath(); g.arc(a, b, 4, 0, 2 * Math.PI); g.fill(); }
}

// ---------- storage and the link ----------

function save() {
  try { localStorage.setItem(STORE, U().code); } catch (_) { /* storage off: the link keeps it */ }
}
/** The code as the link carries it (base64 of its UTF-8). */
export function encodeCode(code) {
  let s = '';
  for (const b of new TextEncoder().encode(code)) s += String.fromCharCode(b);
  return btoa(s);
}
function decodeCode(text) {
  const bin = atob(text);
  return new TextDecoder().decode(Uint8Array.from(bin, (ch) => ch.charCodeAt(0)));
}
/** Code read from a link (url.js): shown in the editor, run only after a click. */
export function codeFromLink(text) {
  try {
    U().code = decodeCode(text);
    U().fromLink = true;
    say('the link holds controller code: it is shown under "your controller" and runs only when you press run');
  } catch (e) { say(`link: js: ${errText(e)}`, 'error'); }
}
/** What the link should carry of the user's code (once run or read from a link), or null. */
export function linkCode() {
  const u = U();
  return (u.inLink || u.fromLink) && u.code ? encodeCode(u.code) : null;
}

export function wireUser() {
  const u = U();
  const sel = $('js-template');
  sel.replaceChildren(new Option('a template…', ''), ...TEMPLATES.map((t, i) => new Option(t.name, String(i))));
  let code = u.fromLink ? u.code : null;
  if (code === null) { try { code = localStorage.getItem(STORE); } catch (_) { code = null; } }
  u.code = code ?? TEMPLATES[0].code;
  $('js-code').value = u.code;
  $('js-code').addEventListener('input', () => { u.code = $('js-code').value; save(); });
  sel.onchange = () => {
    const t = TEMPLATES[Number(sel.value)];
    sel.value = '';
    if (!t) return;
    setCode(t.code);
  };
  $('js-editor').onclick = () => { openCodeEditor(); };
  $('js-run').onclick = () => { runCode().catch((e) => fail(errText(e))); };
  $('js-stop').onclick = () => stopCode();
  // A new walk (room, seed, path) or a restart starts the user's lane again with it.
  onChange((what) => { if ((what === 'build' || what === 'restart') && u.running) runCode().catch((e) => fail(errText(e))); });
  show();
}
