// The page's API for the end-to-end tests and tests/e2e/measure.mjs: what they may read and
// do, so that they never reach into the page state.
import { st, scenario, controllers, setObstacles, step } from './state.js';
import { models, modelPresets } from './models.js';
import { physicalPoint, virtualPoint, virtualPixel } from './views.js';
import { showLeaderboard } from './board.js';
import { rankForRoom } from './rank.js';

/**
 * `window.rdwPage`: the page's test API. Every member is read-only; the actions go through
 * the page's own edits (errors become messages, as with the controls).
 *
 * Start
 * - `ready` (Promise<void>): settles when the page has drawn its first frame and counters;
 *   rejects with the start error.
 * - `isReady` (boolean): the same as a flag (for `waitForFunction`).
 * - `firstDrawMs` (number | null): `performance.now()` at the first drawing.
 * - `moduleMs` (number | null): the same, from the start of app.js.
 *
 * Readouts
 * - `stats()`: the lanes' stats now, `[{label, controller, steps, resets, physical_m,
 *   virtual_m, resets_per_100m, pos, heading_deg, virt_pos, target, gains, error}]`.
 * - `lastStats`: the stats drawn with the last frame.
 * - `scenario()`: the walk's scenario (a fresh copy; the Playground owns it).
 * - `controllers()`: each lane's controller `{translation, reset, curvature}`.
 * - `models()`: the registered models, `[[name, actions, part | null], ...]`.
 * - `modelPresets()`: the controllers they make, `[{name, controller, note}]`.
 * - `messages()`: the texts of the messages shown, newest first.
 * - `race` (boolean), `playing` (boolean), `speed` (steps per frame).
 * - `fps` (frames per second shown), `workMs` (main-thread ms per frame, smoothed).
 * - `backend`: the physical view's renderer (`webgpu`, `webgl2`, `canvas2d`).
 * - `lastBench`: the last benchmark, `{km, seconds, results}`, or null.
 * - `physicalPoint(x, z)`: the CSS pixel `{x, y}` of world point (x, z) in `#phys`.
 * - `virtualLayout()`: the virtual layout lane 0 walks (the scenario's `virtual`), or null
 *   on the open plane: `{boundary: [[x, z], ...], obstacles: [{centre, half}], start, nodes}`.
 * - `virtualPoint(x, z)`: the CSS pixel `{x, y}` of virtual point (x, z) in `#virt` (the
 *   view fits the layout when there is one).
 * - `virtualPixel(x, z)`: draws the views now and returns the colour `[r, g, b, a]` (0-255)
 *   `#virt` shows at virtual point (x, z).
 * - `catalogue()`: the registry's entries with descriptions and citations, `{parts,
 *   presets, redirectors, prefixes}` (what the menus offer).
 *
 * Actions
 * - `step(n)`: walks every lane `n` steps (also while paused).
 * - `setObstacles(list)`: replaces the fixed obstacles; true when accepted.
 * - `clearBench()`: forgets `lastBench` (to wait for the next one).
 * - `leaderboard()`: loads and shows the committed leaderboard; resolves to it (results.json
 *   without its runs) or null on an error (shown as a message).
 * - `rankForRoom({rows, paths, workers})`: "rank for my room" on the room on screen; resolves
 *   to its results (results.json's format, runs included), rejects on an error.
 * - `lastRank`: the last ranking's results, or null.
 */
export function installPageApi(ready) {
  const api = {
    ready,
    get isReady() { return st.firstDrawMs !== null && st.lastStats !== null; },
    get firstDrawMs() { return st.firstDrawMs; },
    get moduleMs() { return st.moduleMs; },
    stats: () => st.pg.stats(),
    get lastStats() { return st.lastStats; },
    scenario: () => scenario(),
    controllers: () => controllers(),
    models: () => models(),
    modelPresets: () => modelPresets(),
    messages: () => [...document.querySelectorAll('#messages div')].map((d) => d.textContent),
    get race() { return st.race; },
    get playing() { return st.playing; },
    get speed() { return st.speed; },
    get fps() { return st.fps; },
    get workMs() { return st.workMs; },
    get backend() { return st.phys ? st.phys.backend() : null; },
    get lastBench() { return st.lastBench; },
    physicalPoint: (x, z) => physicalPoint(x, z),
    virtualLayout: () => st.pg.virtualLayout(),
    virtualPoint: (x, z) => virtualPoint(x, z),
    virtualPixel: (x, z) => virtualPixel(x, z),
    catalogue: () => structuredClone(st.catalogue),
    step: (n) => step(n),
    setObstacles: (list) => setObstacles(list),
    clearBench: () => { st.lastBench = null; },
    leaderboard: () => showLeaderboard(),
    rankForRoom: (opts) => rankForRoom(opts),
    get lastRank() { return st.lastRank; },
  };
  Object.freeze(api);
  Object.defineProperty(window, 'rdwPage', { value: api, writable: false, configurable: false });
  return api;
}
