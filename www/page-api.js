// @ts-check
// The page's API for the end-to-end tests and tests/e2e/measure.mjs: what they may read and
// do, so that they never reach into the page state.
import { st, scenario, controllers, setObstacles, step, undoEdit, redoEdit } from './state.js';
import { models, modelPresets } from './models.js';
import { physicalPoint, virtualPoint, virtualPixel, physicalPixel } from './views.js';
import { showLeaderboard } from './board.js';
import { rankForRoom } from './rank.js';
import { runCode, stopCode, benchCode, openCodeEditor } from './user-controller.js';
import { roomPoint, editorState, extra as editorExtra, undo as roomUndo, redo as roomRedo } from './room-editor.js';
import * as rdw from './pkg/rdw_web.js';
import { FOV_DEG } from './first-person.js';

/**
 * `window.rdwPage`: the page's test API. Every member is read-only; the actions go through
 * the page's own edits (errors become messages, as with the controls).
 *
 * Start
 * - `ready` (Promise<void>): settles when the page has drawn its first frame and counters;
 *   rejects with the start error.
 * - `isReady` (boolean): the first frame is drawn, crowd.js is wired and the bundled models and the recorded walk
 *   (fetched after it) are loaded (for `waitForFunction`).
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
 * - `frameWork()`: the page's own work (ms: step, draw, counters, plots) of each of the last
 *   600 frames; `frameParts()`: the same frames as `[step, draw (the views), counters and
 *   plots]`.
 * - `backend`: the physical view's renderer (`webgpu`, `webgl2`, `canvas2d`).
 * - `lastBench`: the last benchmark, `{km, seconds, results}`, or null.
 * - `lastUserBench`: "your controller"'s row of the last benchmark, `{km, seconds, summary,
 *   error}`, or null.
 * - `physicalPoint(x, z)`: the CSS pixel `{x, y}` of world point (x, z) in `#phys`.
 * - `virtualLayout()`: the virtual layout lane 0 walks (the scenario's `virtual`), or null
 *   on the open plane: `{boundary: [[x, z], ...], obstacles: [{centre, half}], start, nodes}`.
 * - `virtualPoint(x, z)`: the CSS pixel `{x, y}` of virtual point (x, z) in `#virt` (the
 *   view fits the layout when there is one).
 * - `virtualPixel(x, z)`: draws the views now and returns the colour `[r, g, b, a]` (0-255)
 *   `#virt` shows at virtual point (x, z).
 * - `roomEditor()`: the room editor's state, `{open, target ('room' | 'virtual'), closed, polygon: [[x, z], ...],
 *   obstacles: [{x, z, width, depth}], problem (the last refusal's reason, or null), undo,
 *   redo (the stacks' depths)}`.
 * - `roomPoint(x, z)`: the CSS pixel `{x, y}` of room point (x, z) in `#room-canvas`.
 * - `physicalPixel(x, z)`: the colour `[r, g, b, a]` `#phys` shows at room point (x, z).
 * - `heatMap(lane)`: where the lane's resets happened, `{lo: [x, z], cell, nx, nz, counts,
 *   max}` (counts row by row from `lo`, x fastest).
 * - `firstPerson(columns)`: what the first-person view draws of lane 0: `columns` distances
 *   (m) to the virtual layout's walls across its field of view, left to right (infinite on the
 *   open plane), then the target's bearing and distance (a Float32Array).
 * - `beyond(lane)`: the share of the lane's steps beyond each threshold set,
 *   `[{name, steps, translation, curvature}]`.
 * - `userController()`: "your controller", `{running, failed, stats}` (`stats`: the lane's
 *   `{label, steps, resets, physical_m, virtual_m, resets_per_100m, pos, heading_deg,
 *   clamped: [g_T, g_C, g_R], error}`; `failed`: why it stopped, or null).
 * - `crowd()`: a crowd's figures (`Playground.crowd`: `{cycles, separate, rooms, summary:
 *   {users, resets, by_cause: {wall, obstacle, user, sync, inside}, virtual_m, ...,
 *   resets_cv, resets_max_over_min}, movers: [{pos, outline, space}], error}`), or null for
 *   one user.
 * - `crowdCauses()`: the counts by cause the page shows under the counters (read from the
 *   readout), `{cycles, resets, wall, obstacle, user, sync}`, or null when hidden.
 * - `crowdTool()`: the room editor's crowd tool in progress, `{kind: 'users' | 'moving',
 *   points}` (starts placed or waypoints clicked), or null.
 * - `laneColours()`: each lane's and crowd user's colour (`#rrggbb`), as the views draw them.
 * - `catalogue()`: the registry's entries with descriptions and citations, `{parts,
 *   presets, redirectors, prefixes}` (what the menus offer).
 *
 * Actions
 * - `step(n)`: walks every lane `n` steps (also while paused).
 * - `setObstacles(list)`: replaces the fixed obstacles; true when accepted.
 * - `undo()`, `redo()`: the scenario before the last edit, or after the last undo; true when
 *   there was one. `history()`: `[undo, redo]`, the edits there are to undo and to redo.
 * - `runUserCode()`: runs the code in the editor as "your controller"; resolves to true once
 *   its lane walks, false when it was refused (the reason in `userController().failed`).
 * - `stopUserCode()`: stops it.
 * - `openCodeEditor()`: loads CodeMirror (first time) in place of the text box; resolves to
 *   true when it is open.
 * - `benchUserCode(code, km)`: walks `code` to `km` km in a worker of its own on the scenario
 *   on screen; resolves to `{summary, stats, seconds}`, rejects with the reason it stopped.
 * - `clearBench()`: forgets `lastBench` (to wait for the next one).
 * - `leaderboard()`: loads and shows the committed leaderboard; resolves to it (results.json
 *   without its runs) or null on an error (shown as a message).
 * - `rankForRoom({rows, paths, workers})`: "rank for my room" on the room on screen (`paths`:
 *   names of the suite's generated paths, or 'all'; "your controller", once it runs, is the
 *   row `your-controller`: ranked when `rows` is null or names it); resolves
 *   to its results (results.json's format, runs included), rejects on an error.
 * - `lastRank`: the last ranking's results, or null.
 * - `training()`: "train for this room", `{worker (a worker is open), running (the trainer
 *   runs), paused (asked), held (the worker stopped after saving), finishing, updates, rows (the curve's last 3 rows), steps, total,
 *   checkpointSteps (the steps of this run's last checkpoint in IndexedDB, or null), saved
 *   (`{name, steps}` kept in IndexedDB, or null), error, model (`{name, card}`, or null),
 *   kept (names of models trained earlier)}`.
 */
/**
 * VR (xr.js)
 * - `xr()`: the VR session's state (`st.xr`: `{session, core (rdw.XrSession), base, room,
 *   spaceType, alignedBy, frames, last, error, stepMs, drawMs, ended}`), or null before
 *   "enter VR". A test sets `window.rdwXrHook = {time(frame) -> s, after(last)}` to give
 *   the frames' clock and to move the emulated head between frames.
 *
 * The members above, typed (what tests/e2e and measure.mjs may call).
 * @typedef {import('./state.js').LaneStats} LaneStats
 * @typedef {object} PageApi
 * @property {Promise<void>} ready
 * @property {boolean} isReady
 * @property {number | null} firstDrawMs
 * @property {number | null} moduleMs
 * @property {() => LaneStats[]} stats
 * @property {LaneStats[] | null} lastStats
 * @property {() => import('./state.js').Scenario} scenario
 * @property {() => import('./state.js').Controller[]} controllers
 * @property {() => [string, number, string | null][]} models
 * @property {() => {name: string, controller: import('./state.js').Controller, note: string | null}[]} modelPresets
 * @property {() => string[]} messages
 * @property {boolean} race
 * @property {boolean} playing
 * @property {number} speed
 * @property {number} fps
 * @property {number | undefined} workMs
 * @property {() => number[]} frameWork
 * @property {() => number[][]} frameParts
 * @property {string | null} backend
 * @property {object | null} lastBench
 * @property {object | null} lastUserBench
 * @property {(x: number, z: number) => {x: number, y: number}} physicalPoint
 * @property {() => object | null} virtualLayout
 * @property {(x: number, z: number) => {x: number, y: number}} virtualPoint
 * @property {(x: number, z: number) => number[]} virtualPixel
 * @property {() => any} crowd
 * @property {() => Record<string, number> | null} crowdCauses
 * @property {() => object | null} crowdTool
 * @property {() => string[]} laneColours
 * @property {() => object} catalogue
 * @property {() => object} roomEditor
 * @property {(x: number, z: number) => number[]} physicalPixel
 * @property {(lane: number) => object} heatMap
 * @property {(columns: number) => Float32Array} firstPerson
 * @property {(lane: number) => object[]} beyond
 * @property {(x: number, z: number) => {x: number, y: number}} roomPoint
 * @property {(n: number) => void} step
 * @property {(list: import('./state.js').FixedObstacle[]) => boolean} setObstacles
 * @property {() => boolean} undo
 * @property {() => boolean} redo
 * @property {() => number[]} history
 * @property {() => {running: boolean, failed: string | null, stats: LaneStats | null}} userController
 * @property {() => Promise<boolean>} runUserCode
 * @property {() => void} stopUserCode
 * @property {() => Promise<boolean>} openCodeEditor
 * @property {(code: string, km: number) => Promise<object>} benchUserCode
 * @property {() => void} clearBench
 * @property {() => Promise<object | null>} leaderboard
 * @property {(opts?: {rows?: string[] | null, paths?: string[] | 'all', workers?: number | null}) => Promise<object>} rankForRoom
 * @property {object | null} lastRank
 * @property {() => object} training
 * @property {() => any} xr
 */

/**
 * Installs `window.rdwPage`.
 * @param {Promise<void>} ready
 * @returns {PageApi}
 */
export function installPageApi(ready) {
  /** @type {PageApi} */
  const api = {
    ready,
    get isReady() { return st.firstDrawMs !== null && st.lastStats !== null && st.assetsReady && st.crowdReady; },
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
    frameWork: () => st.frameParts.map(([a, b, c]) => a + b + c),
    frameParts: () => st.frameParts.map((x) => [...x]),
    get backend() { return st.phys ? st.phys.backend() : null; },
    get lastBench() { return st.lastBench; },
    get lastUserBench() { return st.lastUserBench; },
    physicalPoint: (x, z) => physicalPoint(x, z),
    virtualLayout: () => st.pg.virtualLayout(),
    virtualPoint: (x, z) => virtualPoint(x, z),
    virtualPixel: (x, z) => virtualPixel(x, z),
    catalogue: () => structuredClone(st.catalogue),
    crowd: () => st.pg.crowd(),
    crowdTool: () => editorExtra.toolState?.() ?? null,
    laneColours: () => rdw.laneColours(),
    crowdCauses: () => {
      const el = document.getElementById('crowd-box');
      if (!el || el.hidden) return null;
      const d = document.getElementById('crowd-causes').dataset;
      return Object.fromEntries(['cycles', 'resets', 'wall', 'obstacle', 'user', 'sync'].map((k) => [k, Number(d[k])]));
    },
    roomEditor: () => editorState(),
    physicalPixel: (x, z) => physicalPixel(x, z),
    heatMap: (lane) => st.pg.heatMap(lane),
    firstPerson: (columns) => st.pg.firstPerson(0, columns, FOV_DEG),
    beyond: (lane) => st.pg.beyond(lane),
    roomPoint: (x, z) => roomPoint(x, z),
    step: (n) => step(n),
    setObstacles: (list) => setObstacles(list),
    undo: () => undoEdit(),
    redo: () => redoEdit(),
    history: () => [...st.pg.history()],
    userController: () => ({ running: st.user.running, failed: st.user.failed, stats: st.user.stats }),
    runUserCode: () => runCode(),
    stopUserCode: () => stopCode(),
    openCodeEditor: () => openCodeEditor(),
    benchUserCode: (code, km) => benchCode(code, km),
    clearBench: () => { st.lastBench = null; },
    leaderboard: () => showLeaderboard(),
    rankForRoom: (opts) => rankForRoom(opts),
    get lastRank() { return st.lastRank; },
    xr: () => st.xr,
    training: () => {
      const t = st.train;
      return { worker: !!t.worker, running: t.running, paused: t.paused, held: t.held, finishing: t.finishing, updates: t.rows.length,
        rows: t.rows.slice(-3), steps: t.steps, total: t.total, checkpointSteps: t.savedSteps, saved: t.saved, error: t.error,
        model: t.model ? { name: t.model.name, card: t.model.card } : null, kept: [...t.kept] };
    },
  };
  Object.freeze(api);
  Object.defineProperty(window, 'rdwPage', { value: api, writable: false, configurable: false });
  return api;
}
