// @ts-check
// The page state and its one owner. The scenario is not here: the Playground (`st.pg`) owns
// it, reads the link once (`readLink`) and makes every edit in place (`edit`, with undo);
// every reader asks `scenario()`. The edits below are the only writers of `st.pg`; each one
// tells the listeners (`onChange`) so that the controls, the URL and the views are drawn
// again from the state.
import * as rdw from './pkg/rdw_web.js';
import { say, errText } from './messages.js';

/** A controller: one registered name per part (`rdw_core::ControllerSpec`). @typedef {{translation: string, reset: string, curvature: string}} Controller */
/**
 * A fixed obstacle as the scenario holds it (`rdw_core::scenario::FixedObstacle`): its
 * centre and a square's `size`, a rectangle's `width` and `depth`, or a polygon's corners
 * relative to (x, z).
 * @typedef {{x: number, z: number, size?: number | null, width?: number | null, depth?: number | null, polygon?: [number, number][]}} FixedObstacle
 */
/**
 * A moving obstacle (`rdw_core::scenario::MovingSpec`, `[[obstacles.moving]]`): waypoints, m/s,
 * a circle's radius or a polygon, what it does at the path's end.
 * @typedef {{path: [number, number][], speed?: number, radius?: number, polygon?: [number, number][], at_end?: string, space?: number}} MovingObstacle
 */
/**
 * The scenario as the Playground gives it back (`scenarioJson`, `rdw_core::Scenario`'s
 * fields); the page reads it, never keeps it.
 * @typedef {object} Scenario
 * @property {number} format
 * @property {{shape: string, width: number, depth: number, size: number, polygon: [number, number][]}} room
 * @property {{random: number, size: number, replace_every: number, fixed: FixedObstacle[], moving?: MovingObstacle[]}} obstacles
 * @property {number} reset_buffer
 * @property {string} path
 * @property {number} steps
 * @property {number | null} distance_km
 * @property {number} seed
 * @property {[number, number, number] | null} start
 * @property {{x: number, z: number, heading?: number, space?: number}[]} [users] each user's start (`[[users]]`; absent: `crowd.count` placed)
 * @property {{count: number, placement: string, rule: string, user_buffer: number}} [crowd] absent: one user
 * @property {Controller} controller
 * @property {string | {room: object, obstacles: FixedObstacle[]}} [virtual] the open plane when absent
 * @property {number} [turn_speed] instant turns when absent
 */
/**
 * A lane's counters (`Playground.stats`, `UserLane.stats`: `rdw_web::lane::LaneStats`).
 * @typedef {object} LaneStats
 * @property {string} label
 * @property {Controller} [controller] a page lane's
 * @property {number} steps
 * @property {number} resets
 * @property {number} physical_m
 * @property {number} virtual_m
 * @property {number} resets_per_100m
 * @property {[number, number]} pos
 * @property {number} heading_deg
 * @property {[number, number]} virt_pos
 * @property {[number, number]} target
 * @property {[number, number]} gains
 * @property {[number, number, number]} [clamped] "your controller"'s gains clamped: translation, curvature, rotation
 * @property {number} progress
 * @property {string | null} error
 */
/**
 * "Your controller" (user-controller.js).
 * @typedef {{code: string, worker: import('./user-controller.js').CodeWorker | null, running: boolean, busy: boolean, sentAt: number, stats: LaneStats | null, trail: {trail: number[], resets: number[]} | null, gains: Float32Array | null, beyond: object[] | null, room: object | null, failed: string | null, fromLink: boolean, inLink: boolean}} UserState
 */
/**
 * "Train for this room" (train.js).
 * @typedef {{worker: Worker | null, running: boolean, paused: boolean, held: boolean, finishing: boolean, rows: object[], steps: number, total: number, record: {name: string, budget: object, config: object} | null, saved: {name: string, steps: number} | null, savedSteps: number | null, error: string | null, model: {name: string, onnx: Uint8Array, card: object} | null, kept: string[]}} TrainState
 */
/**
 * The room editor (room-editor.js): a draft is `{polygon, obstacles, closed}`.
 * @typedef {{polygon: [number, number][], obstacles: {x: number, z: number, width: number, depth: number, polygon?: [number, number][]}[], closed: boolean}} Draft
 * @typedef {{open: boolean, target: 'room' | 'virtual', draft: Draft | null, undo: Draft[], redo: Draft[], selected: any, drag: any, poly: [number, number][] | null, preview: Draft | null, previewProblem: string | null, problem: string | null, view: any, mouse: any, applying: boolean}} RoomState
 */
/**
 * The page state (`st`), one object every module reads; the walk in it is `pg`.
 * @typedef {object} State
 * @property {import('./pkg/rdw_web.js').Playground | null} pg
 * @property {boolean} race
 * @property {number} raceN
 * @property {Controller[]} raceLanes
 * @property {boolean} playing
 * @property {number} speed
 * @property {boolean} dirty
 * @property {number} selected
 * @property {{i: number, dx: number, dz: number, moved: boolean} | null} drag
 * @property {import('./pkg/rdw_web.js').View | null} phys
 * @property {import('./pkg/rdw_web.js').View | null} virt
 * @property {(import('./pkg/rdw_web.js').View | null)[]} raceViews
 * @property {string} prefer
 * @property {Set<string>} failedRenderers
 * @property {any} names `partNames()`: parts, paths, worlds, turning speeds, rl
 * @property {any} catalogue `catalogue()`: parts, presets, redirectors, prefixes
 * @property {Map<string, Uint8Array>} modelBytes
 * @property {Map<number, Uint8Array>} srlBytes
 * @property {Map<string, any>} modelCards
 * @property {Map<string, string>} walkTexts
 * @property {{name: string, part: string}[]} trained
 * @property {boolean} heat
 * @property {boolean} firstPerson
 * @property {string} thresholds
 * @property {UserState} user
 * @property {number} frames
 * @property {number} fpsT
 * @property {number} fps
 * @property {number | undefined} workMs
 * @property {number[][]} frameParts
 * @property {number | null} firstDrawMs
 * @property {boolean} assetsReady
 * @property {number | null} moduleMs
 * @property {LaneStats[] | null} lastStats
 * @property {Worker | null} bench
 * @property {{km: number, seconds: number, results: any} | null} lastBench
 * @property {{km: number, seconds: number, summary: any, error: string | null} | null} lastUserBench
 * @property {string | null} suiteToml
 * @property {any} leaderboard
 * @property {any} board
 * @property {any} rank
 * @property {any} lastRank
 * @property {string | null} reportedError
 * @property {TrainState} train
 * @property {RoomState} room
 * @property {any} xr the VR session (xr.js `XrState`), or null
 * @property {number} crowdUser the crowd's user the views follow (0: the first; one user alone: 0)
 * @property {boolean} crowdReady crowd.js (the crowd's editor tools and controls) is wired
 */

/** @type {State} */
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
  /** The VR session (xr.js), once "enter VR" was pressed. */
  xr: null,
  /** A crowd (several users, moving obstacles): the user the views follow; crowd.js wired. */
  crowdUser: 0,
  crowdReady: false,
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
 * The scenario, read from the walk (the one copy), fresh each call. Through JSON, which
 * writes the f32 fields short (a buffer of 0.8, not 0.800000011920929).
 * @type {() => Scenario}
 */
export const scenario = () => JSON.parse(st.pg.scenarioJson());
/** Each lane's controller `{translation, reset, curvature}`. @type {() => Controller[]} */
export const controllers = () => st.pg.controllers();

/**
 * Reads the link's scenario (`text`, JSON; null: the default) into a new walk, once: each
 * broken field is repaired and named in a message (`Playground.fromLink`).
 */
export function readLink(text) {
  const pg = rdw.Playground.fromLink(text ?? undefined);
  pg.setTrailLength(10000);
  if (st.pg) st.pg.free();
  st.pg = pg;
  for (const p of pg.linkProblems()) say(`link: ${p}`, 'error');
}

/**
 * Makes an edit on the walk, `f(st.pg)` (the Playground changes its scenario in place, one
 * edit to undo). A refused edit changes nothing: a message (unless `quiet`; `what` prefixes
 * it). Then the listeners hear 'build' when the walks started again, else 'scenario'
 * (`announce: false`: only the views are drawn again, as during a drag).
 */
export function edit(f, { quiet = false, announce = true, what = '' } = {}) {
  const starts = st.pg.starts();
  try {
    f(st.pg);
  } catch (e) {
    if (!quiet) say(what ? `${what}: ${errText(e)}` : errText(e), 'error');
    if (announce) changed('scenario'); else st.dirty = true; // the controls show the scenario that stays
    return false;
  }
  const restarted = st.pg.starts() !== starts;
  if (restarted) { st.selected = -1; st.drag = null; }
  if (announce) changed(restarted ? 'build' : 'scenario'); else st.dirty = true;
  return true;
}

/** The scenario before the last edit (`undoEdit`) or after the last undo (`redoEdit`). */
export function undoEdit() { return travel((pg) => pg.undo(), 'undo'); }
export function redoEdit() { return travel((pg) => pg.redo(), 'redo'); }
function travel(f, what) {
  let moved = false;
  const ok = edit((pg) => { moved = f(pg); }, { what });
  if (ok && !moved) say(`nothing to ${what}`);
  return ok && moved;
}

/**
 * Race mode as `st.race`, `st.raceN` and `st.raceLanes` say: every lane starts again. When
 * the race cannot start, race mode goes off and the one walk goes on.
 */
export function applyRace() {
  try {
    st.pg.setRace(st.race ? st.raceLanes.slice(0, st.raceN - 1) : []);
  } catch (e) {
    say(errText(e), 'error');
    if (st.race) {
      st.race = false;
      try { st.pg.setRace([]); } catch (e2) { say(errText(e2), 'error'); }
      changed('race');
    }
  }
  if (st.race) st.raceLanes = st.pg.controllers().slice(1);
  st.selected = -1;
  st.drag = null;
  changed('build');
}

/** Swaps lane `lane`'s controller; the walk goes on. */
export function setController(lane, c) {
  const ok = edit((pg) => pg.setController(lane, c), { announce: false });
  if (ok && lane > 0) st.raceLanes[lane - 1] = c;
  changed('controller');
  return ok;
}

/** The walk goes on with the new buffer; a buffer the user already stands within is refused. */
export const setResetBuffer = (b) => edit((pg) => pg.setResetBuffer(b));

/**
 * Replaces the fixed obstacles; `quiet`: a refused list is no message (a drag in progress);
 * `amend`: part of the last edit (a drag's later moves: one edit to undo).
 */
export function setObstacles(list, { quiet = false, announce = true, amend = false } = {}) {
  return edit((pg) => pg.setObstacles(list, amend), { quiet, announce });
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
