// The page state and its one owner. The scenario is not here: the Playground (`st.pg`) owns
// it, and every reader asks `scenario()`. The edits below are the only writers of `st.pg`;
// each one tells the listeners (`onChange`) so that the controls, the URL and the views are
// drawn again from the state.
import * as rdw from './pkg/rdw_web.js';
import { say, errText } from './messages.js';

export const st = {
  /** The walk (`rdw.Playground`): the scenario and the lanes' controllers. */
  pg: null,
  /** Race mode, with `raceN` lanes; `raceLanes[i]` is the controller wanted for lane i + 1. */
  race: false,
  raceN: 2,
  raceLanes: [],
  playing: true,
  /** Steps per frame. */
  speed: 10,
  /** Something changed while paused: draw the next frame. */
  dirty: true,
  /** The selected fixed obstacle, or -1; `drag` while one is moved. */
  selected: -1,
  drag: null,
  /** Views (`rdw.View`): the physical and virtual spaces, one physical view per race lane. */
  phys: null,
  virt: null,
  raceViews: [],
  prefer: 'auto',
  failedRenderers: new Set(),
  /** What the wasm module offers: `partNames()`, `catalogue()`. */
  names: null,
  catalogue: null,
  /** Models and walks given to this page, passed on to the benchmark worker. */
  modelBytes: new Map(),
  /** The SRL nets' bytes by index (fetched after the first frame; workers get them too). */
  srlBytes: new Map(),
  /** What each bundled model was trained for (`models.js` `card`). */
  modelCards: new Map(),
  walkTexts: new Map(),
  /** Models trained in this page (`{name, part}`): rows of their own in "rank for my room". */
  trained: [],
  /** Resets shown as a heat map instead of dots; the perceptual threshold set the gain plots
   * show (a name of `rdw.thresholdSets()`). */
  heat: false,
  /** The first-person view of the virtual world is shown (first-person.js). */
  firstPerson: false,
  thresholds: 'steinicke-2010',
  /** "Your controller" (user-controller.js): the code, its worker (running its own lane),
   * whether a batch is out (since `sentAt`), the lane's last stats, trail, gains of the last 100 m, shares
   * beyond the thresholds and room, why it stopped, and
   * whether the code came from a link (shown, not run) or goes into it (once run). */
  user: { code: '', worker: null, running: false, busy: false, sentAt: 0, stats: null, trail: null, gains: null, beyond: null, room: null, failed: null, fromLink: false, inLink: false },
  /** Timing and the last readouts (see page-api.js). */
  frames: 0,
  fpsT: performance.now(),
  fps: 0,
  workMs: undefined,
  /** The page's own work (ms) of each of the last 600 frames, in parts: [step, draw (the
   * views), counters and plots] (their sum is the frame's work, `frameWork()`). */
  frameParts: [],
  firstDrawMs: null,
  /** The bundled models and the recorded walk are loaded (after the first frame). */
  assetsReady: false,
  moduleMs: null,
  lastStats: null,
  bench: null,
  lastBench: null,
  /** The last benchmark of "your controller": `{km, seconds, summary, error}`. */
  lastUserBench: null,
  /** The benchmark suite: its file's text, the committed leaderboard, the board shown
   * (`{results, source, family, cell, sort}`), a running ranking and the last one's results. */
  suiteToml: null,
  leaderboard: null,
  board: null,
  rank: null,
  lastRank: null,
  reportedError: null,
  /** The room editor (room-editor.js): open, what it edits ('room' or 'virtual'), the draft `{polygon, obstacles, closed}`, its
   * undo and redo stacks, the selection, a drag in progress and its preview, the corners of a polygon obstacle being drawn, the view's
   * scale, and the reason of the last refused edit. */
  /** "Train for this room" (train.js): its worker, whether the trainer runs (its history
   * arrived), is paused (asked; `held`: the worker stopped and saved) or finishing (export and evaluation), the learning curve's rows, the
   * steps so far and in all, the run's record `{name, budget, config}`, the run saved in
   * IndexedDB (`{name, steps}` or null), the last error, the model made
   * (`{name, onnx, card}`) and the models kept from earlier visits (names). */
  train: { worker: null, running: false, paused: false, held: false, finishing: false, rows: [], steps: 0, total: 0, record: null, saved: null, savedSteps: null, error: null, model: null, kept: [] },
  room: { open: false, target: 'room', draft: null, undo: [], redo: [], selected: null, drag: null, poly: null, preview: null, previewProblem: null, problem: null, view: null, mouse: null, applying: false },
};

const listeners = [];
/** Calls `f(what)` after every edit (`what`: 'build', 'controller', 'scenario', 'models', 'race', 'restart'). */
export function onChange(f) { listeners.push(f); }
/** Tells the listeners that `what` changed; a listener's error is a message, not a throw. */
export function changed(what) {
  st.dirty = true;
  for (const f of listeners) {
    try { f(what); } catch (e) { say(`${what}: ${errText(e)}`, 'error'); }
  }
}

/**
 * The scenario, read from the walk (the one copy). Read as JSON: `pg.scenario()` widens the
 * f32 fields to f64 (a buffer of 0.8 reads 0.800000011920929), the JSON keeps them short.
 */
export const scenario = () => JSON.parse(st.pg.scenarioJson());
/** Each lane's controller `{translation, reset, curvature}`. */
export const controllers = () => st.pg.controllers();

/** The controllers a walk of `s` gets: the scenario's own, then the race lanes'. */
function laneControllers(s) {
  if (!st.race) return null;
  return [s.controller, ...st.raceLanes.slice(0, st.raceN - 1)];
}

/**
 * Starts the walk again from scenario `s` (an object). A broken part of it is named and
 * replaced by its default (`readScenario`); when the walk cannot start in race mode, race
 * mode goes off; when it cannot start at all, the walk that was running goes on.
 */
export function build(s) {
  let r;
  try { r = rdw.readScenario(JSON.stringify(s)); } catch (e) { say(errText(e), 'error'); return false; }
  for (const p of r.problems) say(p, 'error');
  for (let attempt = 0; attempt < 2; attempt++) {
    try {
      const pg = new rdw.Playground(JSON.stringify(r.scenario), laneControllers(r.scenario));
      pg.setTrailLength(10000);
      if (st.pg) st.pg.free();
      st.pg = pg;
      st.selected = -1;
      st.drag = null;
      if (st.race) st.raceLanes = pg.controllers().slice(1);
      changed('build');
      return true;
    } catch (e) {
      say(errText(e), 'error');
      if (!st.race) break;
      st.race = false;
      changed('race');
    }
  }
  return false;
}

/** `f(scenario)` returns the edited scenario; the walk starts again from it. */
export function editScenario(f) {
  let s;
  try {
    s = f(scenario());
  } catch (e) {
    say(errText(e), 'error');
    changed('scenario'); // the controls show the scenario that stays
    return false;
  }
  const ok = build(s);
  if (!ok) changed('scenario');
  return ok;
}

/** Swaps lane `lane`'s controller; the walk goes on. */
export function setController(lane, c) {
  let ok = true;
  try { st.pg.setController(lane, c); } catch (e) { say(errText(e), 'error'); ok = false; }
  if (ok && lane > 0) st.raceLanes[lane - 1] = c;
  changed('controller');
  return ok;
}

/** The walk goes on with the new buffer; a buffer the user already stands within is refused. */
export function setResetBuffer(b) {
  let ok = true;
  try { st.pg.setResetBuffer(b); } catch (e) { say(errText(e), 'error'); ok = false; }
  changed('scenario');
  return ok;
}

/** Replaces the fixed obstacles; `quiet`: a refused list is no message (a drag in progress). */
export function setObstacles(list, { quiet = false, announce = true } = {}) {
  try {
    st.pg.setObstacles(list);
  } catch (e) {
    if (!quiet) say(errText(e), 'error');
    st.dirty = true;
    return false;
  }
  if (announce) changed('scenario'); else st.dirty = true;
  return true;
}

/** Every walk from its start; `announce`: tell the listeners ('restart': "your controller"
 * starts again with the page's lanes). */
export function restart({ announce = true } = {}) {
  try { st.pg.restart(); } catch (e) { say(errText(e), 'error'); }
  if (announce) changed('restart'); else st.dirty = true;
}

/** `n` steps of every lane. */
export function step(n) {
  try { st.pg.step(n); } catch (e) { say(`step: ${errText(e)}`, 'error'); }
  st.dirty = true;
}
